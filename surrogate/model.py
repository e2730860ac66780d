"""Training the surrogate's network with Lightning (surrogate/network.py holds the network itself).

The loss is FrequencyNetwork.loss: every ensemble member's sorted log |f| against the targets'
(a squared relative error); the members see the same batches and differ by their initialisation.  After
the fit, train.py calibrates the band on the validation geometries (FrequencyNetwork.calibrate).
"""

from __future__ import annotations

import lightning as L
import torch

from .network import FrequencyNetwork


class EpochLines(L.Callback):
    """Progress in a log file (where a redrawn bar is one unreadable line): a plain line at most
    every 30 s with epochs done, the rate and the time left (torchrotor.progress.Progress)."""

    def on_train_start(self, trainer, pl_module) -> None:
        from torchrotor.progress import Progress

        self.bar = Progress(trainer.max_epochs or 0, "train", "epoch", initial=trainer.current_epoch)

    def on_train_epoch_end(self, trainer, pl_module) -> None:
        self.bar.update(1)


class FrequencySurrogate(L.LightningModule):
    def __init__(
        self,
        n_inputs: int = 10,
        n_outputs: int = 10,
        hidden: int = 128,
        layers: int = 3,
        members: int = 4,
        lr: float = 3e-3,
        weight_decay: float = 1e-6,
        log_features: list[bool] | None = None,
    ):
        super().__init__()
        self.save_hyperparameters()
        self.network = FrequencyNetwork(n_inputs, n_outputs, hidden, layers, members, log_features)
        self.meta: dict = {}

    def setup(self, stage: str) -> None:
        dm = getattr(self.trainer, "datamodule", None) if self._trainer is not None else None
        if stage == "fit" and dm is not None:
            X, Y, _ = dm.parts["train"]
            self.network.fit_normalisation(X, Y)
            self.meta = dm.meta

    def forward(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        return self.network(x)

    def _step(self, batch, name: str):
        x, y = batch
        loss = self.network.loss(x, y)
        self.log(f"{name}_loss", loss, prog_bar=name != "train", on_epoch=True, on_step=False, batch_size=len(x))
        if name != "train":
            mean, _ = self.network.log_frequencies(x)
            rel = (torch.exp(mean) - y.abs()).abs() / y.abs()
            self.log(f"{name}_rel_median", rel.median(), on_epoch=True, batch_size=len(x))
            self.log(f"{name}_rel_max", rel.max(), on_epoch=True, reduce_fx="max", batch_size=len(x))
        return loss

    def training_step(self, batch, batch_idx):
        return self._step(batch, "train")

    def validation_step(self, batch, batch_idx):
        return self._step(batch, "val")

    def test_step(self, batch, batch_idx):
        return self._step(batch, "test")

    def configure_optimizers(self):
        opt = torch.optim.AdamW(self.parameters(), lr=self.hparams.lr, weight_decay=self.hparams.weight_decay)
        epochs = self.trainer.max_epochs if self.trainer.max_epochs and self.trainer.max_epochs > 0 else 100
        sched = torch.optim.lr_scheduler.CosineAnnealingLR(opt, T_max=epochs, eta_min=self.hparams.lr * 1e-2)
        return {"optimizer": opt, "lr_scheduler": {"scheduler": sched, "interval": "epoch"}}

    # -- what a checkpoint carries ------------------------------------------------------------
    def on_save_checkpoint(self, checkpoint: dict) -> None:
        import lightning as _lightning
        import numpy

        import torchrotor

        checkpoint["torchrotor_surrogate"] = {
            **self.meta,
            "versions": {
                "torchrotor": torchrotor.__version__,
                "torch": torch.__version__,
                "lightning": _lightning.__version__,
                "numpy": numpy.__version__,
            },
        }

    def on_load_checkpoint(self, checkpoint: dict) -> None:
        self.meta = checkpoint.get("torchrotor_surrogate", {})

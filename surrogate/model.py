"""The network: an MLP from normalised design numbers to log-frequencies.

Output parameterisation: the targets are log |f_k| of the n lowest modes, standardised per
mode with training statistics.  Frequencies scale as powers of the design numbers
(f ~ sqrt(k/m)), so their logarithms vary nearly linearly and on one scale for every mode, and
a squared error in log f is a squared RELATIVE error, the metric that matters.  Sorting by
|f| makes each target continuous across mode crossings (only its slope jumps there); a
prediction is sorted again, so the n outputs are always ascending.
"""

from __future__ import annotations

import lightning as L
import torch
from torch import nn


class FrequencySurrogate(L.LightningModule):
    # buffers (register_buffer in __init__): normalisation statistics and which inputs are logged
    log_mask: torch.Tensor
    x_mean: torch.Tensor
    x_std: torch.Tensor
    y_mean: torch.Tensor
    y_std: torch.Tensor

    def __init__(
        self,
        n_inputs: int = 10,
        n_modes: int = 10,
        hidden: int = 256,
        layers: int = 4,
        lr: float = 3e-3,
        weight_decay: float = 1e-6,
        log_features: list[bool] | None = None,
    ):
        super().__init__()
        self.save_hyperparameters()
        dims = [n_inputs] + [hidden] * layers
        blocks = []
        for a, b in zip(dims[:-1], dims[1:]):
            blocks += [nn.Linear(a, b), nn.SiLU()]
        # float32 network (2x faster on a CPU, ample for a 1e-4 relative fit); float64 around it
        self.net = nn.Sequential(*blocks, nn.Linear(dims[-1], n_modes)).to(torch.float32)
        self.register_buffer("log_mask", torch.tensor(log_features or [False] * n_inputs))
        self.register_buffer("x_mean", torch.zeros(n_inputs, dtype=torch.float64))
        self.register_buffer("x_std", torch.ones(n_inputs, dtype=torch.float64))
        self.register_buffer("y_mean", torch.zeros(n_modes, dtype=torch.float64))
        self.register_buffer("y_std", torch.ones(n_modes, dtype=torch.float64))
        self.meta: dict = {}

    # -- normalisation from the training statistics ----------------------------------------
    def _features(self, x: torch.Tensor) -> torch.Tensor:
        return torch.where(self.log_mask, torch.log(x.clamp_min(1e-300)), x)

    def fit_normalisation(self, X: torch.Tensor, Y: torch.Tensor) -> None:
        f = self._features(X)
        self.x_mean.copy_(f.mean(0))
        self.x_std.copy_(f.std(0).clamp_min(1e-12))
        ly = torch.log(Y)
        self.y_mean.copy_(ly.mean(0))
        self.y_std.copy_(ly.std(0).clamp_min(1e-12))

    def setup(self, stage: str) -> None:
        dm = getattr(self.trainer, "datamodule", None) if self._trainer is not None else None
        if stage == "fit" and dm is not None:
            X, Y, _ = dm.parts["train"]
            self.fit_normalisation(X, Y)
            self.meta = dm.meta

    # -- forward ----------------------------------------------------------------------------
    def normalised(self, x: torch.Tensor) -> torch.Tensor:
        """Standardised log-frequencies (the training target)."""
        z = ((self._features(x) - self.x_mean) / self.x_std).to(torch.float32)
        return self.net(z).to(torch.float64)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """Frequencies (Hz), ascending, for raw features x (..., n_inputs)."""
        f = torch.exp(self.normalised(x) * self.y_std + self.y_mean)
        return torch.sort(f, dim=-1).values

    def _target(self, y: torch.Tensor) -> torch.Tensor:
        return (torch.log(y) - self.y_mean) / self.y_std

    def _step(self, batch, name: str):
        x, y = batch
        loss = nn.functional.mse_loss(self.normalised(x), self._target(y))
        self.log(f"{name}_loss", loss, prog_bar=name != "train", on_epoch=True, on_step=False, batch_size=len(x))
        if name != "train":
            f = self(x)
            rel = (f - y).abs() / y
            self.log(f"{name}_rel_median", rel.median(), on_epoch=True, batch_size=len(x))
            self.log(f"{name}_rel_max", rel.max(), on_epoch=True, reduce_fx="max", batch_size=len(x))
            self.log(f"{name}_mae_hz", (f - y).abs().mean(), on_epoch=True, batch_size=len(x))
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
        import torch as _torch

        import torchrotor

        checkpoint["torchrotor_surrogate"] = {
            **self.meta,
            "versions": {
                "torchrotor": torchrotor.__version__,
                "torch": _torch.__version__,
                "lightning": _lightning.__version__,
                "numpy": numpy.__version__,
            },
        }

    def on_load_checkpoint(self, checkpoint: dict) -> None:
        self.meta = checkpoint.get("torchrotor_surrogate", {})

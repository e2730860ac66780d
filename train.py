"""Train the frequency surrogate with LightningCLI.

    python train.py fit --config data/surrogate.yaml
    python train.py fit --config data/surrogate.yaml --data.data_dir runs/tg --trainer.max_epochs 50 \
        --checkpoint.dirpath runs/surrogate

Writes, in <checkpoint.dirpath>: best.ckpt (lowest validation loss), logs/ (CSV metrics and the
config), and surrogate.pt, the best network with its band calibrated on the validation
geometries and the provenance of the run (surrogate.files.export; `Surrogate.load` reads it).
Deterministic on the CPU for a fixed seed_everything.  --threads (default 1): torch threads;
one thread does not oversubscribe a small or busy machine (docs/surrogate.md, measured).
"""

import hashlib
import sys
import warnings
from pathlib import Path

import torch
from lightning.pytorch.callbacks import EarlyStopping, ModelCheckpoint
from lightning.pytorch.cli import LightningCLI
from lightning.pytorch.loggers import CSVLogger

from surrogate.data import FrequencyData
from surrogate.files import export, read
from surrogate.model import EpochLines, FrequencySurrogate


class SurrogateCLI(LightningCLI):
    def add_arguments_to_parser(self, parser):
        parser.add_argument("--threads", type=int, default=1, help="torch threads for training (default 1)")
        parser.add_lightning_class_args(ModelCheckpoint, "checkpoint")
        parser.set_defaults(
            {
                "checkpoint.dirpath": "runs/surrogate",
                "checkpoint.filename": "best",
                "checkpoint.monitor": "val_loss",
                "checkpoint.save_top_k": 1,
                "checkpoint.enable_version_counter": False,
            }
        )
        parser.add_lightning_class_args(EarlyStopping, "early_stopping")
        parser.set_defaults({"early_stopping.monitor": "val_loss", "early_stopping.patience": 60})
        # the network's sizes and feature transforms come from the dataset
        parser.link_arguments("data.n_inputs", "model.n_inputs", apply_on="instantiate")
        parser.link_arguments("data.n_outputs", "model.n_outputs", apply_on="instantiate")
        parser.link_arguments("data.log_features", "model.log_features", apply_on="instantiate")

    def before_instantiate_classes(self):
        threads = self.config[self.subcommand]["threads"] if self.subcommand else 1
        if threads < 1:
            raise ValueError(f"--threads = {threads}: must be >= 1")
        torch.set_num_threads(threads)

    def _instantiate_trainer(self, config, callbacks):
        # the CSV logs (and the saved config) go next to the checkpoint unless a logger is named
        if config.get("logger") in (None, True):
            dirpath = next(c.dirpath for c in callbacks if isinstance(c, ModelCheckpoint))
            config["logger"] = CSVLogger(save_dir=dirpath, name="logs")
            # ... so the checkpoint's folder holds more than checkpoints, as meant
            warnings.filterwarnings("ignore", "Checkpoint directory .* exists and is not empty")
        if not sys.stderr.isatty():  # a log file: plain progress lines instead of the bar
            config["enable_progress_bar"] = False
            callbacks = [*callbacks, EpochLines()]
        return super()._instantiate_trainer(config, callbacks)

    def after_fit(self):
        """Calibrate the best network's band on the validation geometries and export it."""
        best = Path(self.trainer.checkpoint_callback.best_model_path)
        network, _ = read(best)
        X, Y, _ = self.datamodule.parts["val"]
        network.calibrate(X, Y)
        ckpt = torch.load(best, map_location="cpu", weights_only=False)
        ckpt["state_dict"]["network.band_scale"] = network.band_scale
        torch.save(ckpt, best)
        manifest = Path(self.datamodule.hparams["data_dir"]) / "_manifest.json"
        provenance = {
            "command": "python train.py " + " ".join(sys.argv[1:]),
            "seed_everything": self.config[self.subcommand]["seed_everything"],
            "dataset": str(self.datamodule.hparams["data_dir"]),
            "dataset_manifest_sha256": hashlib.sha256(manifest.read_bytes()).hexdigest(),
            "dataset_rows": {name: len(part[0]) for name, part in self.datamodule.parts.items()},
            "epochs": self.trainer.current_epoch,
            "best_val_loss": float(self.trainer.checkpoint_callback.best_model_score),
            "threads": torch.get_num_threads(),
            "versions": self.model.meta.get("dataset_versions", {}) | ckpt["torchrotor_surrogate"]["versions"],
        }
        export(best, best.with_name("surrogate.pt"), provenance)


def main(args=None, run=True):
    return SurrogateCLI(FrequencySurrogate, FrequencyData, save_config_kwargs={"overwrite": True}, args=args, run=run)


if __name__ == "__main__":
    try:
        main()
    except ValueError as e:  # e.g. no dataset at data.data_dir: a message, not a traceback
        print(
            f"train.py: {e} (generate one first: torchrotor generate ... --out DIR, then --data.data_dir DIR)",
            file=sys.stderr,
        )
        sys.exit(2)

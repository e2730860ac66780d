"""Train the frequency surrogate with LightningCLI.

    python train.py fit --config data/surrogate.yaml
    python train.py fit --config data/surrogate.yaml --data.data_dir runs/tg --trainer.max_epochs 50 \
        --checkpoint.dirpath runs/surrogate

The best checkpoint (lowest validation loss) is `<checkpoint.dirpath>/best.ckpt`; CSV logs go to
the logger's folder.  Deterministic on the CPU for a fixed seed_everything.
"""

from lightning.pytorch.callbacks import EarlyStopping, ModelCheckpoint
from lightning.pytorch.cli import LightningCLI

from surrogate.data import FrequencyData
from surrogate.model import FrequencySurrogate


class SurrogateCLI(LightningCLI):
    def add_arguments_to_parser(self, parser):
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
        parser.link_arguments("data.n_modes", "model.n_modes", apply_on="instantiate")
        parser.link_arguments("data.log_features", "model.log_features", apply_on="instantiate")


def main(args=None, run=True):
    return SurrogateCLI(FrequencySurrogate, FrequencyData, save_config_kwargs={"overwrite": True}, args=args, run=run)


if __name__ == "__main__":
    import sys

    try:
        main()
    except ValueError as e:  # e.g. no dataset at data.data_dir: a message, not a traceback
        print(
            f"train.py: {e} (generate one first: torchrotor generate ... --out DIR, then --data.data_dir DIR)",
            file=sys.stderr,
        )
        sys.exit(2)

"""The dataset side: Parquet shards of `torchrotor generate` as a LightningDataModule.

Features are the design numbers (log of the log-uniform ones) and the speed; targets are the
n lowest |shaft-view frequencies| (Hz).  The split is by GEOMETRY (the `sample` id), never by
row, so no geometry's speeds leak between train, validation and test.
"""

from __future__ import annotations

from pathlib import Path

import lightning as L
import numpy as np
import pyarrow.parquet as pq
import torch
from torch.utils.data import DataLoader, TensorDataset

from torchrotor.dataset import DesignSpace, read_manifest


def load_space(manifest: dict) -> DesignSpace:
    return DesignSpace.from_worker_dict(
        {"design_space": manifest["design_space"], "base_rotor": manifest["base_rotor"]}
    )


def feature_names(space: DesignSpace) -> list[str]:
    return [*space.parameter_names, "rpm"]


def feature_logs(space: DesignSpace) -> list[bool]:
    """Which features enter as their logarithm (the log-uniform ones)."""
    return [p.distribution == "log-uniform" for p in space.parameters] + [False]


def read_rows(data_dir: str | Path, n_modes: int):
    """(sample ids (R,), raw features (R, F), |frequencies| (R, n)) of the rows that solved."""
    data_dir = Path(data_dir)
    manifest = read_manifest(data_dir)
    space = load_space(manifest)
    if n_modes > space.outputs.modes:
        raise ValueError(f"n_modes = {n_modes}: the dataset keeps only {space.outputs.modes} modes per row")
    cols = ["sample", "status", *feature_names(space), *[f"f{k}_hz" for k in range(1, n_modes + 1)]]
    tables = [pq.read_table(data_dir / s["file"], columns=cols) for s in manifest["shards"]]
    if not tables:
        raise ValueError(f"{data_dir}: the dataset has no shards yet")
    ok = [t.filter(t.column("status").to_numpy(zero_copy_only=False) == "ok") for t in tables]
    sample = np.concatenate([t.column("sample").to_numpy() for t in ok])
    X = np.column_stack([np.concatenate([t.column(c).to_numpy() for t in ok]) for c in feature_names(space)])
    Y = np.abs(
        np.column_stack([np.concatenate([t.column(f"f{k}_hz").to_numpy() for t in ok]) for k in range(1, n_modes + 1)])
    )
    return manifest, space, sample, X, Y


def split_geometries(samples: np.ndarray, val_fraction: float, test_fraction: float, seed: int):
    """Disjoint sets of geometry ids: train, validation, test."""
    ids = np.unique(samples)
    rng = np.random.default_rng(seed)
    ids = ids[rng.permutation(len(ids))]
    n_test = int(round(test_fraction * len(ids)))
    n_val = int(round(val_fraction * len(ids)))
    return ids[n_test + n_val :], ids[n_test : n_test + n_val], ids[:n_test]


class FrequencyData(L.LightningDataModule):
    """Rows (design numbers, rpm) -> the n_modes lowest |shaft-view frequencies|."""

    def __init__(
        self,
        data_dir: str = "runs/tg",
        n_modes: int = 10,
        batch_size: int = 512,
        val_fraction: float = 0.1,
        test_fraction: float = 0.1,
        seed: int = 0,
        max_train_geometries: int | None = None,
    ):
        super().__init__()
        self.save_hyperparameters()
        self.manifest, self.space, sample, X, Y = read_rows(data_dir, n_modes)
        self.n_inputs = X.shape[1]
        self.log_features = feature_logs(self.space)
        self.n_modes = n_modes
        train, val, test = split_geometries(sample, val_fraction, test_fraction, seed)
        if max_train_geometries is not None:  # learning curves: fewer geometries, same val/test
            train = train[:max_train_geometries]
        to_t = lambda a: torch.as_tensor(a, dtype=torch.float64)  # noqa: E731
        self.parts = {}
        for name, ids in (("train", train), ("val", val), ("test", test)):
            rows = np.isin(sample, ids)
            self.parts[name] = (to_t(X[rows]), to_t(Y[rows]), sample[rows])
        if len(self.parts["train"][0]) == 0:
            raise ValueError(f"{data_dir}: no training rows (too few geometries for the split)")

    @property
    def meta(self) -> dict:
        """What a checkpoint needs to answer queries without the dataset."""
        return {
            "design_space": self.manifest["design_space"],
            "base_rotor": self.manifest["base_rotor"],
            "features": feature_names(self.space),
            "log_features": feature_logs(self.space),
            "n_modes": self.n_modes,
            "basis": self.manifest["basis"],
            "speeds_rpm": self.manifest["speeds_rpm"],
            "output": "the n lowest |shaft-view frequencies| (Hz, both whirl directions), ascending",
            "dataset_versions": self.manifest["versions"],
            "dataset_seed": self.manifest["seed"],
        }

    def _loader(self, name: str, shuffle: bool) -> DataLoader:
        X, Y, _ = self.parts[name]
        g = torch.Generator().manual_seed(self.hparams["seed"])
        return DataLoader(TensorDataset(X, Y), batch_size=self.hparams["batch_size"], shuffle=shuffle, generator=g)

    def train_dataloader(self):
        return self._loader("train", True)

    def val_dataloader(self):
        return self._loader("val", False)

    def test_dataloader(self):
        return self._loader("test", False)

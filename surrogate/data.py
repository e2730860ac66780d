"""The dataset side: Parquet shards of `torchrotor generate` as a LightningDataModule.

Features are the design numbers (log of the log-uniform ones) and the speed; targets are the
branches: the n lowest forward and the n lowest backward shaft-view frequencies (Hz, signed:
backward negative), each set ascending in |f| (branch_targets).  The split is by GEOMETRY (the
`sample` id), never by row, so no geometry's speeds leak between train, validation and test.
"""

from __future__ import annotations

from pathlib import Path

import lightning as L
import numpy as np
import pyarrow.parquet as pq
import torch
from torch.utils.data import DataLoader, TensorDataset

from torchrotor.dataset import read_manifest

from .targets import branch_names, branch_targets, branch_whirl, feature_logs, feature_names, load_space


def read_rows(data_dir: str | Path, n_per_whirl: int):
    """(manifest, space, sample ids (R,), raw features (R, F), branches (R, 2n) signed Hz) of the
    rows that solved and have n modes of each whirl direction among those the dataset keeps."""
    data_dir = Path(data_dir)
    manifest = read_manifest(data_dir)
    space = load_space(manifest)
    M = space.outputs.modes
    if 2 * n_per_whirl > M:
        raise ValueError(
            f"n_per_whirl = {n_per_whirl}: the dataset keeps only {M} modes per row (at most {M // 2} per whirl)"
        )
    modes = range(1, M + 1)
    cols = ["sample", "status", *feature_names(space), *[f"f{k}_hz" for k in modes], *[f"whirl{k}" for k in modes]]
    tables = [pq.read_table(data_dir / s["file"], columns=cols) for s in manifest["shards"]]
    if not tables:
        raise ValueError(f"{data_dir}: the dataset has no shards yet")
    ok = [t.filter(t.column("status").to_numpy(zero_copy_only=False) == "ok") for t in tables]

    def column(name: str) -> np.ndarray:
        return np.concatenate([t.column(name).to_numpy() for t in ok])

    sample = column("sample")
    X = np.column_stack([column(c) for c in feature_names(space)])
    f = np.column_stack([column(f"f{k}_hz") for k in modes])
    whirl = np.column_stack([column(f"whirl{k}") for k in modes])
    Y, _ = branch_targets(f, branch_whirl(space, f, whirl), n_per_whirl)
    complete = np.isfinite(Y).all(-1)
    return manifest, space, sample[complete], X[complete], Y[complete]


def split_geometries(samples: np.ndarray, val_fraction: float, test_fraction: float, seed: int):
    """Disjoint sets of geometry ids: train, validation, test."""
    ids = np.unique(samples)
    rng = np.random.default_rng(seed)
    ids = ids[rng.permutation(len(ids))]
    n_test = int(round(test_fraction * len(ids)))
    n_val = int(round(val_fraction * len(ids)))
    return ids[n_test + n_val :], ids[n_test : n_test + n_val], ids[:n_test]


class FrequencyData(L.LightningDataModule):
    """Rows (design numbers, rpm) -> the branches F1..Fn, B1..Bn (n = n_per_whirl)."""

    def __init__(
        self,
        data_dir: str = "runs/tg",
        n_per_whirl: int = 5,
        batch_size: int = 512,
        val_fraction: float = 0.1,
        test_fraction: float = 0.1,
        seed: int = 0,
        max_train_geometries: int | None = None,
    ):
        super().__init__()
        self.save_hyperparameters()
        self.manifest, self.space, sample, X, Y = read_rows(data_dir, n_per_whirl)
        self.n_inputs = X.shape[1]
        self.n_outputs = Y.shape[1]
        self.log_features = feature_logs(self.space)
        self.n_per_whirl = n_per_whirl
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
            "branches": branch_names(self.n_per_whirl),
            "basis": self.manifest["basis"],
            "speeds_rpm": self.manifest["speeds_rpm"],
            "speed_spacing": self.manifest.get("speed_spacing", "grid"),
            "output": "shaft-view Hz of the n lowest forward (F1..Fn) and backward (B1..Bn) modes, each ascending",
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

"""The Lightning surrogate on a tiny generated dataset (issue 6, item 2)."""

import numpy as np
import pytest
import torch
from conftest import ROOT

lightning = pytest.importorskip("lightning")

from surrogate import DomainError, Surrogate  # noqa: E402
from surrogate.data import FrequencyData, split_geometries  # noqa: E402
from surrogate.model import FrequencySurrogate  # noqa: E402
from torchrotor.dataset import generate  # noqa: E402

SPACE = """
base = "{base}"
[[parameters]]
name = "rim_radius_outer"
paths = ["disks[0].rim_radius", "disks[3].rim_radius"]
low = 1.6
high = 1.9
[[parameters]]
name = "bearing_k"
paths = ["bearings[*].k"]
low = 1.0e9
high = 5.0e9
distribution = "log-uniform"
[speed]
rpm_low = 0.0
rpm_high = 3000.0
count = 4
[outputs]
modes = 6
[sampling]
seed = 3
[basis]
bending = 8
shear = 2
disk = 1
"""


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    d = tmp_path_factory.mktemp("surrogate")
    space = d / "space.toml"
    space.write_text(SPACE.format(base=(ROOT / "data" / "turbine_generator.toml").as_posix()))
    generate(space, 64, d / "ds", shard_size=32, progress=False)
    return d / "ds"


def _train(dataset, epochs=40, seed=0):
    lightning.seed_everything(seed, workers=True)
    dm = FrequencyData(str(dataset), n_modes=4, batch_size=64, seed=0)
    model = FrequencySurrogate(dm.n_inputs, 4, hidden=32, layers=2, lr=1e-2, log_features=dm.log_features)
    trainer = lightning.Trainer(
        max_epochs=epochs,
        accelerator="cpu",
        deterministic=True,
        logger=False,
        enable_checkpointing=False,
        enable_progress_bar=False,
        enable_model_summary=False,
    )
    trainer.fit(model, dm)
    return trainer, model, dm


def test_split_keeps_every_geometry_in_one_part(dataset):
    dm = FrequencyData(str(dataset), n_modes=4, seed=0)
    ids = [set(dm.parts[p][2].tolist()) for p in ("train", "val", "test")]
    assert all(not (a & b) for a, b in ((ids[0], ids[1]), (ids[0], ids[2]), (ids[1], ids[2])))
    assert sum(len(s) for s in ids) == 64
    # and the split itself is seeded
    a = split_geometries(np.arange(100), 0.1, 0.1, 5)
    b = split_geometries(np.arange(100), 0.1, 0.1, 5)
    assert all(np.array_equal(x, y) for x, y in zip(a, b))


def test_training_reduces_the_loss_and_beats_the_mean(dataset):
    untrained = FrequencySurrogate(3, 4, hidden=32, layers=2)
    trainer, model, dm = _train(dataset)
    X, Y, _ = dm.parts["val"]
    with torch.no_grad():
        err = ((model(X) - Y).abs() / Y).mean()
        mean = Y[None].new_tensor(dm.parts["train"][1].mean(0))
        err_mean = ((mean - Y).abs() / Y).mean()
        untrained.fit_normalisation(*dm.parts["train"][:2])
        err0 = ((untrained(X) - Y).abs() / Y).mean()
    assert err < 0.5 * err_mean and err < 0.5 * err0


def test_checkpoint_round_trip_gives_identical_predictions(dataset, tmp_path):
    trainer, model, dm = _train(dataset, epochs=3)
    path = tmp_path / "m.ckpt"
    trainer.save_checkpoint(path)
    s = Surrogate.load(path)
    X = dm.parts["test"][0]
    with torch.no_grad():
        assert torch.equal(s.predict(X).frequencies_hz, model.eval()(X))
    assert s.meta["features"] == ["rim_radius_outer", "bearing_k", "rpm"] and s.meta["n_modes"] == 4
    assert "torchrotor" in s.meta["versions"]


def test_predict_takes_dicts_and_tensors_and_keeps_shapes(dataset, tmp_path):
    trainer, model, dm = _train(dataset, epochs=2)
    trainer.save_checkpoint(tmp_path / "m.ckpt")
    s = Surrogate.load(tmp_path / "m.ckpt")
    one = s.predict({"rim_radius_outer": 1.8}, rpm=1500.0).frequencies_hz
    assert one.shape == (4,)
    grid = s.predict(
        {"rim_radius_outer": torch.tensor([1.65, 1.7, 1.8])}, rpm=torch.tensor([0.0, 1000.0])
    ).frequencies_hz
    assert grid.shape == (3, 2, 4)
    designs = torch.tensor([[1.7, 2e9], [1.8, 3e9]])
    assert s.predict(designs, rpm=torch.tensor([0.0, 500.0, 900.0])).frequencies_hz.shape == (2, 3, 4)
    full = torch.tensor([[1.7, 2e9, 100.0]], dtype=torch.float64)  # the same numbers as the dict's
    assert torch.equal(
        s.predict(full).frequencies_hz,
        s.predict({"rim_radius_outer": 1.7, "bearing_k": 2e9}, rpm=[100.0]).frequencies_hz,
    )
    f = grid[0, 0]
    assert torch.all(f[1:] >= f[:-1])  # ascending


def test_queries_outside_the_training_ranges_are_refused_or_flagged(dataset, tmp_path):
    trainer, model, dm = _train(dataset, epochs=1)
    trainer.save_checkpoint(tmp_path / "m.ckpt")
    s = Surrogate.load(tmp_path / "m.ckpt")
    with pytest.raises(DomainError, match=r"rim_radius_outer = 2\.1 is outside the training range \[1\.6, 1\.9\]"):
        s.predict({"rim_radius_outer": 2.1}, rpm=0.0)
    with pytest.raises(DomainError, match="rpm"):
        s.predict({"rim_radius_outer": 1.7}, rpm=4000.0)
    p = s.predict({"rim_radius_outer": torch.tensor([1.7, 2.1])}, rpm=0.0, outside="flag")
    assert p.in_domain.tolist() == [True, False] and torch.isfinite(p.frequencies_hz).all()
    with pytest.raises(ValueError, match="unknown design numbers"):
        s.predict({"rim_raduis": 1.7}, rpm=0.0)


def test_train_py_runs_through_lightning_cli_deterministically(dataset, tmp_path):
    import train

    def run(out):
        args = [
            "fit",
            "--config",
            str(ROOT / "data" / "surrogate.yaml"),
            "--data.data_dir",
            str(dataset),
            "--data.n_modes",
            "4",
            "--model.hidden",
            "16",
            "--model.layers",
            "2",
            "--trainer.max_epochs",
            "3",
            "--trainer.enable_progress_bar",
            "false",
            "--trainer.logger.init_args.save_dir",
            str(out),
            "--checkpoint.dirpath",
            str(out),
        ]
        train.main(args)
        return torch.load(out / "best.ckpt", weights_only=False)["state_dict"]

    a, b = run(tmp_path / "a"), run(tmp_path / "b")
    assert all(torch.equal(a[k], b[k]) for k in a)
    assert list((tmp_path / "a" / "logs").rglob("metrics.csv"))

"""The Lightning surrogate on a tiny generated dataset: whirl branches as targets, the calibrated
band, the file it ships as, verify=True, train.py (issues 6 and 15)."""

import json

import numpy as np
import pytest
import torch
from conftest import ROOT

lightning = pytest.importorskip("lightning")

from surrogate import DomainError, Surrogate  # noqa: E402
from surrogate.data import FrequencyData, read_rows, split_geometries  # noqa: E402
from surrogate.files import FORMAT, export, read  # noqa: E402
from surrogate.model import FrequencySurrogate  # noqa: E402
from surrogate.network import BAND  # noqa: E402
from surrogate.targets import branch_targets, exact_branches  # noqa: E402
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
spacing = "stratified"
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
    generate(space, 64, d / "ds", shard_size=16, progress=False)
    return d / "ds"


def train_small(dataset, epochs=40, seed=0, members=3):
    lightning.seed_everything(seed, workers=True)
    dm = FrequencyData(str(dataset), n_per_whirl=2, batch_size=64, seed=0)
    model = FrequencySurrogate(
        dm.n_inputs, dm.n_outputs, hidden=32, layers=2, members=members, lr=1e-2, log_features=dm.log_features
    )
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
    model.network.calibrate(*dm.parts["val"][:2])
    return trainer, model, dm


@pytest.fixture(scope="module")
def trained(dataset, tmp_path_factory):
    trainer, model, dm = train_small(dataset)
    path = tmp_path_factory.mktemp("model") / "m.ckpt"
    trainer.save_checkpoint(path)
    return path, model, dm


def test_branches_split_by_whirl_each_ascending_with_gaps():
    # |f| ascending as the dataset keeps them; whirl +1 / -1 / 0
    f = np.array([[10.0, -10.5, 20.0, -30.0, 31.0, -40.0]])
    whirl = np.array([[1, -1, 1, -1, 1, -1]])
    y, gap = branch_targets(f, whirl, 2)
    assert y.tolist() == [[10.0, 20.0, -10.5, -30.0]]
    # F1's nearest other mode is B1 (0.5 Hz of 10), F2's is F1 or B1 (9.5 of 20), B2's is F3 (1 of 30)
    assert np.allclose(gap, [[0.05, 9.5 / 20, 0.5 / 10.5, 1 / 30]], rtol=1e-14)
    y3, _ = branch_targets(f, whirl, 4)  # only 3 of each: the fourth is NaN
    assert np.isnan(y3[0, 3]) and np.isnan(y3[0, 7]) and y3[0, 2] == 31.0


def test_dataset_rows_are_the_exact_solvers_branches_at_their_stratified_speeds(dataset):
    manifest, space, sample, X, Y = read_rows(dataset, 2)
    rpm = X[:, -1]
    assert len(np.unique(rpm)) > 4 * 2  # each shard its own speeds: more than one grid's
    rows = np.isin(sample, [0, 17])  # a geometry of the first shard and one of the second
    values, speeds = X[rows][:, :-1].reshape(2, 4, -1)[:, 0], rpm[rows].reshape(2, 4)
    exact, _ = exact_branches(space, values, speeds, 2)
    assert np.allclose(exact.reshape(-1, 4), Y[rows], rtol=1e-12)
    assert (Y[:, :2] > 0).all() and (Y[:, 2:] < 0).all()


def test_split_keeps_every_geometry_in_one_part(dataset):
    dm = FrequencyData(str(dataset), n_per_whirl=2, seed=0)
    ids = [set(dm.parts[p][2].tolist()) for p in ("train", "val", "test")]
    assert all(not (a & b) for a, b in ((ids[0], ids[1]), (ids[0], ids[2]), (ids[1], ids[2])))
    assert sum(len(s) for s in ids) == 64
    a = split_geometries(np.arange(100), 0.1, 0.1, 5)
    b = split_geometries(np.arange(100), 0.1, 0.1, 5)
    assert all(np.array_equal(x, y) for x, y in zip(a, b))
    with pytest.raises(ValueError, match="n_per_whirl = 4: the dataset keeps only 6 modes"):
        FrequencyData(str(dataset), n_per_whirl=4)


def test_training_reduces_the_error_below_the_mean_and_the_untrained_network(trained):
    _, model, dm = trained
    untrained = FrequencySurrogate(dm.n_inputs, dm.n_outputs, hidden=32, layers=2, members=3)
    untrained.network.fit_normalisation(*dm.parts["train"][:2])
    X, Y, _ = dm.parts["test"]
    with torch.no_grad():

        def err(f):
            return ((f - Y.abs()).abs() / Y.abs()).mean()

        mean = dm.parts["train"][1].abs().mean(0)
        assert err(model.network(X)[0]) < 0.5 * err(mean) and err(model.network(X)[0]) < 0.5 * err(untrained(X)[0])


def test_the_band_holds_the_stated_fraction_of_the_errors_it_was_calibrated_on(trained):
    _, model, dm = trained
    X, Y, _ = dm.parts["val"]
    with torch.no_grad():
        f, band = model.network(X)
    inside = ((f - Y.abs()).abs() / Y.abs() <= band * (1 + 1e-9)).double().mean(0)
    # the quantile of N ratios: BAND of them inside, to one row of each branch
    assert torch.allclose(inside, torch.full_like(inside, BAND), atol=1.5 / len(X))
    spread = model.network.log_frequencies(X)[1]
    assert bool((spread > 0).all())  # members trained from different starts disagree


def test_checkpoint_and_exported_file_give_identical_predictions(trained, tmp_path):
    path, model, dm = trained
    exported = export(path, tmp_path / "s.pt", {"command": "test"})
    X = dm.parts["test"][0]
    with torch.no_grad():
        f, band = model.eval().network(X)
    for p in (path, exported):
        s = Surrogate.load(p)
        pred = s.predict(X)
        assert torch.equal(pred.frequencies_hz.abs(), f) and torch.equal(pred.band, band)
        assert s.branches == ("F1", "F2", "B1", "B2") and s.features == ["rim_radius_outer", "bearing_k", "rpm"]
    meta = torch.load(exported, weights_only=True)["meta"]  # plain types: loadable without trusting pickles
    assert meta["provenance"] == {"command": "test"} and "torchrotor" in meta["versions"]
    record = json.loads((tmp_path / "s.json").read_text())
    assert record["command"] == "test" and len(record["sha256"]) == 64


def test_files_of_another_format_are_refused_by_name(trained, tmp_path):
    path, _, _ = trained
    torch.save({"format": "something/1"}, tmp_path / "other.pt")
    with pytest.raises(ValueError, match="format 'something/1' is not a torchrotor surrogate of format"):
        read(tmp_path / "other.pt")
    (tmp_path / "junk.pt").write_bytes(b"not a torch file")
    with pytest.raises(ValueError, match="junk.pt: not a torchrotor surrogate file"):
        read(tmp_path / "junk.pt")
    old = torch.load(path, weights_only=False)
    del old["torchrotor_surrogate"]["branches"]  # an issue-6 model: sorted |f|
    torch.save(old, tmp_path / "old.ckpt")
    with pytest.raises(ValueError, match="older format"):
        read(tmp_path / "old.ckpt")
    raw = torch.load(path, weights_only=False)
    raw["state_dict"]["network.band_scale"].fill_(float("nan"))
    torch.save(raw, tmp_path / "uncalibrated.ckpt")
    with pytest.raises(ValueError, match="not calibrated"):
        export(tmp_path / "uncalibrated.ckpt", tmp_path / "u.pt", {})
    assert FORMAT.startswith("torchrotor-surrogate/")


def test_predict_keeps_shapes_and_whirl_signs(trained):
    s = Surrogate.load(trained[0])
    one = s.predict({"rim_radius_outer": 1.8}, rpm=1500.0)
    assert one.frequencies_hz.shape == (4,) and one.band.shape == (4,) and one.verified.shape == ()
    grid = s.predict({"rim_radius_outer": torch.tensor([1.65, 1.7, 1.8])}, rpm=torch.tensor([0.0, 1000.0]))
    assert grid.frequencies_hz.shape == (3, 2, 4)
    assert bool((grid.forward_hz > 0).all()) and bool((grid.backward_hz < 0).all())
    assert torch.equal(grid.band_hz, grid.frequencies_hz.abs() * grid.band)
    designs = torch.tensor([[1.7, 2e9], [1.8, 3e9]])
    assert s.predict(designs, rpm=torch.tensor([0.0, 500.0, 900.0])).frequencies_hz.shape == (2, 3, 4)
    full = torch.tensor([[1.7, 2e9, 100.0]], dtype=torch.float64)
    assert torch.equal(
        s.predict(full).frequencies_hz,
        s.predict({"rim_radius_outer": 1.7, "bearing_k": 2e9}, rpm=[100.0]).frequencies_hz,
    )


def test_verify_re_solves_exactly_the_queries_whose_band_is_too_wide(trained):
    s = Surrogate.load(trained[0])
    design = {"rim_radius_outer": torch.tensor([1.65, 1.85]), "bearing_k": torch.tensor([1.5e9, 4e9])}
    rpm = torch.tensor([100.0, 1700.0, 2900.0])
    plain = s.predict(design, rpm=rpm)
    tolerance = float(plain.band.amax(-1).median())
    p = s.predict(design, rpm=rpm, verify=True, tolerance=tolerance)
    wide = plain.band.amax(-1) > tolerance
    assert torch.equal(p.verified, wide) and bool(wide.any()) and bool((~wide).any())
    values = np.array([[1.65, 1.5e9], [1.85, 4e9]])
    exact, _ = exact_branches(s.space, values, rpm.numpy(), 2)
    got = p.frequencies_hz.numpy()
    # re-solved at fewer speeds than here: the reduced solve's basis follows the speeds solved
    # together, so the two agree to its error estimate, not to round-off
    assert np.allclose(got[wide.numpy()], exact[wide.numpy()], rtol=1e-6)
    assert torch.equal(p.frequencies_hz[~wide], plain.frequencies_hz[~wide]) and bool((p.band[wide] == 0).all())
    with pytest.raises(ValueError, match="tolerance = -1"):
        s.predict(design, rpm=rpm, verify=True, tolerance=-1)


def test_queries_outside_the_training_ranges_are_refused_or_flagged(trained):
    s = Surrogate.load(trained[0])
    with pytest.raises(DomainError, match=r"rim_radius_outer = 2\.1 is outside the training range \[1\.6, 1\.9\]"):
        s.predict({"rim_radius_outer": 2.1}, rpm=0.0)
    with pytest.raises(DomainError, match="rpm"):
        s.predict({"rim_radius_outer": 1.7}, rpm=4000.0)
    p = s.predict({"rim_radius_outer": torch.tensor([1.7, 2.1])}, rpm=0.0, outside="flag")
    assert p.in_domain.tolist() == [True, False] and torch.isfinite(p.frequencies_hz).all()
    with pytest.raises(ValueError, match="unknown design numbers"):
        s.predict({"rim_raduis": 1.7}, rpm=0.0)


def test_campbell_figure_draws_both_whirl_directions(trained, tmp_path):
    s = Surrogate.load(trained[0])
    rpm, p = s.campbell({"bearing_k": 2e9}, rpm=np.linspace(0, 3000, 7), path=tmp_path / "c.png")
    assert p.frequencies_hz.shape == (7, 4) and (tmp_path / "c.png").stat().st_size > 10_000


def test_the_check_draws_fresh_designs_and_speeds(trained, tmp_path):
    from surrogate.check import check

    r = check(trained[0], samples=8, speeds=3, out_dir=tmp_path, progress=False)
    assert r["queries"] == 24 and len(r["per_branch"]) == 4 and len(r["by_speed"]) == 6
    speeds = {round(b["rpm_low"]) for b in r["by_speed"] if b["queries"]}
    assert len(speeds) >= 2  # uniform over the range, not one grid point
    assert 0 <= r["band_coverage"]["all"] <= 1 and r["threads"]["torch_threads"] >= 1
    assert r["at_crossings"]["queries"] + r["away_from_crossings"]["queries"] == r["all"]["queries"]
    assert set(r["goals"]) == {"p95", "max", "speedup", "coverage"}
    for name in ("check.json", "error_histogram.png", "error_vs_design.png", "campbell_overlay.png"):
        assert (tmp_path / name).is_file()
    with pytest.raises(ValueError, match="training dataset's"):
        check(trained[0], samples=2, seed=3)


def test_train_py_is_deterministic_and_writes_logs_and_the_model_next_to_the_checkpoint(dataset, tmp_path):
    import train

    def run(out):
        args = [
            "fit",
            "--config",
            str(ROOT / "data" / "surrogate.yaml"),
            "--data.data_dir",
            str(dataset),
            "--data.n_per_whirl",
            "2",
            "--model.hidden",
            "16",
            "--model.layers",
            "2",
            "--model.members",
            "2",
            "--trainer.max_epochs",
            "3",
            "--trainer.enable_progress_bar",
            "false",
            "--checkpoint.dirpath",
            str(out),
        ]
        threads = torch.get_num_threads()
        try:
            train.main(args)
        finally:  # train.py sets its --threads in this process: put the suite's back
            torch.set_num_threads(threads)
        return torch.load(out / "best.ckpt", weights_only=False)["state_dict"]

    a, b = run(tmp_path / "a"), run(tmp_path / "b")
    assert all(torch.equal(a[k], b[k]) for k in a)
    assert list((tmp_path / "a" / "logs").rglob("metrics.csv"))  # the logs follow --checkpoint.dirpath
    s = Surrogate.load(tmp_path / "a" / "surrogate.pt")
    provenance = s.meta["provenance"]
    assert provenance["seed_everything"] == 0 and len(provenance["dataset_manifest_sha256"]) == 64
    assert provenance["threads"] == 1 and not bool(s.network.band_scale.isnan().any())


def test_the_networks_answers_are_sorted_within_each_whirl_so_its_outputs_may_cross():
    """Two branches of one direction that cross have a kink in their ascending targets; the
    network's raw outputs are sorted before the loss, so any order of them gives the same loss
    and the same answer (min and max of two smooth lines: the kink is exact)."""
    from surrogate.network import FrequencyNetwork

    torch.manual_seed(0)
    net = FrequencyNetwork(3, 6, hidden=8, layers=1, members=2)
    x, y = torch.rand(16, 3, dtype=torch.float64), 1 + torch.rand(16, 6, dtype=torch.float64)
    logs = net.members_log(x)
    assert bool((logs[..., 1:3] >= logs[..., 0:2]).all()) and bool((logs[..., 4:] >= logs[..., 3:5]).all())
    loss = net.loss(x, y)
    last = net.ensemble.weights[-1].data, net.ensemble.biases[-1].data
    with torch.no_grad():  # swap forward outputs 0 and 2 and backward outputs 3 and 5 of the last layer
        order = torch.tensor([2, 1, 0, 5, 4, 3])
        net.ensemble.weights[-1].data, net.ensemble.biases[-1].data = last[0][..., order], last[1][..., order]
        net.y_mean.copy_(net.y_mean[order])
        net.y_std.copy_(net.y_std[order])
    assert torch.allclose(net.members_log(x), logs, rtol=1e-6) and torch.isclose(net.loss(x, y), loss, rtol=1e-5)

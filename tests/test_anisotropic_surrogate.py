"""The surrogate on a dataset of anisotropic, cross-coupled bearings (issue 28, item 2): rows in
the stationary form, branches by each mode's dominant circle, trained and checked as the
isotropic one is (tests/test_surrogate.py)."""

import numpy as np
import pytest
import torch
from conftest import ROOT

lightning = pytest.importorskip("lightning")

from test_surrogate import train_small  # noqa: E402

from surrogate.data import read_rows  # noqa: E402
from surrogate.targets import exact_branches  # noqa: E402
from torchrotor.dataset import generate  # noqa: E402

SPACE = """
base = "{base}"
[[parameters]]
name = "bearing_k_yy"
paths = ["bearings[*].k_yy"]
low = 6.0e8
high = 2.0e9
distribution = "log-uniform"
[[parameters]]
name = "bearing_k_yx"
paths = ["bearings[*].k_yx"]
low = -4.0e8
high = -1.0e8
[speed]
rpm_low = 300.0
rpm_high = 3000.0
count = 4
spacing = "stratified"
[outputs]
modes = 8
[sampling]
seed = 3
[basis]
bending = 8
shear = 2
disk = 1
"""


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    d = tmp_path_factory.mktemp("anisotropic_surrogate")
    space = d / "space.toml"
    space.write_text(SPACE.format(base=(ROOT / "data" / "turbine_generator_anisotropic.toml").as_posix()))
    generate(space, 48, d / "ds", shard_size=16, progress=False)
    return d / "ds"


def test_rows_give_the_exact_solvers_branches_by_dominant_whirl(dataset):
    """The training targets of two geometries equal the stationary solver's branches at their
    speeds (1e-12): F1, F2 the lowest mostly-forward modes (> 0), B1, B2 mostly-backward (< 0)."""
    manifest, space, sample, X, Y = read_rows(dataset, 2)
    assert space.outputs.form == "stationary" and len(np.unique(sample)) >= 40
    rows = np.isin(sample, [0, 17])
    values, speeds = X[rows][:, :-1].reshape(2, 4, -1)[:, 0], X[rows][:, -1].reshape(2, 4)
    exact, _ = exact_branches(space, values, speeds, 2)
    assert np.allclose(exact.reshape(-1, 4), Y[rows], rtol=1e-12)
    assert (Y[:, :2] > 0).all() and (Y[:, 2:] < 0).all()


def test_the_surrogate_trains_on_it_and_the_check_reports_it(dataset, tmp_path):
    """Trained as tests/test_surrogate.py trains (40 epochs, 3 members), it beats the training
    mean on held-out geometries, and `surrogate.check` reports per branch, its bands and figures."""
    from surrogate.check import check

    trainer, model, dm = train_small(dataset)
    X, Y, _ = dm.parts["test"]
    with torch.no_grad():
        error = ((model.network(X)[0] - Y.abs()).abs() / Y.abs()).mean()
    # below the training mean's error (0.55 of it measured; not the isotropic test's 0.5: a branch
    # whose dominant whirl changes with the design jumps between modes, as B2 here does, 14 -> 34 Hz)
    assert error < 0.7 * ((dm.parts["train"][1].abs().mean(0) - Y.abs()).abs() / Y.abs()).mean()
    path = tmp_path / "m.ckpt"
    trainer.save_checkpoint(path)
    r = check(path, samples=6, speeds=3, out_dir=tmp_path, progress=False)
    assert r["queries"] == 18 and [b["branch"] for b in r["per_branch"]] == ["F1", "F2", "B1", "B2"]
    assert 0 <= r["band_coverage"]["all"] <= 1 and np.isfinite(r["all"]["p95"])
    assert (tmp_path / "check.json").is_file() and (tmp_path / "campbell_overlay.png").is_file()

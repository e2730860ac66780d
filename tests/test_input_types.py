"""Every public entry point takes the number types a user's process hands it (issue 12, item 1).

This file runs with torch's own default dtype (float32), as a user's process does: nothing here
or in conftest.py sets it.  Each entry point gets Python numbers, lists, numpy arrays and
tensors of float32 and float64 (and numpy/torch integers for counts); its results must agree
with those for float64 input to 1e-12 (relative).  The values are exact in float32 or are the
ends of the range they are checked against (the shaft's length, a disk's hub, a training
range), where float32 round-off must be tolerated and moved onto the end: float32(23.599) is
23.599000930786133, past the shaft.
"""

import json

import matplotlib
import numpy as np
import pytest
import torch
from conftest import PAPER_ROTOR

import torchrotor as tr
from torchrotor.analyses.campbell import campbell
from torchrotor.dataset import DesignSpace
from torchrotor.plots.figures import plot_campbell, plot_mode_shapes
from torchrotor.validation import RotorValidationError

matplotlib.use("Agg")
import matplotlib.pyplot as plt

RTOL = 1e-12
SMALL = dict(family="paper", bending=10, shear=4, disk=1)

# how a user may hold an array of numbers, and a single number
ARRAYS = {
    "list of floats": lambda v: [float(x) for x in v],
    "list of numpy float32": lambda v: [np.float32(x) for x in v],
    "list of 0-d tensors": lambda v: [torch.tensor(x) for x in v],
    "numpy float32": lambda v: np.asarray(v, dtype=np.float32),
    "numpy float64": lambda v: np.asarray(v, dtype=np.float64),
    "torch default dtype": lambda v: torch.tensor(v),
    "torch float32": lambda v: torch.tensor(v, dtype=torch.float32),
    "torch float64": lambda v: torch.tensor(v, dtype=torch.float64),
}
SCALARS = {
    "float": float,
    "numpy float32": np.float32,
    "numpy float64": np.float64,
    "torch default dtype": torch.tensor,
    "torch float32": lambda v: torch.tensor(v, dtype=torch.float32),
    "torch float64": lambda v: torch.tensor(v, dtype=torch.float64),
}
INTEGERS = {
    "int": int,
    "numpy int64": np.int64,
    "numpy int32": np.int32,
    "torch int64": lambda v: torch.tensor(v),
    "torch int32": lambda v: torch.tensor(v, dtype=torch.int32),
}
NOT_INTEGERS = [True, np.bool_(True), torch.tensor(True), 3.0, np.float64(3.0), torch.tensor(3.0), "3"]


def close(a, b, rtol=RTOL):
    """a and b (tensors or arrays) agree elementwise to rtol of |b|, NaN where both are NaN."""
    a, b = torch.as_tensor(np.asarray(a)), torch.as_tensor(np.asarray(b))
    assert a.shape == b.shape and a.dtype == b.dtype, (a.shape, b.shape, a.dtype, b.dtype)
    both_nan = a.isnan() & b.isnan()
    ok = ((a - b).abs() <= rtol * b.abs()) | both_nan
    assert bool(ok.all()), ((a - b).abs() / b.abs()).nan_to_num(0).max()
    return True


def test_this_file_runs_with_torchs_own_default_dtype():
    assert torch.get_default_dtype() == torch.float32
    assert torch.tensor([1.5]).dtype == torch.float32


@pytest.fixture(scope="module")
def rotor():
    return tr.Rotor.from_toml(PAPER_ROTOR).with_basis(**SMALL)


@pytest.fixture(scope="module")
def modes(rotor):
    return tr.solve(rotor, rpm=[0.0, 3000.0])


# --- solve ----------------------------------------------------------------------------------------


@pytest.mark.parametrize("kind", ARRAYS)
def test_solve_takes_speeds_of_any_type(rotor, modes, kind):
    got = tr.solve(rotor, rpm=ARRAYS[kind]([0.0, 3000.0]))
    assert got.omega.dtype == torch.float64 and got.eigenvalues.dtype == torch.complex128
    assert close(got.omega, modes.omega) and close(got.eigenvalues, modes.eigenvalues)


@pytest.mark.parametrize("kind", SCALARS)
def test_solve_takes_one_speed_of_any_type(rotor, modes, kind):
    got = tr.solve(rotor, rpm=SCALARS[kind](3000.0))
    assert close(got.eigenvalues[:, 0], modes.eigenvalues[:, 1])


# --- Modes ----------------------------------------------------------------------------------------


@pytest.mark.parametrize("kind", INTEGERS)
def test_lowest_takes_any_integer(modes, kind):
    n = INTEGERS[kind](10)
    assert torch.equal(modes.lowest(n).eigenvalues, modes.lowest(10).eigenvalues)
    assert torch.equal(modes.lowest(n, "forward").eigenvalues, modes.lowest(10, "forward").eigenvalues)
    rows = modes.table(INTEGERS[kind](0), INTEGERS[kind](1), n_modes=INTEGERS[kind](3))
    assert rows == modes.table(0, 1, n_modes=3)


@pytest.mark.parametrize("n", NOT_INTEGERS + [-1, np.int64(-1)], ids=repr)
def test_lowest_refuses_what_is_not_a_count(modes, n):
    with pytest.raises(ValueError, match="must be a non-negative integer"):
        modes.lowest(n)


@pytest.mark.parametrize("kind", ["list", "numpy int64", "numpy int32", "torch int64", "torch int32"])
def test_select_takes_integer_indices_of_any_type(modes, kind):
    index = [0, 2, 5]
    given = {
        "list": index,
        "numpy int64": np.array(index),
        "numpy int32": np.array(index, dtype=np.int32),
        "torch int64": torch.tensor(index),
        "torch int32": torch.tensor(index, dtype=torch.int32),
    }[kind]
    assert torch.equal(modes.select(given).eigenvalues, modes.select(torch.tensor(index)).eigenvalues)


def test_select_refuses_float_indices(modes):
    with pytest.raises(ValueError, match="must be integers"):
        modes.select(torch.tensor([0.0, 2.0]))


@pytest.mark.parametrize("kind", ARRAYS)
def test_shaft_deflection_takes_positions_of_any_type(rotor, modes, kind):
    L = rotor.length  # 23.599: float32 rounds it up, past the shaft
    x = [0.0, 0.25, 5.5, 11.75, 20.125, L]
    got = modes.shaft_deflection(ARRAYS[kind](x))
    assert close(got, modes.shaft_deflection(torch.tensor(x, dtype=torch.float64)))


def test_shaft_deflection_takes_a_float32_linspace_to_the_shaft_end(rotor, modes):
    """README's example, in a plain process: torch.linspace ends at float32(length) > length."""
    x = torch.linspace(0, rotor.length, 200)
    assert x.dtype == torch.float32 and float(x[-1]) > rotor.length
    got = modes.shaft_deflection(x)
    assert close(got, modes.shaft_deflection(x.double()))
    assert close(got[..., -1], modes.shaft_deflection([rotor.length])[..., 0])


@pytest.mark.parametrize("x", [-1e-4, 23.599 * (1 + 1e-5), float("nan"), 30.0])
def test_shaft_deflection_still_refuses_positions_off_the_shaft(modes, x):
    with pytest.raises(ValueError, match="must lie on the shaft"):
        modes.shaft_deflection(torch.tensor([1.0, x], dtype=torch.float64))


@pytest.mark.parametrize("kind", ARRAYS)
def test_disk_deflection_takes_radii_of_any_type(modes, kind):
    r = [0.38, 0.5, 0.75, 1.0, 1.25, 1.5, 1.75]  # hub 0.38: float32 rounds it into the shaft
    got = modes.disk_deflection(0, ARRAYS[kind](r))
    assert close(got, modes.disk_deflection(0, np.array(r)))


@pytest.mark.parametrize("kind", INTEGERS)
def test_disk_deflection_takes_the_disk_number_as_any_integer(modes, kind):
    r = torch.linspace(0.38, 1.75, 50)  # README's example, float32
    got = modes.disk_deflection(INTEGERS[kind](0), r)
    assert close(got, modes.disk_deflection(0, r.double()))


def test_disk_deflection_still_refuses_radii_off_the_disk_and_bad_disk_numbers(modes):
    for r in ([0.37, 1.0], [1.0, 1.76], [float("nan")]):
        with pytest.raises(ValueError, match="must lie on disk 0"):
            modes.disk_deflection(0, torch.tensor(r))
    for disk in (True, 0.0, torch.tensor(0.0), 4, -1):
        with pytest.raises(ValueError, match="this rotor has disks 0..3"):
            modes.disk_deflection(disk, [1.0])


# --- Campbell diagrams and plots ------------------------------------------------------------------

SWEEP = [0.0, 1000.0, 2000.0, 3000.0]


@pytest.fixture(scope="module")
def sweep(rotor):
    return campbell(rotor, rpm=np.array(SWEEP))


@pytest.mark.parametrize("kind", ARRAYS)
def test_campbell_takes_speeds_of_any_type(rotor, sweep, kind):
    got = campbell(rotor, rpm=ARRAYS[kind](SWEEP), chunk=np.int64(8))
    assert got.rpm.dtype == np.float64 and got.labels == sweep.labels
    for name in ("rpm", "shaft_view_hz", "rotating_hz", "damping_ratio", "disk_view_hz"):
        assert close(getattr(got, name), getattr(sweep, name)), name


@pytest.mark.parametrize("kind", ARRAYS)
def test_critical_speeds_and_margins_take_numbers_of_any_type(sweep, kind):
    ref = sweep.critical_speeds(orders=[1.0, 2.0], refine=False)
    assert ref and sweep.critical_speeds(orders=ARRAYS[kind]([1.0, 2.0]), refine=False) == ref
    ref = sweep.separation_margins((2850.0, 3150.0), window_hz=20.0)  # refined: the lowest branches only
    assert (
        ref
        and sweep.separation_margins(ARRAYS[kind]([2850.0, 3150.0]), window_hz=SCALARS["numpy float32"](20.0)) == ref
    )


def _lines(fig):
    return [(line.get_xdata(), line.get_ydata()) for ax in fig.axes for line in ax.lines]


def _same_figure(a, b):
    la, lb = _lines(a), _lines(b)
    plt.close(a)
    plt.close(b)
    assert len(la) == len(lb) and la
    for (xa, ya), (xb, yb) in zip(la, lb):
        assert close(np.asarray(xa, dtype=np.float64), np.asarray(xb, dtype=np.float64))
        assert close(np.asarray(ya, dtype=np.float64), np.asarray(yb, dtype=np.float64))
    return True


@pytest.mark.parametrize("kind", ["numpy float32", "torch default dtype", "torch float64"])
@pytest.mark.parametrize("view", ["shaft", "disk"])
def test_plot_campbell_takes_orders_and_window_of_any_type(sweep, kind, view):
    ref = plot_campbell(sweep, view=view, orders=(1.0, 2.0), window_hz=300.0)
    got = plot_campbell(sweep, view=view, orders=ARRAYS[kind]([1.0, 2.0]), window_hz=SCALARS[kind](300.0))
    assert _same_figure(got, ref)


@pytest.mark.parametrize("kind", ["numpy int64", "torch int64"])
def test_plot_mode_shapes_takes_counts_of_any_type_and_float32_speeds(rotor, modes, kind):
    ref = plot_mode_shapes([("elastic", modes)], n_modes=3, speed=1)
    rpm = torch.tensor([0.0, 3000.0])  # float32, as a user makes it
    got = plot_mode_shapes([("elastic", tr.solve(rotor, rpm=rpm))], n_modes=INTEGERS[kind](3), speed=INTEGERS[kind](1))
    assert _same_figure(got, ref)


# --- rotors ---------------------------------------------------------------------------------------

# exact in float32, or the end of the range it is checked against (shaft length, shaft radius)
CHANGES = {
    "disks[0].rim_radius": 1.625,
    "bearings[*].k": 2.5e9,
    "bearings[3].position": 23.599,
    "disks[0].hub_radius": 0.38,
    "disks[1].position": 4.5,
    "bearings[0].c": 6.5e5,
}


@pytest.mark.parametrize("kind", SCALARS)
def test_with_values_takes_numbers_of_any_type(rotor, kind):
    ref = rotor.with_values(CHANGES)
    got = rotor.with_values({path: SCALARS[kind](v) for path, v in CHANGES.items()})
    assert got == ref
    assert all(type(getattr(b, f)) is float for b in got.bearings for f in ("position", "k", "c"))
    assert close(tr.solve(got, rpm=[3000.0]).eigenvalues, tr.solve(ref, rpm=[3000.0]).eigenvalues)


@pytest.mark.parametrize("kind", INTEGERS)
def test_basis_sizes_take_any_integer(rotor, kind):
    got = rotor.with_basis(bending=INTEGERS[kind](8), shear=INTEGERS[kind](2))
    assert got == rotor.with_basis(bending=8, shear=2) and type(got.basis.bending) is int


@pytest.mark.parametrize(
    "counts",
    [
        *[[INTEGERS[k](2), INTEGERS[k](3)] for k in INTEGERS],
        (2, 3),
        np.array([2, 3]),
        np.array([2, 3], dtype=np.int32),
        torch.tensor([2, 3]),
        torch.tensor([2, 3], dtype=torch.int32),
    ],
    ids=repr,
)
def test_elements_per_span_take_integers_of_any_type(counts):
    basis = tr.Basis(family="local", elements_per_span=counts)
    assert basis.elements_per_span == (2, 3) and all(type(n) is int for n in basis.elements_per_span)


@pytest.mark.parametrize(
    "counts", [[2.0, 3], torch.tensor([2.0, 3.0]), np.array([2.0, 3.0]), [True, 3], [0, 3]], ids=repr
)
def test_elements_per_span_still_refuse_what_is_not_a_count(counts):
    with pytest.raises(RotorValidationError, match=r"elements_per_span\[0\] = .*: must be an integer from 1 to"):
        tr.Basis(family="local", elements_per_span=counts)


@pytest.mark.parametrize(
    "value, rule",
    [
        (True, "must be a number"),
        (np.bool_(False), "must be a number"),
        (torch.tensor(True), "must be a number"),
        ("1.6", "must be a number"),
        (torch.tensor([1.6]), "must be a number"),
        (np.array([1.6]), "must be a number"),
        (torch.tensor(1.6 + 0j), "must be a number"),
        (torch.tensor(float("nan")), "must be finite"),
        (np.float32("inf"), "must be finite"),
        (np.float32(-1.6), "must be positive"),
        (torch.tensor(0.2), "must be larger than hub_radius"),
    ],
    ids=repr,
)
def test_with_values_still_refuses_what_is_not_a_valid_number(rotor, value, rule):
    with pytest.raises(RotorValidationError, match=rule):
        rotor.with_values({"disks[0].rim_radius": value})


@pytest.mark.parametrize("value", [True, torch.tensor(True), 8.0, torch.tensor(8.0), np.float32(8)], ids=repr)
def test_basis_sizes_still_refuse_what_is_not_an_integer(rotor, value):
    with pytest.raises(RotorValidationError, match="basis.bending = .*: must be an integer"):
        rotor.with_basis(bending=value)


@pytest.mark.parametrize(
    "path, value, rule",
    [
        ("bearings[3].position", 23.599 * (1 + 1e-5), "must lie on the shaft"),
        ("bearings[0].position", -1e-4, "must lie on the shaft"),
        ("disks[0].position", np.float32(23.7), "must lie on the shaft"),
        ("disks[0].hub_radius", 0.38 * (1 - 1e-6), "must not be smaller than the shaft's outer radius"),
        ("sections[1].start", 0.23 * (1 + 1e-6), "leaves a gap after sections\\[0\\]"),
    ],
)
def test_rotor_range_checks_still_refuse_values_beyond_round_off(rotor, path, value, rule):
    with pytest.raises(RotorValidationError, match=rule):
        rotor.with_values({path: value})


def test_a_float32_section_boundary_touches_its_float64_neighbour(rotor):
    got = rotor.with_values({"sections[1].start": np.float32(0.23)})
    assert got == rotor and got.sections[1].start == got.sections[0].end


# --- design spaces --------------------------------------------------------------------------------

SPACE = {
    "base": PAPER_ROTOR.name,
    "basis": {"family": "paper", "bending": 8, "shear": 2, "disk": 1},
    "parameters": [
        {
            "name": "rim_radius_inner",
            "paths": ["disks[1].rim_radius", "disks[2].rim_radius"],
            "low": 1.375,
            "high": 1.75,
        },
        {"name": "bearing_k", "paths": ["bearings[*].k"], "low": 1.0e9, "high": 4.0e9, "distribution": "log-uniform"},
    ],
    "speed": {"rpm_low": 0.0, "rpm_high": 3000.0, "count": 3},
    "outputs": {"modes": 4},
    "sampling": {"seed": 3},
}
REALS = [
    ("parameters", 0, "low"),
    ("parameters", 0, "high"),
    ("parameters", 1, "low"),
    ("parameters", 1, "high"),
    ("speed", None, "rpm_low"),
    ("speed", None, "rpm_high"),
]
INTS = [("speed", None, "count"), ("outputs", None, "modes"), ("sampling", None, "seed"), ("basis", None, "bending")]


def _space_with(real, integer):
    table = json.loads(json.dumps(SPACE))
    for keys, convert in ((REALS, real), (INTS, integer)):
        for top, i, key in keys:
            part = table[top] if i is None else table[top][i]
            part[key] = convert(part[key])
    return table


@pytest.mark.parametrize("kind", SCALARS)
def test_design_space_takes_numbers_of_any_type(kind, tmp_path):
    base_dir = PAPER_ROTOR.parent
    ref = DesignSpace.from_dict(SPACE, base_dir=base_dir)
    integer = {"float": int, "numpy float32": np.int32, "numpy float64": np.int64}.get(kind, torch.tensor)
    got = DesignSpace.from_dict(_space_with(SCALARS[kind], integer), base_dir=base_dir)
    assert got.table == ref.table and json.dumps(got.to_dict()) == json.dumps(ref.to_dict())
    assert got.parameters == ref.parameters and got.speed == ref.speed and got.outputs == ref.outputs
    assert got.sampling == ref.sampling and got.rotor == ref.rotor
    assert close(got.sample(np.int64(8)), ref.sample(8)) and close(got.speed.rpm, ref.speed.rpm)
    # and the TOML form of the same numbers
    import tomli_w

    file = tmp_path / "space.toml"
    file.write_text(tomli_w.dumps({**SPACE, "base": PAPER_ROTOR.as_posix()}))
    assert close(DesignSpace.from_toml(file).sample(8), got.sample(8))


@pytest.mark.parametrize(
    "where, value, rule",
    [
        (("speed", None, "rpm_high"), torch.tensor(True), "must be a finite number"),
        (("speed", None, "rpm_high"), np.float32("nan"), "must be a finite number"),
        (("speed", None, "count"), np.float64(3.0), "must be an integer"),
        (("speed", None, "count"), np.bool_(True), "must be an integer"),
        (("outputs", None, "modes"), torch.tensor(0), "must be at least 1"),
    ],
)
def test_design_space_still_refuses_bad_numbers(where, value, rule):
    table = json.loads(json.dumps(SPACE))
    top, i, key = where
    (table[top] if i is None else table[top][i])[key] = value
    with pytest.raises(RotorValidationError, match=rule):
        DesignSpace.from_dict(table, base_dir=PAPER_ROTOR.parent)


# --- the surrogate --------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def surrogate():
    """An untrained network (its answers are arbitrary but deterministic) with a design space whose
    range ends are not exact in float32 (1.395, 1.705), as the shipped one's."""
    from surrogate import Surrogate
    from surrogate.network import FrequencyNetwork

    table = json.loads(json.dumps(SPACE))
    table["parameters"][0].update(low=1.395, high=1.705)
    space = DesignSpace.from_dict(table, base_dir=PAPER_ROTOR.parent)
    meta = {
        "design_space": {**table, "base": PAPER_ROTOR.as_posix()},
        "base_rotor": space.base.to_dict(),
        "features": ["rim_radius_inner", "bearing_k", "rpm"],
        "branches": ["F1", "F2", "B1", "B2"],
    }
    with torch.random.fork_rng():  # its own weights, whatever ran before in this process
        torch.manual_seed(0)
        network = FrequencyNetwork(3, 4, hidden=8, layers=1, members=2, log_features=[False, True, False])
    network.band_scale.fill_(2.0)
    return Surrogate(network, meta)


QUERY = {"rim_radius_inner": [1.395, 1.5, 1.705], "bearing_k": [1.0e9, 2.5e9, 4.0e9]}


@pytest.mark.parametrize("kind", ARRAYS)
def test_surrogate_takes_numbers_of_any_type_up_to_its_range_ends(surrogate, kind):
    ref = surrogate.predict(QUERY, rpm=[0.0, 3000.0])
    got = surrogate.predict({k: ARRAYS[kind](v) for k, v in QUERY.items()}, rpm=ARRAYS[kind]([0.0, 3000.0]))
    assert bool(got.in_domain.all()) and close(got.frequencies_hz, ref.frequencies_hz)


@pytest.mark.parametrize("kind", [k for k in ARRAYS if k.startswith(("numpy", "torch"))])
def test_surrogate_takes_feature_tables_of_any_type(surrogate, kind):
    table = [[1.705, 2.5e9, 3000.0], [1.5, 1.0e9, 0.0]]
    ref = surrogate.predict(torch.tensor(table, dtype=torch.float64)).frequencies_hz
    assert close(surrogate.predict(ARRAYS[kind](table)).frequencies_hz, ref)


@pytest.mark.parametrize("kind", SCALARS)
def test_surrogate_takes_one_number_of_any_type(surrogate, kind):
    """The issue's example: np.float32(1.705) is 1.7050000429..., just past the range's end."""
    ref = surrogate.predict({"rim_radius_inner": 1.705}, rpm=1500.0).frequencies_hz
    got = surrogate.predict({"rim_radius_inner": SCALARS[kind](1.705)}, rpm=SCALARS[kind](1500.0)).frequencies_hz
    assert close(got, ref)


def test_surrogate_still_refuses_queries_beyond_round_off(surrogate):
    from surrogate import DomainError

    for value in (1.7051, np.float32(1.706), 1.3949):
        with pytest.raises(DomainError, match="rim_radius_inner"):
            surrogate.predict({"rim_radius_inner": value}, rpm=0.0)
    with pytest.raises(ValueError, match=r"^rim_radius_inner = nan: NaN \(not a number\)$"):  # named NaN, not a range
        surrogate.predict({"rim_radius_inner": float("nan")}, rpm=0.0, outside="flag")
    p = surrogate.predict({"rim_radius_inner": np.array([1.705, 1.706], dtype=np.float32)}, rpm=0.0, outside="flag")
    assert p.in_domain.tolist() == [True, False]

"""Invariants of the model and of the rotor files (issue 7, items 1-4).

1. Scaling: every length times s, bearing stiffness times s, damping times s^2, speeds
   divided by s: every eigenvalue (so every frequency) is divided by s.  With density and
   modulus fixed every energy term then scales as s^3 (docs/validation.md), and the discrete
   model is built in relative coordinates (x/S, r/b, a/b, ri/ro), so it scales exactly.
   The paper's shear scaling (kGA S^2) is not dimensionally consistent and breaks it.
2. Mirror: the rotor reversed end to end (x -> L - x) has the same eigenvalues: the free-free
   functions are (anti)symmetric about mid-length, the cosines are (-1)^i symmetric, so the
   mirrored model is the original one under a +-1 diagonal change of coordinates.
3. Order: listing disks or bearings in another order changes nothing.
4. Rotor files round-trip, and fuzzed files either load and solve or give a RotorValidationError.

Eigenvalues are compared one by one, each to its nearest partner, relative to its own size.
"""

import copy
import tomllib
from pathlib import Path

import pytest
import tomli_w
import torch
from hypothesis import HealthCheck, event, example, given, settings
from hypothesis import strategies as st

import torchrotor as tr
from torchrotor.model import Rotor
from torchrotor.testing import assert_same_spectrum, mirrored, scaled
from torchrotor.validation import RotorValidationError

TURBINE = Path(__file__).resolve().parents[1] / "data" / "turbine_generator.toml"
SMALL = dict(family="paper", bending=10, shear=4, disk=1)
RPM = torch.tensor([0.0, 1500.0, 3000.0], dtype=torch.float64)  # divided by s below: float64


@pytest.fixture(scope="module")
def paper():
    """The paper's rotor with every kind of term switched on: cross-coupled stiffness and
    damping, a section with its own material and shear coefficient."""
    rotor = Rotor.from_toml(TURBINE).with_basis(**SMALL)
    return rotor.with_values(
        {
            "bearings[*].k_cross": 3e8,
            "bearings[0].c_cross": 1e5,
            "bearings[2].c_cross": -4e4,
            "sections[2].material": {"density": 7850.0, "youngs_modulus": 2.05e11, "poisson_ratio": 0.29},
            "sections[4].shear_coefficient": 0.7,
        }
    )


@pytest.fixture(scope="module")
def paper_modes(paper):
    return tr.solve(paper, rpm=RPM)


def test_the_spectrum_check_tells_spectra_apart(paper_modes):
    """torchrotor.testing.assert_same_spectrum, which the invariants below rely on, can fail."""
    lam = paper_modes.eigenvalues[0, 1]
    assert_same_spectrum(lam, lam.flip(0))  # order does not matter
    with pytest.raises(AssertionError):
        assert_same_spectrum(lam, lam * (1 + 1e-8))  # 1e-8 is ten times its tolerance
    with pytest.raises(AssertionError):
        assert_same_spectrum(lam, torch.cat([lam[:-1], lam[:1]]))  # one eigenvalue twice, one missing


# --- 1. scaling ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("s", [2.0**-7, 0.37, 3.0, 1000.0])
def test_scaling_divides_every_frequency_by_s(paper, paper_modes, s):
    modes = tr.solve(scaled(paper, s), rpm=RPM / s)
    for speed in range(len(RPM)):
        assert_same_spectrum(modes.eigenvalues[0, speed] * s, paper_modes.eigenvalues[0, speed])
    # and so every frequency, in every view; the order is the same
    f, fs = paper_modes.shaft_view_hz, modes.shaft_view_hz * s
    assert ((fs - f).abs() <= 1e-9 * f.abs()).all()
    assert torch.allclose(modes.disk_view_hz * s, paper_modes.disk_view_hz, rtol=1e-9, atol=0)
    assert torch.allclose(modes.damping_ratio, paper_modes.damping_ratio, rtol=1e-6, atol=1e-12)


@settings(max_examples=4, deadline=None)
@given(s=st.floats(0.05, 20.0))
def test_scaling_holds_for_any_factor(paper, paper_modes, s):
    modes = tr.solve(scaled(paper, s), rpm=RPM[2:] / s)
    assert_same_spectrum(modes.eigenvalues[0, 0] * s, paper_modes.eigenvalues[0, 2])


def test_paper_shear_scaling_breaks_the_scaling(paper):
    """kGA S^2 has the wrong dimensions (N m^2, not N): the paper's Table 2 behaviour is not physics."""
    on = paper.replace(paper_shear_scaling=True)
    ref = tr.solve(on, rpm=[0.0]).lowest(10, "forward").shaft_view_hz
    small = tr.solve(scaled(on, 2.0**-4), rpm=[0.0]).lowest(10, "forward").shaft_view_hz * 2.0**-4
    assert ((small - ref).abs() / ref).max() > 1e-3


# --- 2. mirror ----------------------------------------------------------------------------------------


def test_mirror_keeps_every_eigenvalue(paper, paper_modes):
    mirror = mirrored(paper)
    assert [s.outer_radius for s in mirror.sections] == [s.outer_radius for s in reversed(paper.sections)]
    assert [s.length for s in mirror.sections] == pytest.approx([s.length for s in reversed(paper.sections)], abs=1e-12)
    assert [d.position for d in mirror.disks] == pytest.approx([paper.length - d.position for d in paper.disks])
    modes = tr.solve(mirror, rpm=RPM)
    for speed in range(len(RPM)):
        assert_same_spectrum(modes.eigenvalues[0, speed], paper_modes.eigenvalues[0, speed])


def test_mirror_with_two_plate_modes_per_disk(paper):
    rotor = paper.with_basis(family="paper", bending=12, shear=4, disk=2)
    both = [tr.solve(r, rpm=[3000.0]).eigenvalues[0, 0] for r in (rotor, mirrored(rotor))]
    assert_same_spectrum(*both)


# --- 3. order -----------------------------------------------------------------------------------------


def test_order_of_disks_and_bearings_changes_nothing(paper, paper_modes):
    shuffled = paper.replace(disks=paper.disks[::-1], bearings=tuple(paper.bearings[i] for i in (2, 0, 3, 1)))
    modes = tr.solve(shuffled, rpm=RPM)
    for speed in range(len(RPM)):
        assert_same_spectrum(modes.eigenvalues[0, speed], paper_modes.eigenvalues[0, speed], rtol=1e-10)
    # the energy split moves with the disks: disk_0 of one is disk_3 of the other
    fwd, ref = modes.lowest(6, "forward"), paper_modes.lowest(6, "forward")
    e, e_ref = fwd.strain_energy_fractions()[0, 2], ref.strain_energy_fractions()[0, 2]
    assert torch.allclose(e[:, 3:].flip(-1), e_ref[:, 3:], atol=1e-7)
    assert torch.allclose(e[:, :3], e_ref[:, :3], atol=1e-7)


# --- random valid rotors ------------------------------------------------------------------------------

# rim = hub * 2 or * 4 and nu from a short list: a/b is then exactly 0.5 or 0.25 (also after
# scaling), so the plate roots of each (a/b, nu) are computed once (~1 s) and cached
RIM_FACTORS = (2.0, 4.0)
DISK_NU = (0.3, 0.25)


def _material(draw, wide=False):
    return {
        "density": draw(st.floats(500.0 if wide else 2000.0, 20000.0)),
        "youngs_modulus": draw(st.floats(1e9 if wide else 5e10, 4e11)),
        "poisson_ratio": draw(st.floats(-0.9, 0.49)),
    }


@st.composite
def rotor_dicts(draw, wide=False, elastic=False):
    """Valid rotor tables.  wide=False keeps them well conditioned for solving, as real rotors
    are (radii within a factor 4 of each other, bores up to 0.8, steel-like moduli, two
    bearings near the ends, disks inside sections, basis 8/3/ND with ND = 1 if elastic else
    0); wide=True draws far wider values and every optional field, for the file round trip."""
    n = draw(st.integers(1, 4))
    lengths = draw(st.lists(st.floats(0.05, 3.0), min_size=n, max_size=n))
    bounds = [0.0]
    for length in lengths:
        bounds.append(bounds[-1] + length)
    total = bounds[-1]
    sections = []
    base_radius = draw(st.floats(0.02, 0.3))
    for i in range(n):
        outer = draw(st.floats(0.01, 0.3)) if wide else base_radius * draw(st.floats(0.5, 2.0))
        sec = {"start": bounds[i], "end": bounds[i + 1], "outer_radius": outer}
        if draw(st.booleans()):
            sec["inner_radius"] = outer * draw(st.floats(0.0, 0.9 if wide else 0.8))
        if wide and draw(st.booleans()):
            sec["shear_coefficient"] = draw(st.floats(0.1, 1.5))
        if wide and draw(st.booleans()):
            sec["material"] = _material(draw, wide)
        sections.append(sec)
    disks = []
    for i in draw(st.lists(st.integers(0, n - 1), max_size=2, unique=True)):
        x = bounds[i] + lengths[i] * draw(st.floats(0.25, 0.75))
        hub = sections[i]["outer_radius"] * draw(st.floats(1.0, 1.5))
        disk = {
            "position": x,
            "hub_radius": hub,
            "rim_radius": hub * draw(st.sampled_from(RIM_FACTORS)),
            "thickness": min(lengths[i] / 4, draw(st.floats(0.001, 0.1))),
        }
        if wide and draw(st.booleans()):
            disk["material"] = _material(draw, wide)
        elif elastic:
            disk["material"] = dict(_material(draw), poisson_ratio=draw(st.sampled_from(DISK_NU)))
        disks.append(disk)

    def bearing(lo, hi):
        b = {"position": total * draw(st.floats(lo, hi)), "k": draw(st.floats(1e6, 1e9))}
        if draw(st.booleans()):
            b.update(
                k_cross=draw(st.floats(-1e6, 1e6)), c=draw(st.floats(0.0, 1e4)), c_cross=draw(st.floats(-100, 100))
            )
        return b

    bearings = [bearing(0.0, 0.3), bearing(0.7, 1.0)] + [bearing(0.0, 1.0) for _ in range(draw(st.integers(0, 1)))]
    data = {"material": _material(draw, wide), "sections": sections, "disks": disks, "bearings": bearings}
    if wide:
        data["name"] = draw(st.text(max_size=20))
        data["description"] = draw(st.text(max_size=40))
        data["paper_shear_scaling"] = draw(st.booleans())
        data["basis"] = {
            "bending": draw(st.integers(1, 40)),
            "shear": draw(st.integers(0, 20)),
            "disk": draw(st.integers(0, 4)),
            "family": draw(st.sampled_from(["paper", "local"])),
            "elements_per_span": draw(st.integers(1, 8)),
        }
        if draw(st.booleans()):  # bearings that only damp, or nothing at all
            data["bearings"] = data["bearings"][: draw(st.integers(0, 3))]
            for b in data["bearings"]:
                b["k"] = draw(st.sampled_from([0.0, b["k"]]))
    else:
        data["basis"] = {"family": "paper", "bending": 8, "shear": 3, "disk": 1 if elastic else 0}
    return data


# --- 4. round trips -------------------------------------------------------------------------------------


@settings(max_examples=150, deadline=None)
@given(data=rotor_dicts(wide=True))
def test_rotor_file_round_trip(data, tmp_path_factory):
    rotor = Rotor.from_dict(data)
    text = rotor.to_toml_string()
    again = Rotor.from_toml_string(text)
    assert again == rotor and again.to_dict() == rotor.to_dict()
    assert again.to_toml_string() == text  # a fixed point
    path = tmp_path_factory.mktemp("rt") / "rotor.toml"
    rotor.to_toml(path)
    assert Rotor.from_toml(path, accept_unusual=True, quiet=True) == rotor  # any valid rotor, plausible or not


ILL_CONDITIONED = {  # found by hypothesis: a soft thin tube beside a thick section, w from 1.2 to 1e5 1/s
    "material": {"density": 500.0, "youngs_modulus": 1e9, "poisson_ratio": 0.0},
    "sections": [
        {"start": 0.0, "end": 2.0, "outer_radius": 0.01171875, "inner_radius": 0.01025390625},
        {"start": 2.0, "end": 3.0, "outer_radius": 0.25},
    ],
    "disks": [],
    "bearings": [{"position": 0.0, "k": 48310847.0}, {"position": 3.0, "k": 1e6}],
    "basis": {"family": "paper", "bending": 8, "shear": 3, "disk": 0},
}


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.booleans().flatmap(lambda elastic: rotor_dicts(elastic=elastic)))
def test_random_rotors_mirror_and_reorder(data):
    rotor = Rotor.from_dict(data)
    reordered = rotor.replace(disks=rotor.disks[::-1], bearings=rotor.bearings[::-1])
    modes = tr.solve([rotor, mirrored(rotor), reordered], rpm=[0.0, 3000.0])
    assert not modes.failed.any() and torch.isfinite(modes.eigenvalues).all()
    for speed in range(2):
        ref = modes.eigenvalues[0, speed]
        assert_same_spectrum(modes.eigenvalues[1, speed], ref, roundoff=True)
        assert_same_spectrum(modes.eigenvalues[2, speed], ref, roundoff=True)


def test_ill_conditioned_rotor_mirrors_to_what_float64_resolves():
    """A 25:1 radius step with a soft thin tube: w from 1.2 to 1e5 1/s.  The mirror then holds
    to ~2e-8 for the lowest mode, which is what the spread allows, not to 1e-9."""
    rotor = Rotor.from_dict(ILL_CONDITIONED)
    modes = tr.solve([rotor, mirrored(rotor)], rpm=[0.0, 3000.0])
    for speed in range(2):
        assert_same_spectrum(modes.eigenvalues[1, speed], modes.eigenvalues[0, speed], rtol=2e-9, roundoff=True)


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.booleans().flatmap(lambda elastic: rotor_dicts(elastic=elastic)), s=st.floats(0.1, 10.0))
def test_random_rotors_scale(data, s):
    rotor = Rotor.from_dict(data)
    modes = tr.solve([rotor], rpm=[3000.0])
    big = tr.solve([scaled(rotor, s)], rpm=[3000.0 / s])
    assert_same_spectrum(big.eigenvalues[0, 0] * s, modes.eigenvalues[0, 0], roundoff=True)


# --- 4. fuzzed rotor files ------------------------------------------------------------------------------

BASE_TEXT = TURBINE.read_text()
BASE = tomllib.loads(BASE_TEXT)


def _paths(node, prefix=()):
    """Every key path of the parsed file: tables, array entries and leaves."""
    for key, value in node.items():
        path = prefix + (key,)
        yield path
        if isinstance(value, dict):
            yield from _paths(value, path)
        elif isinstance(value, list):
            for i, item in enumerate(value):
                yield path + (i,)
                if isinstance(item, dict):
                    yield from _paths(item, path + (i,))


def _node(data, path):
    for key in path:
        data = data[key]
    return data


PATHS = list(_paths(BASE))
TABLES = [()] + [p for p in PATHS if isinstance(_node(BASE, p), dict)]
LEAVES = [p for p in PATHS if not isinstance(_node(BASE, p), (dict, list))]


def _plausible(old):
    """A value an engineer could type: the old one times 10^+-2, negated, zero, or a small integer."""
    if isinstance(old, bool) or not isinstance(old, (int, float)):
        return st.sampled_from([0.0, 1.0, -1.0, 2, 0])
    return st.one_of(
        st.floats(-2.0, 2.0).map(lambda e: old * 10.0**e), st.just(-old), st.just(0), st.just(0.0), st.integers(-3, 40)
    )


WILD = st.one_of(
    st.floats(),  # any float: nan, +-inf, 1e308, 5e-324 ...
    st.integers(-(10**30), 10**30),
    st.just(10**400),
    st.text(max_size=8),
    st.booleans(),
    st.lists(st.floats(-1, 1), max_size=2),
    st.dictionaries(st.sampled_from(["a", "k", "density"]), st.floats(-1, 1), max_size=2),
)


@st.composite
def fuzzed_files(draw):
    """(kind, text): the shipped rotor file with one random mutation."""
    kind = draw(
        st.sampled_from(
            ["delete", "plausible", "plausible", "plausible", "wild", "wild", "unknown_key", "text", "text"]
        )
    )
    if kind == "text":  # edit the file's characters
        i = draw(st.integers(0, len(BASE_TEXT) - 1))
        cut = draw(st.integers(1, 5))
        insert = draw(st.text(alphabet="=[]\"'.,#0123456789e-+ \nabxyz", max_size=4))
        return kind, BASE_TEXT[:i] + insert + BASE_TEXT[i + cut :]
    data = copy.deepcopy(BASE)
    if kind == "unknown_key":
        table = draw(st.sampled_from(TABLES))
        _node(data, table)[draw(st.sampled_from(["outer_raduis", "kk", "x", "Density", "bearing"]))] = 1.0
    else:
        path = draw(st.sampled_from(LEAVES if kind == "plausible" else PATHS))
        parent, key = _node(data, path[:-1]), path[-1]
        if kind == "delete":
            del parent[key]
        else:
            parent[key] = draw(_plausible(parent[key]) if kind == "plausible" else WILD)
    return kind, tomli_w.dumps(data)


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(case=fuzzed_files())
@example(case=("wild", BASE_TEXT.replace("outer_radius = 0.380\n\n# --- disks", "outer_radius = 1e6\n\n# --- disks")))
@example(case=("wild", BASE_TEXT.replace("density = 7700.0", "density = 1e-12")))
def test_fuzzed_rotor_file_loads_and_solves_or_is_refused(case):
    kind, text = case
    try:
        rotor = Rotor.from_toml_string(text)
    except RotorValidationError as err:
        assert str(err)  # says something
        event(f"{kind}: refused")
        return
    event(f"{kind}: loaded")
    try:
        modes = tr.solve(rotor.with_basis(family="paper", bending=8, shear=2, disk=1), rpm=[3000.0])
    except ValueError as err:
        # a wild rotor (a 1e3 m disk, a rubber shaft) spun at 3000 rpm leaves the small-strain
        # model: refused by name, not solved
        assert "outside the small-strain model" in str(err) and "rpm" in str(err)
        event(f"{kind}: speed refused")
        return
    if kind == "wild" and bool(modes.failed[0]):
        # a legal but numerically hopeless rotor (a 1e6 m shaft section, a shaft 1e15 times
        # lighter than its disks): reported, with NaN results, never silently wrong
        assert modes.failure_reasons[0] and torch.isnan(modes.eigenvalues).all()
        return
    assert not modes.failed.any(), modes.failure_reasons
    assert torch.isfinite(modes.eigenvalues).all()
    # by |frequency|, both whirl directions: absurd cross-coupling (c_cross ~ 1e15) can leave
    # fewer than three modes that whirl at a frequency distinguishable from zero in float64
    assert torch.isfinite(modes.lowest(3).shaft_view_hz).all()


# --- the reduced solve ---------------------------------------------------------------------------------


def test_reduced_solve_of_a_small_basis_equals_the_full_solve(paper):
    """With a small basis the kept modes plus the bearing and disk-slope static shapes and the
    disk coordinates outnumber (or depend on) the n coordinates: the reduced solve must still
    work (it raised LinAlgError from the Gram matrix's Cholesky at HEAD 0280eea)."""
    full = tr.solve(paper, rpm=[0.0, 3000.0]).lowest(4, "forward").shaft_view_hz
    reduced = tr.solve(paper, rpm=[0.0, 3000.0], cutoff_hz=60.0).lowest(4, "forward").shaft_view_hz
    assert ((reduced - full).abs() / full).max() < 1e-6

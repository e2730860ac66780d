"""The paper's Tables 1-3 for our reading of its rotor (issue 2, item 9).

Our numbers are pinned (regression, 1e-7: they are converged float64 sums) and compared with
the paper's printed ones with the tolerances measured for this reading (docs/paper-notes.md).
"""

import numpy as np
import pytest

from torchrotor.analyses.paper import TABLES, convergence_table, is_paper_rotor
from torchrotor.reports.paper_tables import format_table

OURS = {
    # (table, paper_shear_scaling, (NS1, NS2, ND)) -> 15 lowest forward frequencies at rest, Hz
    (1, False, (10, 10, 2)): [
        15.8404785,
        24.8964363,
        40.3933344,
        52.3939918,
        59.437968,
        66.458699,
        82.998552,
        85.6864617,
        92.035714,
        106.590415,
        114.928723,
        129.631282,
        206.062112,
        284.551754,
        530.121054,
    ],
    (1, False, (26, 10, 2)): [
        14.8794443,
        20.9100236,
        38.9241502,
        51.320373,
        55.2273137,
        61.6324229,
        64.636913,
        75.05412,
        77.7330422,
        91.8605166,
        106.760951,
        116.347508,
        157.808395,
        180.66431,
        235.275135,
    ],
    (1, True, (10, 10, 2)): [
        16.0296478,
        25.877352,
        40.9218692,
        52.5101528,
        60.1256759,
        67.2494182,
        83.9425968,
        86.9766073,
        94.1499323,
        111.361736,
        121.242475,
        142.296431,
        232.796571,
        347.323325,
        563.606792,
    ],
    (1, True, (26, 10, 2)): [
        15.0322675,
        21.4994943,
        39.4139081,
        51.4252452,
        56.0277897,
        62.025342,
        65.2747372,
        75.6724533,
        78.655603,
        95.4917134,
        110.295609,
        122.729383,
        164.482999,
        190.045804,
        249.669668,
    ],
    (3, False, (26, 10, 0)): [
        14.8902221,
        20.9111476,
        39.1122723,
        52.6665655,
        55.3448268,
        64.4086313,
        67.7440668,
        92.7816243,
        125.330767,
        147.471843,
        180.928132,
        226.231944,
        245.320457,
        255.677694,
        299.349377,
    ],
    (2, False, (26, 0, 2)): [
        15.0325464,
        21.5005979,
        39.414793,
        51.4254316,
        56.0291886,
        62.0260224,
        65.2759956,
        75.6735567,
        78.6572329,
        95.4987487,
        110.302495,
        122.742289,
        164.495501,
        190.064482,
        249.697334,
    ],
}


@pytest.fixture(scope="module")
def tables(paper_rotor):
    out = {}
    for scaled in (False, True):
        for t in TABLES:
            for row in convergence_table(paper_rotor, t, scaled):
                out[(t, scaled, row.sizes)] = row
    print("\n" + format_table([out[k] for k in sorted(out) if not k[1]]))
    return out


@pytest.mark.parametrize("key", list(OURS))
def test_our_table_rows_are_pinned(tables, key):
    np.testing.assert_allclose(tables[key].ours_hz, OURS[key], rtol=1e-7)


def test_physical_shear_sits_5_to_7_percent_below_the_paper(tables):
    # our reading with kGA as written: the paper's 26/10/2 row is 5-7 % rms above ours
    assert 0.05 < tables[(1, False, (26, 10, 2))].rms_error < 0.07


def test_paper_shear_scaling_reproduces_table_1(tables):
    # with kGA * S^2 (as if the paper differentiated in x/S): 10/10/2 within 0.5 % rms,
    # 26/10/2 within about 3 % (the paper's own high-order functions may have lost digits)
    assert tables[(1, True, (10, 10, 2))].rms_error < 0.005
    assert tables[(1, True, (26, 10, 2))].rms_error < 0.03


def test_table_2_barely_moves_with_ns2_only_under_the_scaling(tables):
    spread = lambda scaled: np.ptp([tables[(2, scaled, (26, n, 2))].ours_hz[1] for n in (0, 5, 10, 15)])  # noqa: E731
    # the paper's omega_2 moves by 0.002 Hz from NS2 = 0 to 15; physical shear moves ours by 0.7 Hz
    assert spread(True) < 0.01 and spread(False) > 0.5


def test_first_disk_modes_add_the_modes_near_79_and_110_hz(tables):
    rigid = tables[(3, False, (26, 10, 0))].ours_hz
    flexible = tables[(3, False, (26, 10, 2))].ours_hz
    # disk flexibility lowers the frequencies (more freedom, Rayleigh) and adds coupled modes
    assert np.all(flexible <= rigid + 1e-9)
    assert np.sum((flexible > 70) & (flexible < 130)) > np.sum((rigid > 70) & (rigid < 130))


def test_the_shipped_rotor_is_the_paper_rotor_and_a_changed_one_is_not(paper_rotor):
    """The tables speak only for the paper's rotor; its name, basis and shear switch do not count."""
    assert is_paper_rotor(paper_rotor)
    assert is_paper_rotor(paper_rotor.replace(name="mine", paper_shear_scaling=True).with_basis(family="paper"))
    for path, value in (("bearings[0].k", 2.1e9), ("disks[2].thickness", 0.2 + 1e-9), ("material.density", 7800.0)):
        assert not is_paper_rotor(paper_rotor.with_value(path, value)), path


def test_another_rotor_gets_our_numbers_and_no_paper_column(paper_rotor):
    rows = convergence_table(paper_rotor.with_value("bearings[*].k", 1e9), 3)
    assert all(np.isnan(r.paper_hz).all() and np.isfinite(r.ours_hz).all() for r in rows)
    text = format_table(rows)
    assert "paper" not in text and "rms" not in text and len(text.splitlines()) == len(rows)

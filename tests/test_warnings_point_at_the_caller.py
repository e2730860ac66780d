"""A warning from deep inside torchrotor points at the user's line (validation.user_stacklevel),
whichever public entry raised it: here the spin strain past where real rotors burst."""

import warnings

import torchrotor as tr


def test_a_spin_strain_warning_points_at_the_callers_line(paper_rotor):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        tr.solve(paper_rotor.with_basis(**tr.PAPER_BASIS), rpm=[12000.0])  # line A
        tr.campbell(paper_rotor.with_basis(**tr.PAPER_BASIS), rpm=[0.0, 12000.0])  # line B
    lines = [w.lineno for w in caught if issubclass(w.category, tr.plausibility.SpinStrainWarning)]
    here = open(__file__).read().splitlines()
    assert [here[n - 1].split("# ")[-1] for n in lines] == ["line A", "line B"]
    assert all(w.filename == __file__ for w in caught if issubclass(w.category, tr.plausibility.SpinStrainWarning))

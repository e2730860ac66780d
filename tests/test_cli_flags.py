"""The command line speaks one language: the same flag for the same idea on every subcommand
where it applies, a long form for every flag (issue 12, item 4).  The parser is inspected in
this process (building it changes no state); the subprocess tests run the commands."""

from __future__ import annotations

import argparse

import pytest

from torchrotor.cli import build_parser

ROTOR_COMMANDS = ["modes", "tables", "campbell", "shapes", "converge", "compare", "sensitivities", "tune"]
# idea -> (its flags, the subcommands that take it)
SHARED = {
    "json": (["--json"], [*ROTOR_COMMANDS, "generate"]),
    "paper_shear_scaling": (["--paper-shear-scaling"], ROTOR_COMMANDS),
    "rigid_disks": (["--rigid-disks"], ["modes", "campbell"]),
    "cutoff_hz": (["--cutoff-hz"], ["modes", "campbell", "shapes", "compare", "sensitivities"]),
    "no_progress": (["--no-progress"], ["tables", "campbell", "converge", "generate"]),
    "n_modes": (["-n", "--modes"], ["modes", "shapes", "converge", "compare", "sensitivities"]),
    "out": (["--out"], ["campbell", "shapes", "generate"]),
    "format": (["--format"], ["campbell", "shapes"]),
    "seed": (["--seed"], ["generate"]),
}


def _subcommands() -> dict[str, argparse.ArgumentParser]:
    parser = build_parser()
    top = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    out = dict(top.choices)
    info = next(a for a in out.pop("dataset")._actions if isinstance(a, argparse._SubParsersAction))
    out.update({f"dataset {k}": v for k, v in info.choices.items()})
    return out


def _options(p: argparse.ArgumentParser) -> dict[str, list[str]]:
    """dest -> option strings of every optional argument but --help."""
    return {a.dest: a.option_strings for a in p._actions if a.option_strings and a.dest != "help"}


@pytest.mark.parametrize("idea", SHARED)
def test_one_idea_one_flag_everywhere_it_applies(idea):
    flags, where = SHARED[idea]
    options = {name: _options(p) for name, p in _subcommands().items()}
    for name in where:
        assert options[name].get(idea) == flags, (name, idea, options[name].get(idea))
    for name, opts in options.items():  # and nowhere under another spelling
        if idea in opts:
            assert opts[idea] == flags, (name, idea, opts[idea])


@pytest.mark.parametrize("name", sorted(_subcommands()))
def test_every_flag_has_a_long_form(name):
    for dest, strings in _options(_subcommands()[name]).items():
        assert any(s.startswith("--") for s in strings), (name, dest, strings)


@pytest.mark.parametrize("value, expected", [("auto", "auto"), ("full", None), ("250", 250.0), ("1e3", 1000.0)])
def test_cutoff_hz_takes_a_frequency_auto_or_full(value, expected):
    args = build_parser().parse_args(["modes", "r.toml", "--cutoff-hz", value])
    assert args.cutoff_hz == expected

"""docs/api.md's command line section against the parser: every command listed, every flag named.

The synopsis (the ```text block under "## Command line") has one line per command,
`torchrotor NAME [SUB] ...`; the commands are read from `torchrotor.cli.build_parser()` by
walking its subparsers, so a command or flag added to the parser and not to the page fails here.
"""

from __future__ import annotations

import argparse
import re
from pathlib import Path

import pytest

from torchrotor.cli import build_parser

API = Path(__file__).resolve().parents[1] / "docs" / "api.md"
FLAG = re.compile(r"(?<![\w-])(--[a-z][a-z0-9-]*|-[a-zA-Z])\b")


def parser_commands(parser: argparse.ArgumentParser, prefix: str = "") -> dict[str, argparse.ArgumentParser]:
    """Every leaf command ('modes', 'dataset info', ...) and its parser."""
    out = {}
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                nested = parser_commands(sub, f"{prefix}{name} ")
                out.update(nested or {f"{prefix}{name}": sub})
    return out


def flags(parser: argparse.ArgumentParser) -> set[str]:
    return {s for a in parser._actions for s in a.option_strings if s not in ("-h", "--help")}


def section() -> tuple[dict[str, str], str]:
    """(command -> its synopsis line, the section's prose) of docs/api.md's command line section."""
    text = API.read_text().split("## Command line", 1)[1].split("\n## ", 1)[0]
    block = re.search(r"```text\n(.*?)```", text, re.S)
    assert block, "docs/api.md: no ```text synopsis under '## Command line'"
    names = set(parser_commands(build_parser()))
    lines = {}
    for line in block.group(1).splitlines():
        words = line.split()
        if len(words) < 2 or words[0] != "torchrotor" or words[1].startswith("-"):
            continue
        name = " ".join(words[1:3]) if " ".join(words[1:3]) in names else words[1]
        assert name not in lines, f"docs/api.md lists {name!r} twice"
        lines[name] = line
    return lines, text[: block.start()] + text[block.end() :]


def test_the_page_lists_every_command_of_the_parser():
    lines, _ = section()
    assert sorted(lines) == sorted(parser_commands(build_parser()))


@pytest.mark.parametrize("name", sorted(parser_commands(build_parser())))
def test_each_flag_on_the_page_exists_and_each_flag_is_on_the_page(name):
    lines, prose = section()
    parser = parser_commands(build_parser())[name]
    named = set(FLAG.findall(lines.get(name, "")))
    assert named <= flags(parser), f"docs/api.md names flags {name} does not have: {sorted(named - flags(parser))}"
    # a flag shared by several commands may be described once, in the prose under the synopsis
    undocumented = flags(parser) - named - set(FLAG.findall(prose))
    assert not undocumented, f"{name}: flags not on docs/api.md: {sorted(undocumented)}"

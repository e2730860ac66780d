"""The `torchrotor` command line: parse the flags, call the library, print (a table or strict
JSON).  No physics and no file formats here: the library computes and writes.

Layout: parser.py (every subcommand and `main`), common.py (the argument types, strict JSON,
the shared flags' meaning), commands.py (the rotor subcommands), dataset_commands.py
(`generate`, `dataset info`).
"""

from .parser import build_parser, main

__all__ = ["build_parser", "main"]

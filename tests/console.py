"""Running the `torchrotor` console script's main() for many command lines in ONE fresh
subprocess: each command's exit status, stdout and stderr as the console script would give them
(SystemExit's code, a traceback as exit 1), for a single interpreter start-up; most of a
command's start-up is importing torch.  For commands that share nothing worth isolating: the
refusals of bad input (which stop before any work) and the bare-install checks.  Used by
tests/test_cli_subprocess.py and tests/test_first_contact.py.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

#: runs main() on each argv of sys.argv[1] (JSON) in turn and prints the results as JSON
IN_ONE_PROCESS = """
import contextlib, io, json, sys, traceback
from torchrotor.cli import main
out = []
for argv in json.loads(sys.argv[1]):
    o, e = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(o), contextlib.redirect_stderr(e):
        try:
            rc = main(argv)
        except SystemExit as stop:
            rc = stop.code
        except BaseException:  # a traceback, as the console script would print it
            traceback.print_exc(file=e)
            rc = 1
    out.append({"rc": rc, "stdout": o.getvalue(), "stderr": e.getvalue()})
print(json.dumps(out))
"""


def run_in_one_process(argvs: list[list], cwd: Path, env: dict, timeout: float) -> list[subprocess.CompletedProcess]:
    """One CompletedProcess per command line of `argvs`, all run by one `python -c` process."""
    argvs = [[str(a) for a in argv] for argv in argvs]
    proc = subprocess.run(
        [sys.executable, "-c", IN_ONE_PROCESS, json.dumps(argvs)],
        capture_output=True,
        text=True,
        cwd=cwd,
        env=env,
        timeout=timeout,
        stdin=subprocess.DEVNULL,
    )
    assert proc.returncode == 0, f"exit {proc.returncode}\n{proc.stderr[-3000:]}"
    return [
        subprocess.CompletedProcess(a, r["rc"], r["stdout"], r["stderr"])
        for a, r in zip(argvs, json.loads(proc.stdout))
    ]

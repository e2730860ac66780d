"""Executable documentation: the code blocks of README.md and docs/*.md run as a reader runs them.

The rules
---------
* Every fenced block names its language.  ```python blocks and ```bash / ```sh / ```shell /
  ```console blocks run; every other tag (```toml, ```text, ```sql, ...) is not run.  So a TOML
  example, an output listing or a command synopsis with placeholders is fenced ```text (or its
  own language), and anything fenced python or bash must work.
* Each python block is SELF-CONTAINED: it has its own imports and definitions, as a reader copies
  one block.  It runs in a fresh `python -c BLOCK` process of the venv (torch's default dtype
  float32, as for a user; nothing from the pytest process).
* A shell block runs in a fresh `bash -e -o pipefail -c BLOCK` with the venv's bin first on PATH,
  so bare `torchrotor` and `python` are the venv's (the README says to activate .venv once).  In
  a ```console block the commands are the lines starting with `$ `.
* The working directory is the root of a scratch copy of the checkout (README.md, docs/, data/,
  scripts/, tests/, train.py, benchmarks/, surrogate/, pyproject.toml, and .venv as a link), one
  copy per page, so nothing in the checkout is written.  A page's blocks run in order in its
  copy: a block may use what an earlier block of the SAME page wrote (a dataset, a checkpoint),
  and every page works on its own, for a reader who starts there.  Pages run two at a time.
* What the blocks write lands where .gitignore keeps it out of the repository (out/, runs/), and
  no block writes over a file of the checkout (test_doc_blocks_run checks the scratch copy after
  each page: by default no command writes into the repository root or over committed files).
* Pages that write a dataset to the same directory must write the same one (design space,
  sample count, shard size): a directory holds one dataset and a different one is refused
  there, so a reader who follows two pages in one checkout would be stopped
  (test_pages_agree_on_what_each_dataset_directory_holds).
* A ```text output block (info string `text output`) is the expected output of the nearest
  runnable block above it: each of its lines must appear in that block's stdout, in order,
  compared with runs of whitespace collapsed; a line `...` stands for any lines.  It is compared
  only where the block ran as written (not rewritten by the small mode below).

Two commands cannot run inside the test suite and are always replaced: `bash scripts/setup.sh`
(an installer: it needs the network and would rebuild the venv the tests run in) and
`bash scripts/test.sh` (the suite itself) become `bash -n` syntax checks of the scripts; so does
`bash scripts/setup_ross.sh` (ROSS's environment), and the ROSS comparison then runs in the
test venv, where it reports that ROSS is not installed.

Small mode: TORCHROTOR_DOCS_SMALL
---------------------------------
Unset or 1 (the default): the long examples run at small sizes through the rewrites in SMALL
below (4096-sample datasets and 200-sample checks -> 6 samples, 900 training epochs -> 2, the
31-speed Campbell sweeps -> 2 speeds to 400 rpm, below the first critical speed); every rule
must match somewhere, so a stale one fails.  TORCHROTOR_DOCS_SMALL=0 runs every block exactly
as documented, with no time limit (hours: the 4096-sample datasets, the 900-epoch trainings),
and then compares every output block, the Campbell page's critical speeds included.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
BIN = Path(sys.executable).parent  # the venv's bin (not resolved: the venv's python is a link)
PYTHON = BIN / "python"
RUN_PYTHON = {"python"}
RUN_SHELL = {"bash", "sh", "shell", "console"}
COPIED = ["README.md", "docs", "data", "scripts", "tests", "train.py", "benchmarks", "surrogate", "pyproject.toml"]
SMALL = os.environ.get("TORCHROTOR_DOCS_SMALL", "1") != "0"
TIMEOUT_S = 900 if SMALL else None  # per block

# Always: commands a test cannot run (pattern, replacement).
NEVER_RUN = [
    (r"\bbash scripts/setup\.sh\b", "bash -n scripts/setup.sh"),
    (r"\bbash scripts/test\.sh\b", "bash -n scripts/test.sh"),
    # ROSS's own environment (an installer too): the comparison then runs in the test venv,
    # where it says that ROSS is not installed and stops
    (r"\bbash scripts/setup_ross\.sh\b", "bash -n scripts/setup_ross.sh"),
    (r"\.venv-ross/bin/python benchmarks/(ross_\w+\.py)", r"python benchmarks/\1"),
]
# TORCHROTOR_DOCS_SMALL: the documented sizes -> small ones (pattern, replacement, what).
SMALL_REWRITES = [
    # 6 geometries: the surrogate's 10 % validation and test parts still get one each
    (r"--samples (?:\d{2,}|[7-9])\b", "--samples 6", "datasets and checks: 6 geometries"),
    (r"\bgenerate\(space, \d+,", "generate(space, 6,", "the Python generate(): 6 geometries"),
    (r"(train\.py fit\b[^#\n]*?)(\s*(?:#.*)?)$", r"\1 --trainer.max_epochs 2\2", "training: 2 epochs"),
    # each critical speed costs a root search of re-solves: sweep below the first one (1X and 2X)
    (r"--rpm 0:3000:31\b", "--rpm 0:400:2", "the CLI's Campbell sweep: 2 speeds to 400 rpm"),
    (r"\bnp\.linspace\(0, 3000, 31\)", "np.linspace(0, 400, 2)", "the Python Campbell sweep: 2 speeds to 400 rpm"),
]


@dataclass
class Block:
    path: Path
    line: int  # of the opening fence, 1-based
    info: str  # the fence's info string, e.g. "python", "text output"
    text: str
    expected: list[str] = field(default_factory=list)  # lines of a following ```text output block

    @property
    def lang(self) -> str:
        return self.info.split()[0] if self.info else ""

    @property
    def runs(self) -> bool:
        return self.lang in RUN_PYTHON | RUN_SHELL

    def __str__(self) -> str:
        return f"{self.path.relative_to(ROOT)}:{self.line} ```{self.info}"


def parse(path: Path) -> list[Block]:
    """The fenced blocks of a Markdown file (fences at the start of a line), in order."""
    blocks, info, start, body = [], None, 0, []
    for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
        if info is None:
            m = re.match(r"^```\s*(.*?)\s*$", line)
            if m:
                info, start, body = m.group(1), n, []
        elif line.rstrip() == "```":
            blocks.append(Block(path, start, info, "\n".join(body) + "\n"))
            info = None
        else:
            body.append(line)
    assert info is None, f"{path.relative_to(ROOT)}:{start}: a fence is not closed"
    last = None
    for b in blocks:
        if b.info.split() == ["text", "output"]:
            assert last is not None, f"{b}: an output block with no runnable block above it"
            last.expected.extend(b.text.splitlines())
        elif b.runs:
            last = b
    return blocks


def rewrite(block: Block, small: bool = SMALL) -> tuple[str, bool, set[int]]:
    """The text to run, whether the small mode changed it, and which SMALL_REWRITES matched."""
    text = block.text
    if block.lang == "console":
        text = "".join(line[2:] + "\n" for line in text.splitlines() if line.startswith("$ "))
    for pattern, replacement in NEVER_RUN:
        text = re.sub(pattern, replacement, text)
    used, out = set(), text
    if small:
        for i, (pattern, replacement, _) in enumerate(SMALL_REWRITES):
            out, count = re.subn(pattern, replacement, out, flags=re.MULTILINE)
            if count:
                used.add(i)
    return out, out != text, used


def environment() -> dict:
    env = dict(os.environ)
    env["PATH"] = f"{BIN}{os.pathsep}{env.get('PATH', '')}"
    env["VIRTUAL_ENV"] = str(BIN.parent)
    for key in ("PYTHONPATH", "PYTHONHOME", "TORCHROTOR_DOCS_SMALL"):
        env.pop(key, None)
    return env


def run(block: Block, text: str, cwd: Path) -> subprocess.CompletedProcess:
    if block.lang in RUN_PYTHON:
        argv = [str(PYTHON), "-c", text]
    else:
        argv = ["bash", "-e", "-o", "pipefail", "-c", text]
    return subprocess.run(argv, cwd=cwd, env=environment(), capture_output=True, text=True, timeout=TIMEOUT_S)


def missing_output(expected: list[str], stdout: str) -> str | None:
    """The first expected line not found (in order) in stdout, or None."""
    norm = lambda s: " ".join(s.split())  # noqa: E731
    got = [norm(line) for line in stdout.splitlines()]
    at = 0
    for want in map(norm, expected):
        if want in ("", "..."):
            continue
        try:
            at = got.index(want, at) + 1
        except ValueError:
            return want
    return None


def make_scratch(root: Path) -> Path:
    """A scratch copy of the checkout at root: the docs' blocks write their runs/ and figures there."""
    root.mkdir(parents=True)
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", ".pytest_cache", ".hypothesis")
    for name in COPIED:
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(src, root / name, ignore=ignore)
        else:
            shutil.copy2(src, root / name)
    (root / ".venv").symlink_to(BIN.parent)
    return root


@dataclass
class Ran:
    block: Block
    text: str  # what ran
    rewritten: bool  # by the small mode
    proc: subprocess.CompletedProcess


def _files(root: Path) -> dict[str, tuple[int, int]]:
    """(size, mtime) of every file under root by relative path (the .venv link not followed)."""
    out = {}
    for folder, _, names in os.walk(root):
        for name in names:
            p = Path(folder, name)
            if not p.is_symlink():
                st = p.stat()
                out[p.relative_to(root).as_posix()] = (st.st_size, st.st_mtime_ns)
    return out


def not_ignored(paths: list[str]) -> list[str]:
    """Those of `paths` (relative to the checkout) that the checkout's .gitignore does not ignore."""
    if not paths:
        return []
    proc = subprocess.run(
        ["git", "check-ignore", "--no-index", "--stdin", "-v", "-n"],
        cwd=ROOT,
        input="\n".join(paths) + "\n",
        capture_output=True,
        text=True,
    )
    if proc.returncode not in (0, 1):  # not a git checkout: nothing to check against
        pytest.skip(f"git check-ignore: {proc.stderr.strip()}")
    return [line.split("\t", 1)[1] for line in proc.stdout.splitlines() if line.startswith("::")]


def run_page(path: Path, root: Path) -> tuple[list[Ran], list[str]]:
    """Every runnable block of the page, in order, in a fresh scratch copy (stops at a failure),
    and the files they wrote or changed there that .gitignore does not ignore, or that the
    checkout has (written over)."""
    cwd = make_scratch(root)
    before = _files(cwd)
    done = []
    for block in parse(path):
        if block.runs:
            text, rewritten, _ = rewrite(block)
            try:
                proc = run(block, text, cwd)
            except subprocess.TimeoutExpired as err:
                out = err.stdout.decode() if isinstance(err.stdout, bytes) else (err.stdout or "")
                proc = subprocess.CompletedProcess(err.cmd, -9, out, f"(killed after {TIMEOUT_S} s)")
            done.append(Ran(block, text, rewritten, proc))
            if proc.returncode != 0:
                break
    changed = [p for p, st in _files(cwd).items() if before.get(p) != st]
    return done, [p for p in changed if p in before] + not_ignored([p for p in changed if p not in before])


@pytest.fixture(scope="session")
def pages(request, tmp_path_factory):
    """The runs of the selected pages (futures), two pages at a time, the longest (README) first."""
    selected = [
        item.callspec.params["path"]
        for item in request.session.items
        if getattr(item, "originalname", None) == "test_doc_blocks_run"
    ]
    base = tmp_path_factory.mktemp("docs")
    pool = ThreadPoolExecutor(max_workers=2)
    futures = {path: pool.submit(run_page, path, base / path.stem / "torchrotor") for path in selected}
    yield futures
    pool.shutdown(wait=True, cancel_futures=True)


def test_every_fence_names_its_language():
    bare = [str(b) for path in DOCS for b in parse(path) if not b.lang]
    assert not bare, f"fences without a language (use ```text for listings): {bare}"


@pytest.mark.parametrize("path", DOCS, ids=[str(p.relative_to(ROOT)) for p in DOCS])
def test_doc_blocks_run(path, pages):
    expected = sum(b.runs for b in parse(path))
    done, stray = pages[path].result()
    for r in done:
        report = (
            f"{r.block} exited {r.proc.returncode}\n--- ran ---\n{r.text}--- stdout ---\n"
            f"{r.proc.stdout[-4000:]}\n--- stderr ---\n{r.proc.stderr[-4000:]}"
        )
        assert r.proc.returncode == 0, report
        if r.block.expected and not r.rewritten:
            want = missing_output(r.block.expected, r.proc.stdout)
            assert want is None, f"{r.block}: the documented output line\n  {want}\nis not in the output\n{report}"
    assert len(done) == expected
    assert not stray, f"{path.name}: its commands wrote outside out/ (not in .gitignore) or over the checkout: {stray}"


def _datasets(block: Block) -> list[tuple[str, tuple]]:
    """(directory, (space, samples, shard size)) of each dataset the block generates."""
    out = []
    for m in re.finditer(
        r"torchrotor generate (\S+) --samples (\d+)((?:\s+--\S+(?:\s+[^-\s]\S*)?)*)", block.text.replace("\\\n", " ")
    ):
        flags = dict(re.findall(r"--(\S+)\s+([^-\s]\S*)", m.group(3)))
        out.append((flags.get("out"), (m.group(1), int(m.group(2)), int(flags.get("shard-size", 64)))))
    space = re.search(r'DesignSpace\.from_toml\("([^"]+)"\)', block.text)
    for m in re.finditer(r'\bgenerate\(space, (\d+), "([^"]+)"(?:, shard_size=(\d+))?', block.text):
        out.append((m.group(2), (space.group(1) if space else None, int(m.group(1)), int(m.group(3) or 64))))
    return out


def test_pages_agree_on_what_each_dataset_directory_holds():
    seen: dict[str, dict[tuple, str]] = {}
    for path in DOCS:
        for block in parse(path):
            if block.runs:
                for directory, what in _datasets(block):
                    seen.setdefault(directory, {}).setdefault(what, str(block))
    assert "runs/tg" in seen, "the README's dataset command was not found: update _datasets"
    clashes = {d: w for d, w in seen.items() if len(w) > 1}
    assert not clashes, f"different datasets written to one directory (the second is refused): {clashes}"


def test_every_small_rewrite_is_used():
    """A TORCHROTOR_DOCS_SMALL rule that matches no block is stale (the docs changed under it)."""
    used = set()
    for path in DOCS:
        for block in parse(path):
            if block.runs:
                used.update(rewrite(block, small=True)[2])
    unused = [what for i, (_, _, what) in enumerate(SMALL_REWRITES) if i not in used]
    assert not unused, f"TORCHROTOR_DOCS_SMALL rewrites that match no block: {unused}"


def test_the_surrogate_check_prints_percentages_as_the_docs_quote_them():
    """docs/surrogate.md and the README quote the check's errors in % ('median 0.025 %')."""
    from surrogate.check import percent

    assert [percent(f) for f in (0.00025, 0.0019, 0.018, 0.0099999, 0.0, 1e-7)] == [
        "0.025 %",
        "0.19 %",
        "1.8 %",
        "1.0 %",
        "0 %",
        "0.000010 %",
    ]
    table = (ROOT / "docs" / "surrogate.md").read_text(encoding="utf-8")
    assert re.search(r"^\| F1 \| [\d.]+ % \| [\d.]+ % \| [\d.]+ % \|$", table, re.MULTILINE), "the per-branch table"

"""Progress of long work, where the user looks: a bar on a terminal, plain lines in a log file.

A tqdm bar redrawn into a file is one unreadable line, so when stderr is not a terminal the
progress is a plain line at most every `every_s` seconds and at the end, with the rate and the
time left.  Every long command reports through this one class.
"""

from __future__ import annotations

import sys
import time
from typing import TextIO


class Progress:
    """`with Progress(total, "campbell", "speed") as p: ... p.update(k)`; enabled=False is silent."""

    def __init__(
        self,
        total: int,
        desc: str,
        unit: str,
        enabled: bool = True,
        initial: int = 0,
        every_s: float = 30.0,
        file: TextIO | None = None,
        per_unit: tuple[str, int] | None = None,
    ):
        """per_unit=("row", 13): each unit holds 13 rows; the log lines count and rate them too."""
        self.file = sys.stderr if file is None else file
        self.desc, self.unit, self.total, self.done, self.every_s = desc, unit, int(total), int(initial), every_s
        self.first = self.done
        self.start = self.last = time.monotonic()
        self.bar = None
        self.per_unit = per_unit
        self.log = enabled and not self.file.isatty()
        if enabled and not self.log:
            from tqdm import tqdm

            self.bar = tqdm(total=self.total, initial=self.done, unit=unit, desc=desc, file=self.file, leave=False)

    def update(self, n: int = 1) -> None:
        self.done += n
        if self.bar is not None:
            self.bar.update(n)
        if not self.log:
            return
        now = time.monotonic()
        if now - self.last < self.every_s and self.done < self.total:
            return
        self.last = now
        rate = (self.done - self.first) / max(now - self.start, 1e-9)
        left = (self.total - self.done) / rate if rate > 0 else float("inf")
        extra, extra_rate = "", ""
        if self.per_unit is not None:
            name, k = self.per_unit
            extra, extra_rate = f" ({k * self.done} {name}s)", f" = {k * rate:.1f} {name}s/s"
        print(
            f"{self.desc}: {self.done}/{self.total} {self.unit}s{extra}, {rate:.2f} {self.unit}s/s{extra_rate}, "
            f"{now - self.start:.0f} s so far, about {left:.0f} s left",
            file=self.file,
            flush=True,
        )

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

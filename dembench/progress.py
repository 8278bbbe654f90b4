"""Progress of long jobs: a rich bar (done/total, rate, elapsed, ETA) on a terminal; elsewhere (a pipe, a
log file, CI=true) only one line per stage, so logs stay short.

    with Progress(total, "sweep paper-serial", unit="points") as bar:
        bar.stage("depositing ...")          # always printed (stderr)
        bar.note("repeat 2: 31 us/step")     # on a terminal only, above the bar
        bar.update(done, "sphere cg=50")     # the bar and its label

announce=True: the stage lines "<label>: <total> <unit>" at the start and "<label>: <done> <unit> in <s> s"
at the end (the studies under experiments/).
"""
from __future__ import annotations

import os
import sys
import time


def interactive() -> bool:
    """A person is watching: stderr is a terminal and CI is not set."""
    return os.environ.get("CI", "").lower() not in ("true", "1", "yes") and sys.stderr.isatty()


_live = []      # the rich Progress on screen: a bar opened inside another becomes a second row of it


class Progress:
    """A bar over `total` units (None: unknown, the bar shows steps and rate only)."""

    def __init__(self, total: int | None, label: str, unit: str = "", echo=None, show: bool = True,
                 announce: bool = False):
        """show=False: nothing at all (an MPI rank other than 0)."""
        self.label, self.total, self.unit, self.show, self.announce = label, total, unit, show, announce
        self.done = 0
        self.tty = show and interactive()
        self.echo = echo or (lambda m: print(m, file=sys.stderr, flush=True))
        self.t0 = time.perf_counter()
        self.nested = bool(_live)
        if self.tty and self.nested:
            self.bar = _live[-1]
        elif self.tty:
            from rich.console import Console
            from rich.progress import (BarColumn, MofNCompleteColumn, Progress as Bar, TextColumn,
                                       TimeElapsedColumn, TimeRemainingColumn)

            self.bar = Bar(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                           TextColumn("{task.fields[rate]}"), TimeElapsedColumn(), TextColumn("ETA"),
                           TimeRemainingColumn(), console=Console(stderr=True), transient=True)

    def __enter__(self):
        if self.tty:
            self.task = self.bar.add_task(self.label, total=self.total, rate="")
            if not self.nested:
                self.bar.__enter__()
                _live.append(self.bar)
        if self.announce:
            self.stage(f"{self.label}: {self.total} {self.unit}")
        return self

    def __exit__(self, *exc):
        if self.announce and exc[0] is None:
            self.stage(f"{self.label}: {self.done} {self.unit} in {time.perf_counter() - self.t0:.0f} s")
        if self.tty:
            self.bar.remove_task(self.task)
            if not self.nested:
                _live.pop()
                self.bar.__exit__(*exc)

    def update(self, done: int, label: str | None = None):
        """Marks `done` units done (and `label` the bar's description, when given); on a terminal redraws the bar
        with the rate."""
        self.done = done
        if self.tty:
            elapsed = time.perf_counter() - self.t0
            rate = done / elapsed if elapsed > 0 and done else 0.0
            shown = (f"{rate:,.0f} {self.unit}/s" if rate >= 100 else f"{rate:.3g} {self.unit}/s" if rate >= 1
                     else f"{1 / rate:.3g} s/{self.unit.rstrip('s') or 'unit'}" if rate else "")
            self.bar.update(self.task, completed=done, description=label or self.label, rate=shown)

    def stage(self, msg: str):
        """A line that is always printed: a stage begun or ended, a failure."""
        if self.tty:
            self.bar.console.print(msg, highlight=False, markup=False)
        elif self.show:
            self.echo(msg)

    def note(self, msg: str):
        """A detail for a person watching (printed above the bar; nowhere else)."""
        if self.tty:
            self.bar.console.print(msg, highlight=False, markup=False)


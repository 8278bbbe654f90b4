"""The words of the checks on dembench itself: the timing gate's bands, the reliability catalogue and the
step's time before and after a change."""
from __future__ import annotations

import tomllib
from functools import cached_property
from pathlib import Path

import pandas as pd

from . import words
from .csv_text import Csv
from .formats import sig
from .intervals import paired_ratio_interval


class Gate:
    """results/baseline/ratios.toml: each ratio of `dembench check`, the sittings its band was set from (each
    with its machine and values) and its band."""

    def __init__(self, path: Path):
        self.path = path

    @cached_property
    def toml(self) -> dict:
        """The TOML file's content."""
        return tomllib.loads(self.path.read_text())

    @property
    def sittings(self) -> list[dict]:
        """The sittings ([[sitting]] tables) in the file's order, the newest last: each its machine and values."""
        return self.toml["sitting"]

    @property
    def machine(self) -> dict:
        """The newest sitting's machine."""
        return {k: v for k, v in self.sittings[-1].items() if k != "values"}

    def machines(self) -> str:
        """Each sitting, in words: its time (to the minute), host and CPU."""
        return "; ".join(f"{s['timestamp'][:16].replace('T', ' ')} on `{s['host']}`, {s['cpu']}, commit {s['git']}"
                         for s in self.sittings)

    def measured(self, name: str) -> float:
        """The median of every value the band was set from."""
        return float(self.toml["ratios"][name]["median"])

    def values(self, name: str) -> list[float]:
        """Every value of ratio `name` over the sittings."""
        return [float(x) for s in self.sittings for x in s["values"].get(name, [])]

    def span(self, name: str) -> tuple[float, float]:
        """(min, max) of ratio `name`'s values over the sittings."""
        v = self.values(name)
        return min(v), max(v)

    def band(self, name: str) -> str:
        """'≥ lo' or '≤ hi'."""
        r = self.toml["ratios"][name]
        return f"≥ {r['lo']:g}" if "lo" in r else f"≤ {r['hi']:g}"

    def table(self, leave_out=()) -> str:
        """Every ratio but those left out as Markdown: what it is, its baseline, its band."""
        lines = ["| ratio | median | measured (min–max) | values | band |", "|---|---:|---:|---:|---:|"]
        for name, r in self.toml["ratios"].items():
            if name not in leave_out:
                lo, hi = self.span(name)
                lines.append(f"| {r['about']} | {sig(r['median'], 4)} | {sig(lo, 4)}–{sig(hi, 4)} | "
                             f"{len(self.values(name))} | {self.band(name)} |")
        return "\n".join(lines)


class Reliability(Csv):
    """reliability.csv or reliability_before.csv: one hostile case per row, its outcome and seconds."""

    OUTCOMES = ("clear", "unclear", "accepted", "refused", "crash", "hang", "lost")

    def count(self, outcome: str) -> int:
        """How many cases had `outcome`."""
        return int((self.rows["outcome"] == outcome).sum())

    def groups(self) -> pd.DataFrame:
        """Per group of cases (the case's command: run, restart, mpi ...), cases tried and clear."""
        group = self.rows["case"].str.split(":").str[0].replace({"mpi 2": "mpi (2 and 3 ranks)",
                                                                 "mpi 3": "mpi (2 and 3 ranks)"})
        return self.rows.assign(group=group, clear=self.rows["outcome"] == "clear").groupby("group").agg(
            tried=("case", "size"), clear=("clear", "sum"))

    def outcome_table(self, before: "Reliability") -> str:
        """Outcomes before and now as Markdown (before labelled with the commit its code was at)."""
        lines = ["| commands | tried | " + " | ".join(self.OUTCOMES) + " |", "|---|" + "---:|" * (len(self.OUTCOMES) + 1)]
        for label, r in ((f"before ({before.rows['code'].iloc[0]})", before), ("now", self)):
            lines.append(f"| {label} | {len(r.rows)} | " + " | ".join(str(r.count(o)) for o in self.OUTCOMES) + " |")
        return "\n".join(lines)

    def group_table(self, before: "Reliability") -> str:
        """Per group of cases: tried, clear before, clear now, as Markdown."""
        now, then = self.groups(), before.groups()
        lines = ["| cases | tried | clear before | clear now |", "|---|---:|---:|---:|"]
        for g, r in now.iterrows():
            before_clear = (f"{then.loc[g, 'clear']} of {then.loc[g, 'tried']}" if g in then.index
                            else "– (new class)")
            lines.append(f"| {g} | {r.tried} | {before_clear} | {r.clear} |")
        return "\n".join(lines)


class StepBeforeAfter(Csv):
    """step_before_after.csv: the step's time of two commits timed in alternating blocks in one process
    (experiments/step_before_after.py), one row per block and side."""

    def table(self) -> str:
        """Per shape and search: each side's median ms per step, the median of the paired block ratios after /
        before and its bootstrap 95% interval (report/intervals.paired_ratio_interval)."""
        lines = ["| shape | search | blocks a side | before ms | after ms | after / before [95%] |",
                 "|---|---|---:|---:|---:|---:|"]
        for (shape, search), g in self.rows.groupby(["shape", "search"], sort=False):
            w = g.pivot(index=["built_first", "repeat"], columns="which", values="t_step")
            ratio, lo, hi = paired_ratio_interval(w["after"].to_numpy(), w["before"].to_numpy())
            lines.append(f"| {shape} | {search} | {len(w)} | {1e3 * w['before'].median():.3g} | "
                         f"{1e3 * w['after'].median():.3g} | {words.interval(ratio, lo, hi, digits=4)} |")
        return "\n".join(lines)

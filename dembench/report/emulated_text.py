"""RESULTS.md's accessors for the emulation (issue 31): the check against real 2-rank runs
(emulate_check.csv) and the emulated scales (emulated_*.csv, through bench/emulate.system_rows). Kept apart
from report/results_text.py, whose scan of results/*.csv reads measurements only."""
from __future__ import annotations

from functools import cached_property
from pathlib import Path

import numpy as np
import pandas as pd

from ..io.store import ok_rows
from .tables import provenance


class EmulateCheck:
    """emulate_check.csv: per series, rank and phase, the real 2-rank run's median and the emulation's."""

    def __init__(self, path: Path):
        self.path = path

    @cached_property
    def rows(self) -> pd.DataFrame:
        if not self.path.exists():
            raise FileNotFoundError(f"{self.path} does not exist (make emulate-check)")
        return pd.read_csv(self.path)

    @property
    def steps(self) -> pd.DataFrame:
        return self.rows[self.rows["phase"] == "step"]

    def count(self) -> int:
        return len(self.steps)

    def within(self, bound: float = 0.10) -> int:
        """Rank steps whose emulated median is within `bound` of the measured one."""
        return int((self.steps["error"].abs() <= bound).sum())

    def worst(self, phase: str = "step") -> float:
        """The largest |error| of a phase (a fraction)."""
        return float(self.rows[self.rows["phase"] == phase]["error"].abs().max())

    def repeats(self) -> tuple[int, int]:
        return int(self.rows["repeats_measured"].min()), int(self.rows["repeats_measured"].max())

    def provenance(self) -> str:
        return provenance(self.rows.assign(status="ok"))

    def table(self) -> str:
        """Markdown: a row per series and rank, each phase's error and the step's medians."""
        head = ("| shape | search | resolver | rank | step measured (ms) | step emulated (ms) | step | neighbor | "
                "resolution | force | integrate |")
        lines = [head, "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
        r = self.rows
        for (shape, search, resolver, rank), g in r.groupby(["shape", "search", "resolver", "rank"], sort=True):
            e = g.set_index("phase")
            step = e.loc["step"]
            cells = " | ".join(f"{100 * e.loc[p, 'error']:+.1f}%" for p in ("step", "neighbor", "resolution", "force",
                                                                          "integrate"))
            lines.append(f"| {shape} | {search} | {resolver} | {int(rank)} | {1e3 * step['t_measured']:.4g} | "
                         f"{1e3 * step['t_emulated']:.4g} | {cells} |")
        return "\n".join(lines)


class EmulatedScale:
    """An emulated_*.csv's rows and the P-rank steps they give (bench/emulate.system_rows)."""

    def __init__(self, path: Path):
        self.path = path

    @cached_property
    def raw(self) -> pd.DataFrame:
        if not self.path.exists():
            raise FileNotFoundError(f"{self.path} does not exist (make emulate)")
        return pd.read_csv(self.path)

    @cached_property
    def system(self) -> pd.DataFrame:
        from ..bench.emulate import system_rows

        return system_rows(self.raw)

    @property
    def ranks_measured(self) -> int:
        return int(len(ok_rows(self.raw[self.raw["rank"] >= 0])))

    def provenance(self) -> str:
        return provenance(ok_rows(self.raw[self.raw["rank"] >= 0]))

    def infeasible(self) -> pd.DataFrame:
        return self.raw[self.raw["status"] == "infeasible"]

    def series(self, shape: str, n: int, search: str) -> pd.DataFrame:
        s = self.system
        return s[(s["shape"] == shape) & (s["n"] == n) & (s["search"] == search)].sort_values("nodes")

    def value(self, shape: str, n: int, search: str, nodes: float, column: str) -> float:
        d = self.series(shape, n, search)
        d = d[d["nodes"] == nodes]
        if d.empty:
            raise KeyError(f"{self.path.name}: no emulated {shape} n={n} {search} on {nodes} nodes")
        return float(d[column].iloc[0])

    def ratio(self, shape: str, n: int, nodes: float, net: str = "fdr") -> float:
        """brute / cells emulated step at `nodes`."""
        return self.value(shape, n, "brute", nodes, f"t_step_{net}") / self.value(shape, n, "cells", nodes,
                                                                                 f"t_step_{net}")

    def crossover(self, shape: str, n: int, net: str = "fdr") -> float:
        """The fewest nodes at which brute's emulated step is below cells' (nan: never)."""
        b = self.series(shape, n, "brute").set_index("nodes")[f"t_step_{net}"]
        c = self.series(shape, n, "cells").set_index("nodes")[f"t_step_{net}"]
        wins = [k for k in sorted(set(b.index) & set(c.index)) if b[k] < c[k]]
        return float(wins[0]) if wins else float("nan")

    def span(self, column: str, **match) -> tuple[float, float]:
        d = self.system
        for k, v in match.items():
            d = d[d[k] == v]
        if d.empty:
            raise KeyError(f"{self.path.name}: no rows with {match}")
        return float(d[column].min()), float(d[column].max())

    def peak_efficiency(self, shape: str, n: int, search: str, net: str = "fdr") -> tuple[float, float]:
        """(the largest efficiency against one node, the nodes where it is)."""
        d = self.series(shape, n, search)
        k = int(np.nanargmax(d[f"efficiency_{net}"].values))
        return float(d[f"efficiency_{net}"].iloc[k]), float(d["nodes"].iloc[k])

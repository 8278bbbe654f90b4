"""The performance model's words: its validation beside every measured point, its leave-one-CG-out test, its
predictions at the paper's scales and the rank jitter it was fitted with."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from .csv_text import Csv
from .formats import pct, sig
from .tables import model_table6


class ModelValidation(Csv):
    """model_validation.csv: the performance model beside each measured multi-rank point (times in s,
    error the model's relative to the measured)."""

    def comm_factor(self) -> float:
        """The largest factor between the model's communication time and the measured one, either way."""
        r = self.rows["comm_model"] / self.rows["comm_measured"]
        return float(np.maximum(r, 1 / r).max())

    def worst(self) -> pd.Series:
        """The point with the largest |error|."""
        return self.rows.loc[self.rows["error"].abs().idxmax()]

    def halos(self, experiment: str = "parallel-strong") -> str:
        """The distinct measured halo rows per rank of one study's points, largest first, in words."""
        return ", ".join(f"{h:g}" for h in sorted(self.where(experiment=experiment)["halo_measured"].unique(),
                                                  reverse=True))

    def within(self, bound: float) -> int:
        """How many points the model is within `bound` (a fraction) of."""
        return int((self.rows["error"].abs() <= bound).sum())

    def table(self) -> str:
        """Every point as Markdown: measured and model ms per step, the model's error, halo rows and
        communication ms, measured / model."""
        lines = ["| study | shape | search | resolver | n | ranks | measured ms | model ms | error | "
                 "halo measured / model | comm measured / model ms |",
                 "|---|---|---|---|---:|---:|---:|---:|---:|---:|---:|"]
        for r in self.rows.itertuples():
            lines.append(f"| {r.experiment.removeprefix('parallel-')} | {r.shape} | {r.search} | {r.resolver} | "
                         f"{r.n:,} | {r.ranks} | {sig(1e3 * r.t_measured)} | {sig(1e3 * r.t_model)} | "
                         f"{pct(r.error, 1, sign=True)} | {r.halo_measured:g} / {r.halo_model:g} | "
                         f"{1e3 * r.comm_measured:.3f} / {1e3 * r.comm_model:.3f} |")
        return "\n".join(lines)


class ModelLoo(Csv):
    """model_loo.csv: each measured point predicted by the model refitted without its CG (model/scales.py);
    kind serial or multi-rank, where interpolated / extrapolated (serial) or the study (multi-rank)."""

    def _errors(self, kind: str, where: str | None = None) -> pd.Series:
        d = self.rows[self.rows["kind"] == kind]
        if where is not None:
            d = d[d["where"] == where]
        if d.empty:
            raise KeyError(f"{self.path.name}: no {kind} {where or ''} rows")
        return d["error"].abs()

    def median_error(self, kind: str, where: str | None = None) -> float:
        """The median |error| of the points of `kind` (and `where`); KeyError when there are none."""
        return float(self._errors(kind, where).median())

    def worst_error(self, kind: str, where: str | None = None) -> float:
        """The largest |error| of the points of `kind` (and `where`); KeyError when there are none."""
        return float(self._errors(kind, where).max())

    def count(self, kind: str, where: str | None = None) -> int:
        """How many points of `kind` (and `where`) there are; KeyError when there are none."""
        return int(len(self._errors(kind, where)))


class Model(Csv):
    """model.csv: the performance model's predictions by shape, resolver, search, n and ranks (times in s,
    overhead in %; Eq. 2's phi and kappa in s)."""

    def at(self, shape, resolver, search, n, ranks, col="t_step") -> float:
        """The predicted `col` (default t_step, s) at one shape, resolver, search, n and ranks."""
        return float(self.one(col, shape=shape, resolver=resolver, search=search, n=n, ranks=ranks))

    def over(self, shape, resolver, n, ranks, col="t_step") -> float:
        """brute's predicted `col` over cells' at one point."""
        return self.at(shape, resolver, "brute", n, ranks, col) / self.at(shape, resolver, "cells", n, ranks, col)

    def _crossovers(self) -> pd.DataFrame:
        """model.scales.crossovers of these predictions, indexed by (shape, resolver, n): ranks, cg (NaN: never)."""
        from ..model.scales import crossovers

        return crossovers(self.rows).set_index(["shape", "resolver", "n"])

    def crossover_table(self, ns) -> str:
        """Where brute overtakes cells as Markdown: per (shape, resolver) and n, the fewest ranks and their CG."""
        c = self._crossovers()
        lines = ["| shape (resolver) | " + " | ".join(f"{n:,}" for n in ns) + " |", "|---|" + "---:|" * len(ns)]
        for shape, resolver in sorted({(s, r) for s, r, _ in c.index}):
            cells = []
            for n in ns:
                ranks, cg = c.loc[(shape, resolver, n), ["ranks", "cg"]]
                cells.append("never" if ranks != ranks else f"{ranks:,.0f} ranks (CG {cg:.0f})")
            lines.append(f"| {shape} ({resolver}) | " + " | ".join(cells) + " |")
        return "\n".join(lines)

    def crossover_words(self, shape, resolver, n) -> str:
        """Where the model's brute overtakes cells for a bed of n, in words."""
        ranks, cg = self._crossovers().loc[(shape, resolver, n), ["ranks", "cg"]]
        if ranks != ranks:
            return "cells stays faster than brute at every rank count modelled"
        nodes = self.one("nodes", shape=shape, resolver=resolver, search="cells", n=n, ranks=int(ranks))
        return f"brute overtakes cells from {ranks:,.0f} ranks ({nodes:,.0f} nodes, CG {cg:,.0f})"

    def table6(self, **kw) -> str:
        """tables.model_table6 of these predictions (Table 6 at the paper's scale, beside the paper's ratio)."""
        return model_table6(self.rows, **kw)


def model_jitter(results: Path) -> float:
    """The ranks' relative compute jitter sigma the model uses (model.predict.measured_jitter over the
    measured studies and comm.csv's allreduce), a fraction."""
    from ..io.store import read_rows, read_sweep_rows
    from ..model.predict import measured_jitter
    from ..model.study import STUDIES

    measured = pd.concat([read_sweep_rows(results / f"{name}.csv") for name in STUDIES], ignore_index=True)
    return measured_jitter(measured, float(read_rows(results / "comm.csv")["allreduce"].iloc[-1]))

"""The parallel studies' words (Tables 6 and 7: strong and weak scaling): speedups, efficiencies and
overheads by shape, search and rank count, with their intervals; several beds pooled into one study."""
from __future__ import annotations

from functools import cached_property
from pathlib import Path

import pandas as pd

from .. import paper
from . import words
from .csv_text import Csv
from .formats import sig


class Scaling(Csv):
    """parallel_strong.csv (mode strong) or parallel_weak.csv (weak): medians over repeats per (shape,
    resolver, search, size, ranks), size the bed's n (strong) or the particles per rank cg (weak); times in
    s, overhead in %, speedup and efficiency as bench.scaling.with_scaling computes them."""

    def __init__(self, path: Path, mode: str):
        super().__init__(path)
        self.mode = mode

    @cached_property
    def med(self) -> pd.DataFrame:
        """Medians over repeats of this mode's rows (bench.scaling.with_scaling), indexed by (shape, resolver,
        search, size, ranks): size the bed's n (strong) or cg (weak)."""
        from ..bench.scaling import size_column, with_scaling

        rows = with_scaling(self.rows)
        rows = rows[rows["scaling"] == self.mode]
        return rows.groupby(["shape", "resolver", "search", size_column(self.mode), "ranks"]).median(numeric_only=True)

    @property
    def groups(self) -> list[tuple[str, str]]:
        """(shape, resolver) in the paper's shape order."""
        found = {(s, r) for s, r, *_ in self.med.index}
        return sorted(found, key=lambda g: (paper.SHAPES.index(g[0]), g[1]))

    def sizes(self, shape: str, resolver: str) -> list[int]:
        """The sizes (n or CG) measured for (shape, resolver), ascending."""
        return sorted({z for s, r, _, z, _ in self.med.index if (s, r) == (shape, resolver)})

    def v(self, shape, resolver, search, ranks, col="t_step", size=None) -> float:
        """The median of `col` at one point (size: n or CG; default the group's only one)."""
        if size is None:
            (size,) = self.sizes(shape, resolver)
        try:
            return float(self.med.loc[(shape, resolver, search, size, ranks), col])
        except KeyError:
            raise KeyError(f"{self.path.name}: no point {shape}, {resolver}, {search}, {size}, {ranks} ranks") from None

    def repeats(self, shape, resolver, search, ranks, col="overhead_pct", size=None) -> list[float]:
        """`col` of every repeat at one point, smallest first."""
        r = self.where(shape=shape, resolver=resolver, search=search, ranks=ranks)
        if size is not None:
            r = r[r["n" if self.mode == "strong" else "cg"] == size]
        return sorted(r[col])

    def ms(self, *point, **kw) -> float:
        """The median of `col` at one point, in ms (v's arguments)."""
        return 1e3 * self.v(*point, **kw)

    def over(self, shape, resolver, ranks, col="t_step", size=None) -> float:
        """brute's median `col` over cells' at one point."""
        return self.v(shape, resolver, "brute", ranks, col, size) / self.v(shape, resolver, "cells", ranks, col, size)

    def values(self, col: str, ranks: int, search: str | None = None) -> list[float]:
        """The medians of `col` at `ranks` over every group and size (of one search)."""
        m = self.med.reset_index()
        m = m[(m["ranks"] == ranks) & ((m["search"] == search) if search else True)]
        return list(m[col])

    def wait_shares(self, ranks: int = 2, search: str = "cells") -> list[float]:
        """Per group, the share of the communication time that is not the halo refresh (the wait at the
        step's reduction for the slower rank), a fraction."""
        return [1 - self.v(s, r, search, ranks, "t_halo") / self.v(s, r, search, ranks, "t_comm") for s, r in self.groups]

    def neighbor_speedup(self, shape, resolver) -> float:
        """brute's neighbor-estimate time on 1 rank over 2 (strong)."""
        return self.v(shape, resolver, "brute", 1, "t_neighbor") / self.v(shape, resolver, "brute", 2, "t_neighbor")

    def pair_speedup(self, shape, resolver, ranks: int = 2) -> float:
        """The pair-count argument for brute's neighbor speedup: n(n−1)/2 / (k(k−1)/2 + k h), k = n/p own and
        h halo rows per rank (strong)."""
        (n,) = self.sizes(shape, resolver)
        k, h = n / ranks, self.v(shape, resolver, "brute", ranks, "halo_mean")
        return n * (n - 1) / 2 / (k * (k - 1) / 2 + k * h)

    def denser(self, shape, resolver, size, ranks: int = 2) -> float:
        """How much higher the coordination of the bed run on `ranks` is than that of the one-rank bed at
        the same CG (weak: the beds differ), a fraction."""
        return (self.v(shape, resolver, "cells", ranks, "bed_coordination", size)
                / self.v(shape, resolver, "cells", 1, "bed_coordination", size) - 1)

    def pair_growth(self, shape, resolver, size, ranks: int = 2) -> float:
        """brute's pairs to test per rank on `ranks` over one rank at the same CG: (k(k−1)/2 + k h) / (k(k−1)/2),
        k = CG and h halo rows per rank (weak)."""
        h = self.v(shape, resolver, "brute", ranks, "halo_mean", size)
        return (size * (size - 1) / 2 + size * h) / (size * (size - 1) / 2)

    def strong_table(self) -> str:
        """The strong-scaling summary as Markdown: ms per step 1 → 2 ranks, speedups, cells' efficiency and
        overhead, brute / cells."""
        lines = ["| shape | resolver | brute ms 1 → 2 ranks | cells ms 1 → 2 ranks | speedup brute | speedup cells | "
                 "efficiency cells | overhead % cells | brute / cells 1 → 2 ranks |",
                 "|---|---|---:|---:|---:|---:|---:|---:|---:|"]
        for s, r in self.groups:
            eff = f"{self.v(s, r, 'cells', 2, 'efficiency'):.2f}"
            lines.append(f"| {s} | {r} | {sig(self.ms(s, r, 'brute', 1))} → {sig(self.ms(s, r, 'brute', 2))} | "
                         f"{sig(self.ms(s, r, 'cells', 1))} → {sig(self.ms(s, r, 'cells', 2))} | "
                         f"{self.v(s, r, 'brute', 2, 'speedup'):.2f} | {self.v(s, r, 'cells', 2, 'speedup'):.2f} | "
                         + eff
                         + f" | {self.v(s, r, 'cells', 2, 'overhead_pct'):.1f} | "
                         f"{sig(self.over(s, r, 1))} → {sig(self.over(s, r, 2))} |")
        return "\n".join(lines)

    def one_over(self, shape, resolver, search, size, ranks: int = 2) -> tuple[float, float, float]:
        """(T(1) / T(p), lo, hi): the one-rank point's median step over the p-rank point's (strong: the
        speedup; weak: the efficiency) and its bootstrap 95% interval, bed seeds drawn alike on both sides
        (report/intervals.py; with fewer than 5 repeats a side, their envelope)."""
        from .intervals import ratio_interval

        r = self.where(shape=shape, resolver=resolver, search=search)
        r = r[r["n" if self.mode == "strong" else "cg"] == size]
        return ratio_interval(r[r["ranks"] == 1], r[r["ranks"] == ranks])

    def seeds(self, shape, resolver, size, search=None) -> list[int]:
        """The bed seeds measured at one size (with one search, when given)."""
        r = self.where(shape=shape, resolver=resolver)
        if search is not None:
            r = r[r["search"] == search]
        return sorted(int(v) for v in r[r["n" if self.mode == "strong" else "cg"] == size]["seed"].unique())

    def speedup_table(self, ranks: int = 2) -> str:
        """Strong scaling's speedup T(n, 1) / T(n, p) per shape, resolver, n and search with its 95% interval
        over beds and repeats, and whether the interval lies above p (superlinear), below it, or holds it."""
        lines = ["| shape | resolver | n | search | speedup on 2 ranks [95%] | against 2 | seeds |",
                 "|---|---|---:|---|---:|---|---|"]
        for s, r in self.groups:
            for z in self.sizes(s, r):
                for search in ("brute", "cells"):
                    x, lo, hi = self.one_over(s, r, search, z, ranks)
                    word = "superlinear" if lo > ranks else "sublinear" if hi < ranks else "not told apart"
                    lines.append(f"| {s} | {r} | {z:,} | {search} | {x:.2f} [{lo:.2f}, {hi:.2f}] | {word} | "
                                 f"{', '.join(map(str, self.seeds(s, r, z, search)))} |")
        return "\n".join(lines)

    def flat_words(self, size, search: str = "cells") -> str:
        """Per (shape, resolver) at `size` (weak), the efficiency T(CG, 1) / T(2 CG, 2) with its interval and
        its word by report/words.flat: "flat" only within ±10% of 1, else slower / faster on 2 ranks where the
        interval excludes 1, else "not resolved"."""
        out = []
        for s, r in self.groups:
            if size in self.sizes(s, r):
                e, lo, hi = self.one_over(s, r, search, size)
                word = words.flat(lo, hi, up="faster on 2 ranks", down="slower on 2 ranks")
                out.append(f"{s}s {e:.2f} [{lo:.2f}, {hi:.2f}], {word}")
        return "; ".join(out)

    def replicated_table(self, deposited: "Scaling") -> str:
        """Weak scaling on replicated beds (these rows) beside the same points on beds deposited whole
        (`deposited`): per shape, CG and search the two-rank bed's coordination over the one-rank bed's,
        and the efficiency T(CG, 1) / T(2 CG, 2) of each, the replicated one with its 95% interval."""
        lines = ["| shape | CG | search | coordination 2 ranks / 1, deposited | coordination, replicated | "
                 "efficiency, deposited | efficiency, replicated [95%] | seeds |",
                 "|---|---:|---|---:|---:|---:|---:|---|"]
        for s, r in self.groups:
            for z in self.sizes(s, r):
                for search in ("brute", "cells"):
                    eff, lo, hi = self.one_over(s, r, search, z)
                    dep = deposited.v(s, r, search, 2, "efficiency", z)
                    lines.append(f"| {s} | {z:,} | {search} | {1 + deposited.denser(s, r, z):.3f} | "
                                 f"{1 + self.denser(s, r, z):.3f} | {dep:.2f} | {eff:.2f} [{lo:.2f}, {hi:.2f}] | "
                                 f"{', '.join(map(str, self.seeds(s, r, z, search)))} |")
        return "\n".join(lines)

    def weak_table(self) -> str:
        """The weak-scaling summary as Markdown: cells' ms per step 1 → 2 ranks, efficiencies, overheads,
        halo rows per rank, by shape and CG."""
        lines = ["| shape | CG | step ms, cells, 1 → 2 ranks | efficiency cells | efficiency brute | overhead % cells | "
                 "overhead % brute | halo rows per rank |", "|---|---:|---:|---:|---:|---:|---:|---:|"]
        for s, r in self.groups:
            for z in self.sizes(s, r):
                lines.append(f"| {s} | {z:,} | {sig(self.ms(s, r, 'cells', 1, size=z), 2)} → "
                             f"{sig(self.ms(s, r, 'cells', 2, size=z), 2)} | "
                             f"{self.v(s, r, 'cells', 2, 'efficiency', z):.2f} | "
                             f"{self.v(s, r, 'brute', 2, 'efficiency', z):.2f} | "
                             f"{self.v(s, r, 'cells', 2, 'overhead_pct', z):.1f} | "
                             f"{self.v(s, r, 'brute', 2, 'overhead_pct', z):.1f} | "
                             f"{self.v(s, r, 'cells', 2, 'halo_mean', z):g} |")
        return "\n".join(lines)


def pooled(a: "Scaling", b: "Scaling") -> "Scaling":
    """b's rows with a's rows of the same (shape, resolver, n, search) series: one study measured on more beds
    (seed 1 in a, seeds 2 and 3 in b), as a Scaling. Only b's beds measured on every rank count b has are
    taken (a study in progress adds a series once a bed of it is complete)."""
    series = ["shape", "resolver", "n", "search"]
    ranks = set(b.rows["ranks"])
    full = b.rows.groupby(series + ["seed"])["ranks"].transform(lambda r: set(r) >= ranks)
    done = b.rows[full.astype(bool).values]
    keys = set(map(tuple, done[series].values.tolist()))
    mine = a.rows[[k in keys for k in map(tuple, a.rows[series].values.tolist())]]
    both = Scaling(b.path, b.mode)
    both.rows = pd.concat([mine, done], ignore_index=True)
    return both

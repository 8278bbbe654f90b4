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

    def within(self, bound: float = 0.10, column: str = "error") -> int:
        """Rank steps whose emulated median (`column` error_q25: lower quartile) is within `bound` of the
        measured one."""
        return int((self.steps[column].abs() <= bound).sum())

    def self_above(self, bound: float = 0.10) -> int:
        """Rank steps whose real runs disagree with themselves (even over odd repeats) by more than `bound`."""
        return int((self.steps["measured_self_error"].abs() > bound).sum())

    def spread_span(self, which: str) -> tuple[float, float]:
        """(least, most) over rank steps of their slowest repeat over their fastest (`which`: measured or
        emulated)."""
        v = 1.0 + self.steps[f"spread_{which}"]
        return float(v.min()), float(v.max())

    def self_worst(self) -> float:
        return float(self.steps["measured_self_error"].abs().max())

    def worst(self, phase: str = "step") -> float:
        """The largest |error| of a phase (a fraction)."""
        return float(self.rows[self.rows["phase"] == phase]["error"].abs().max())

    def same_direction(self, bound: float = 0.10) -> tuple[int, int]:
        """(rank steps off by more than `bound` whose neighbor, resolution and force errors all share the
        step's sign, rank steps off by more than `bound`)."""
        r = self.rows
        off = self.steps[self.steps["error"].abs() > bound]
        same = 0
        for _, s in off.iterrows():
            mine = r[(r["shape"] == s["shape"]) & (r["search"] == s["search"]) & (r["resolver"] == s["resolver"])
                     & (r["rank"] == s["rank"]) & r["phase"].isin(("neighbor", "resolution", "force"))]
            same += int((np.sign(mine["error"]) == np.sign(s["error"])).all())
        return same, len(off)

    def work_difference(self) -> float:
        """The largest relative difference of candidate pairs or contacts per step, emulated against real."""
        st = self.steps
        return float(max((st["pairs_emulated"] / st["pairs_measured"] - 1).abs().max(),
                         (st["contacts_emulated"] / st["contacts_measured"] - 1).abs().max()))

    def repeats(self) -> tuple[int, int]:
        return int(self.rows["repeats_measured"].min()), int(self.rows["repeats_measured"].max())

    def provenance(self) -> str:
        return provenance(self.rows.assign(status="ok"))

    def table(self) -> str:
        """Markdown: a row per series and rank, each phase's error and the step's medians."""
        head = ("| shape | search | resolver | rank | step measured (ms) | step emulated (ms) | step | self | q25 | "
                "neighbor | resolution | force | integrate |")
        lines = [head, "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
        r = self.rows
        for (shape, search, resolver, rank), g in r.groupby(["shape", "search", "resolver", "rank"], sort=True):
            e = g.set_index("phase")
            step = e.loc["step"]
            cells = " | ".join([f"{100 * step['error']:+.1f}%", f"{100 * step['measured_self_error']:+.1f}%",
                                f"{100 * step['error_q25']:+.1f}%"]
                               + [f"{100 * e.loc[p, 'error']:+.1f}%" for p in ("neighbor", "resolution", "force",
                                                                             "integrate")])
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

    def crossover_table(self, model=None) -> str:
        """Markdown: per shape and bed, the fewest nodes at which brute's emulated step is below cells' (and its
        CG), the model's (model.csv) and the paper's where it gives one."""
        # the paper: Table 6 (10^6 ellipsoids: brute / cells below 1 from 64 nodes) and its text on Fig. 12
        # (poly-ellipsoids: brute faster from 4 nodes at 150k and from 32 nodes at 10^6)
        paper_says = {("ellipsoid", 1_000_000): 64, ("poly-ellipsoid", 150_000): 4, ("poly-ellipsoid", 1_000_000): 32}
        lines = ["| shape | bodies | nodes emulated | brute faster from (emulated) | CG there | model | paper |",
                 "|---|---:|---|---:|---:|---:|---:|"]
        s = self.system
        strong = s[s["fixed_blocks"].astype(str) == "False"]
        for (shape, n), g in strong.groupby(["shape", "n"]):
            nodes = sorted(g["nodes"].unique())
            if len(nodes) < 2:
                continue
            k = self.crossover(shape, int(n))
            mk = "–"
            if model is not None:
                m = ok_rows(model[(model["shape"] == shape) & (model["n"] == n)
                                  & (model["resolver"] == g["resolver"].iloc[0]) & (model["nodes"] >= 1)])
                b = m[m["search"] == "brute"].set_index("nodes")["t_step"]
                c = m[m["search"] == "cells"].set_index("nodes")["t_step"]
                wins = [x for x in sorted(set(b.index) & set(c.index)) if b[x] < c[x]]
                mk = f"{wins[0]:g}" if wins else "never"
            pk = paper_says.get((shape, int(n)))
            lines.append(f"| {shape} | {int(n):,} | {nodes[0]:g}–{nodes[-1]:g} | "
                         f"{'never' if k != k else f'{k:g}'} | {'–' if k != k else f'{int(n) / (16 * k):,.0f}'} | "
                         f"{mk} | {pk if pk else '–'} |")
        return "\n".join(lines)

    def speedup_ratio(self, shape: str, n: int, net: str = "fdr") -> tuple[float, float]:
        """(mean, last) over node counts beyond the first of brute's speedup over cells' (the paper: 1.5 on
        average at 10^6, so cells' speedup about a third lower)."""
        b = self.series(shape, n, "brute").set_index("nodes")[f"speedup_{net}"]
        c = self.series(shape, n, "cells").set_index("nodes")[f"speedup_{net}"]
        common = [k for k in sorted(set(b.index) & set(c.index))][1:]
        r = np.array([b[k] / c[k] for k in common])
        return (float(r.mean()), float(r[-1])) if len(r) else (float("nan"), float("nan"))

    def weak_growth(self, column: str = "t_compute") -> tuple[float, float, float]:
        """(first, last nodes' value, last / first) of the weak series (fixed blocks, brute)."""
        s = self.system
        w = s[(s["fixed_blocks"].astype(str) == "True") & (s["search"] == "brute")].sort_values("nodes")
        if w.empty:
            raise KeyError(f"{self.path.name}: no weak-scaling rows")
        return float(w[column].iloc[0]), float(w[column].iloc[-1]), float(w[column].iloc[-1] / w[column].iloc[0])

    def weak_nodes(self) -> tuple[float, float]:
        s = self.system
        w = s[(s["fixed_blocks"].astype(str) == "True") & (s["search"] == "brute")]
        return float(w["nodes"].min()), float(w["nodes"].max())

    def table6(self, model=None, shape: str = "ellipsoid", n: int = 1_000_000) -> str:
        from ..paper import PAPER_RESOLVER
        from .tables import emulated_table6

        return emulated_table6(self.raw, model, shape, PAPER_RESOLVER[shape], n)

    def sharing(self) -> pd.DataFrame:
        """Per point and rank, the median step beside a second emulated rank (concurrent 2) over the median
        alone (concurrent 1): what sharing this machine's cache and memory bandwidth costs a rank."""
        d = ok_rows(self.raw[self.raw["rank"] >= 0])
        keys = ["shape", "search", "resolver", "n", "ranks", "rank"]
        med = d.groupby(keys + ["concurrent"])["t_step"].median().unstack("concurrent")
        if 1 not in med.columns or 2 not in med.columns:
            raise KeyError(f"{self.path.name}: no rows both alone and paired")
        med = med.dropna()
        return med.assign(ratio=med[2] / med[1]).reset_index()

    def sharing_span(self, **match) -> tuple[float, float, float]:
        """(least, median, most) of the paired / alone ratio over the ranks matching `match`."""
        s = self.sharing()
        for k, v in match.items():
            s = s[s[k] == v]
        return float(s["ratio"].min()), float(s["ratio"].median()), float(s["ratio"].max())

    def grids(self) -> str:
        """The grids the strong points ran on, in words: how many split the base only (pz = 1)."""
        s = self.system
        flat = s["grid"].astype(str).str.endswith("x1")
        return f"{int(flat.sum())} of {len(s)} points on a grid of one layer of blocks (px x py x 1)"

    def repeat_span(self) -> tuple[int, int]:
        return int(self.system["repeats"].min()), int(self.system["repeats"].max())

    def infeasible_words(self) -> str:
        d = self.infeasible()
        if d.empty:
            return "none"
        parts = sorted({(r.shape, int(r.n), int(r.ranks) // 16) for r in d.itertuples()})
        by = {}
        for shape, n, nodes in parts:
            by.setdefault((shape, n), []).append(nodes)
        return "; ".join(f"{n:,} {shape}s on {', '.join(str(k) for k in sorted(v))} nodes"
                         for (shape, n), v in sorted(by.items()))

    def most_nodes(self, shape: str, n: int) -> float:
        b = self.series(shape, n, "brute")["nodes"]
        c = self.series(shape, n, "cells")["nodes"]
        common = sorted(set(b) & set(c))
        if not common:
            raise KeyError(f"{self.path.name}: no emulated {shape} n={n}")
        return float(common[-1])

    def crossover_words(self, shape: str, n: int) -> str:
        k = self.crossover(shape, n)
        if k != k:
            top = self.most_nodes(shape, n)
            return f"no node count up to {top:,g} (cells stays faster)"
        return f"{k:,g} nodes (CG {n / (16 * k):,.0f})"

    def order_words(self, a: str, b: str, n: int, column: str, search: str = "cells") -> str:
        """"below" or "above": shape a's `column` against shape b's at the most nodes both have."""
        top = min(self.most_nodes(a, n), self.most_nodes(b, n))
        return "below" if self.value(a, n, search, top, column) < self.value(b, n, search, top, column) else "above"

    def superlinear_words(self, shape: str, n: int) -> str:
        """Which searches' efficiency exceeds 1 somewhere (superlinear), in words."""
        sup = [s for s in ("brute", "cells") if self.peak_efficiency(shape, n, s)[0] > 1.0]
        if not sup:
            return "neither superlinear"
        return ("both superlinear" if len(sup) == 2 else f"{sup[0]} superlinear, the other not")

    def model_words(self, model) -> str:
        """Where the model and the emulation disagree on 10^6 ellipsoids' brute / cells, in words: the node
        counts both have where their ratios differ by more than a fifth, and how."""
        if model is None or not len(model):
            return ""
        m = ok_rows(model[(model["shape"] == "ellipsoid") & (model["resolver"] == "yan2010") & (model["n"] == 1_000_000)
                          & (model["nodes"] >= 1)])
        b = m[m["search"] == "brute"].set_index("nodes")["t_step"]
        c = m[m["search"] == "cells"].set_index("nodes")["t_step"]
        nodes = self.series("ellipsoid", 1_000_000, "cells")["nodes"]
        far = []
        for k in nodes:
            if k in b.index and k in c.index and k in set(self.series("ellipsoid", 1_000_000, "brute")["nodes"]):
                mine, theirs = self.ratio("ellipsoid", 1_000_000, k), b[k] / c[k]
                if abs(mine / theirs - 1) > 0.2:
                    far.append(f"{k:g} ({mine:.2f} emulated, {theirs:.2f} model)")
        if not far:
            return "The model's brute / cells is within a fifth of the emulated one at every node count both have."
        return ("The model's brute / cells differs from the emulated one by more than a fifth at " + ", ".join(far)
                + " nodes: the model interpolates one-rank steps of whole beds of CG bodies, while an emulated rank "
                  "holds its own rows and a halo of copies and is measured beside a second rank.")

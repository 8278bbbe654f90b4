"""RESULTS.md's accessors for the emulation (issue 31): the check against real 2-rank runs
(emulate_check.csv) and the emulated scales (emulated_*.csv, through bench/emulate.system_rows). Kept apart
from report/results_text.py, whose scan of results/*.csv reads measurements only."""
from __future__ import annotations

from functools import cached_property
from pathlib import Path

import numpy as np
import pandas as pd

from .. import paper
from ..io.store import ok_rows
from .tables import provenance

# The emulation's resolution, for every word the report puts on its numbers: two times count as different only
# when they differ by more than LEVEL (item 2's bound on an emulated step against a real one; the check's real
# runs disagree with themselves by as much), so "faster", "superlinear" and "crossover" all mean beyond it.
LEVEL = 0.10


class EmulateCheck:
    """emulate_check.csv: per series, rank and phase, the real 2-rank run's median and the emulation's."""

    def __init__(self, path: Path):
        self.path = path

    @cached_property
    def rows(self) -> pd.DataFrame:
        """Every row of emulate_check.csv; FileNotFoundError when it does not exist (make emulate-check)."""
        if not self.path.exists():
            raise FileNotFoundError(f"{self.path} does not exist (make emulate-check)")
        return pd.read_csv(self.path)

    @property
    def steps(self) -> pd.DataFrame:
        """The whole step's rows (phase "step"): one per series and rank."""
        return self.rows[self.rows["phase"] == "step"]

    def count(self) -> int:
        """How many rank steps were checked."""
        return len(self.steps)

    def within(self, bound: float = 0.10, column: str = "error") -> int:
        """Rank steps whose emulated median (`column` error_q25: lower quartile) is within `bound` of the
        measured one."""
        return int((self.steps[column].abs() <= bound).sum())

    def self_above(self, bound: float = 0.10, column: str = "measured_self_error") -> int:
        """Rank steps whose real runs disagree with themselves (even over odd repeats) by more than `bound`."""
        return int((self.steps[column].abs() > bound).sum())

    def spread_span(self, which: str) -> tuple[float, float]:
        """(least, most) over rank steps of their slowest repeat over their fastest (`which`: measured or
        emulated)."""
        v = 1.0 + self.steps[f"spread_{which}"]
        return float(v.min()), float(v.max())

    def self_worst(self, column: str = "measured_self_error") -> float:
        """The largest |`column`| over the rank steps (default: the real runs' disagreement with
        themselves)."""
        return float(self.steps[column].abs().max())

    def worst(self, phase: str = "step", column: str = "error") -> float:
        """The largest |error| of a phase (a fraction)."""
        return float(self.rows[self.rows["phase"] == phase][column].abs().max())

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
        """(fewest, most) repeats of a real run (repeats_measured)."""
        return int(self.rows["repeats_measured"].min()), int(self.rows["repeats_measured"].max())

    def provenance(self) -> str:
        """Where and at what commit the rows were measured (report.tables.provenance; every row counted)."""
        return provenance(self.rows.assign(status="ok"))

    def table(self) -> str:
        """Markdown: a row per series and rank, each phase's error and the step's medians."""
        head = ("| shape | search | resolver | rank | step measured (ms) | step emulated (ms) | step | self | q25 | "
                "least | self (least) | neighbor | resolution | force | integrate |")
        lines = [head, "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
        r = self.rows
        for (shape, search, resolver, rank), g in r.groupby(["shape", "search", "resolver", "rank"], sort=True):
            e = g.set_index("phase")
            step = e.loc["step"]
            cells = " | ".join([f"{100 * step['error']:+.1f}%", f"{100 * step['measured_self_error']:+.1f}%",
                                f"{100 * step['error_q25']:+.1f}%", f"{100 * step['error_min']:+.1f}%",
                                f"{100 * step['measured_self_error_min']:+.1f}%"]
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
        """The CSV's rows of every status; FileNotFoundError when it does not exist (make emulate)."""
        if not self.path.exists():
            raise FileNotFoundError(f"{self.path} does not exist (make emulate)")
        return pd.read_csv(self.path)

    @cached_property
    def system(self) -> pd.DataFrame:
        """The P-rank step of every emulated point (bench/emulate.system_rows of the raw rows)."""
        from ..bench.emulate import system_rows

        return system_rows(self.raw)

    @property
    def ranks_measured(self) -> int:
        """How many ok rank rows (rank >= 0) the file holds."""
        return int(len(ok_rows(self.raw[self.raw["rank"] >= 0])))

    def provenance(self) -> str:
        """Where and at what commit the ok rank rows were measured (report.tables.provenance)."""
        return provenance(ok_rows(self.raw[self.raw["rank"] >= 0]))

    def infeasible(self) -> pd.DataFrame:
        """The rows of the points recorded infeasible (status infeasible: blocks thinner than the border)."""
        return self.raw[self.raw["status"] == "infeasible"]

    def series(self, shape: str, n: int, search: str) -> pd.DataFrame:
        """A strong-scaling series' P-rank steps by nodes (the weak series' blocks are fixed: not these)."""
        s = self.system
        return s[(s["shape"] == shape) & (s["n"] == n) & (s["search"] == search)
                 & (s["fixed_blocks"].astype(str) == "False")].sort_values("nodes")

    def value(self, shape: str, n: int, search: str, nodes: float, column: str) -> float:
        """`column` of one strong-scaling point (shape, n, search) at `nodes`; KeyError when there is none."""
        d = self.series(shape, n, search)
        d = d[d["nodes"] == nodes]
        if d.empty:
            raise KeyError(f"{self.path.name}: no emulated {shape} n={n} {search} on {nodes} nodes")
        return float(d[column].iloc[0])

    def ratio(self, shape: str, n: int, nodes: float, net: str = "fdr") -> float:
        """brute / cells emulated step at `nodes`."""
        return self.value(shape, n, "brute", nodes, f"t_step_{net}") / self.value(shape, n, "cells", nodes,
                                                                                 f"t_step_{net}")

    def ratios(self, shape: str, n: int, net: str = "fdr") -> pd.Series:
        """brute / cells emulated step by node count (the nodes both searches have)."""
        b = self.series(shape, n, "brute").set_index("nodes")[f"t_step_{net}"]
        c = self.series(shape, n, "cells").set_index("nodes")[f"t_step_{net}"]
        common = sorted(set(b.index) & set(c.index))
        return pd.Series([b[k] / c[k] for k in common], index=common, dtype=float)

    def crossover(self, shape: str, n: int, net: str = "fdr", below: float = 1 - LEVEL) -> float:
        """The fewest nodes from which on brute / cells stays below `below` at every node count (default: brute
        faster beyond LEVEL; 1 + LEVEL: brute no longer slower beyond it); nan: not at the most nodes."""
        r = self.ratios(shape, n, net)
        k = len(r)
        while k > 0 and r.values[k - 1] < below:
            k -= 1
        return float(r.index[k]) if k < len(r) else float("nan")

    def span(self, column: str, **match) -> tuple[float, float]:
        """(min, max) of `column` over the P-rank steps matching `match`; KeyError when none does."""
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
        """Markdown: per shape and bed, brute / cells at the fewest and the most nodes, the fewest nodes from which
        on the two stay alike (brute no more than LEVEL slower) and brute stays faster beyond LEVEL (and its CG),
        the model's (model.csv, the same rule) and the paper's where it gives one."""
        # the paper's text on Figs. 11 and 12 (paper.CROSSOVER_NODES)
        paper_says = {key: int(v) for key, v in paper.CROSSOVER_NODES.items()}
        pct = f"{LEVEL:.0%}"
        lines = [f"| shape | bodies | nodes | brute / cells, fewest nodes | most nodes | within {pct} from | "
                 f"brute faster by > {pct} from | CG there | model: faster from | paper: faster from |",
                 "|---|---:|---|---:|---:|---:|---:|---:|---:|---:|"]
        s = self.system
        strong = s[s["fixed_blocks"].astype(str) == "False"]
        for (shape, n), g in strong.groupby(["shape", "n"]):
            r = self.ratios(shape, int(n))
            if len(r) < 2:
                continue
            k, alike = self.crossover(shape, int(n)), self.crossover(shape, int(n), below=1 + LEVEL)
            mk = "–"
            if model is not None:
                m = ok_rows(model[(model["shape"] == shape) & (model["n"] == n)
                                  & (model["resolver"] == g["resolver"].iloc[0]) & (model["nodes"] >= 1)])
                b = m[m["search"] == "brute"].set_index("nodes")["t_step"]
                c = m[m["search"] == "cells"].set_index("nodes")["t_step"]
                common = sorted(set(b.index) & set(c.index))
                j = len(common)
                while j > 0 and b[common[j - 1]] < (1 - LEVEL) * c[common[j - 1]]:
                    j -= 1
                mk = f"{common[j]:g}" if j < len(common) else "never"
            pk = paper_says.get((shape, int(n)))
            never = "never"
            lines.append(f"| {shape} | {int(n):,} | {r.index[0]:g}–{r.index[-1]:g} | {r.iloc[0]:.2f} | {r.iloc[-1]:.2f} | "
                         f"{never if alike != alike else f'{alike:g}'} | {never if k != k else f'{k:g}'} | "
                         f"{'–' if k != k else f'{int(n) / (16 * k):,.0f}'} | {mk} | {pk if pk else '–'} |")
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
        """(fewest, most) nodes of the weak series (fixed blocks, brute)."""
        s = self.system
        w = s[(s["fixed_blocks"].astype(str) == "True") & (s["search"] == "brute")]
        return float(w["nodes"].min()), float(w["nodes"].max())

    def table6(self, model=None, shape: str = "ellipsoid", n: int = 1_000_000) -> str:
        """Table 6 at the paper's scale from these rows (tables.emulated_table6): `shape` with the paper's
        resolver at n bodies, beside `model`'s rows."""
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
        """(fewest, most) repeats of a P-rank step (the system rows' `repeats`)."""
        return int(self.system["repeats"].min()), int(self.system["repeats"].max())

    def infeasible_words(self) -> str:
        """The infeasible points in words, by shape and n with their node counts (16 ranks a node); "none"
        without any."""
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
        """The most nodes at which both brute and cells were emulated for (shape, n); KeyError when none."""
        b = self.series(shape, n, "brute")["nodes"]
        c = self.series(shape, n, "cells")["nodes"]
        common = sorted(set(b) & set(c))
        if not common:
            raise KeyError(f"{self.path.name}: no emulated {shape} n={n}")
        return float(common[-1])

    def crossover_words(self, shape: str, n: int) -> str:
        """Where brute overtakes cells by more than LEVEL for (shape, n), in words with the nodes and CG; else
        up to which nodes it does not, and whether the two come within LEVEL."""
        nodes = lambda k: f"{k:,g} node{'' if k == 1 else 's'} (CG {n / (16 * k):,.0f})"
        k = self.crossover(shape, n)
        if k == k:
            return f"from {nodes(k)}"
        top, alike = self.most_nodes(shape, n), self.crossover(shape, n, below=1 + LEVEL)
        if alike == alike:
            return (f"at no node count up to {top:,g}; from {nodes(alike)} the two are within {LEVEL:.0%} of each "
                    "other")
        return f"at no node count up to {top:,g} (cells faster by more than {LEVEL:.0%} throughout)"

    def order_words(self, a: str, b: str, n: int, column: str, search: str = "cells") -> str:
        """"below", "above" or "within LEVEL of": shape a's `column` against shape b's at the most nodes both have."""
        top = min(self.most_nodes(a, n), self.most_nodes(b, n))
        q = self.value(a, n, search, top, column) / self.value(b, n, search, top, column)
        return "below" if q < 1 - LEVEL else "above" if q > 1 + LEVEL else f"within {LEVEL:.0%} of"

    def overhead_words(self, shape: str, n: int, net: str = "fdr") -> str:
        """"above", "below" or "within LEVEL of": brute's overhead % against cells' at the most nodes."""
        top = self.most_nodes(shape, n)
        q = self.value(shape, n, "brute", top, f"overhead_pct_{net}") / self.value(shape, n, "cells", top,
                                                                                 f"overhead_pct_{net}")
        return "below" if q < 1 - LEVEL else "above" if q > 1 + LEVEL else f"within {LEVEL:.0%} of"

    def superlinear_words(self, shape: str, n: int) -> str:
        """Which searches' efficiency exceeds 1 + LEVEL somewhere (superlinear beyond the emulation's resolution),
        in words."""
        sup = [s for s in ("brute", "cells") if self.peak_efficiency(shape, n, s)[0] > 1.0 + LEVEL]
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


def measured_cost(shape: str, resolver: str, serial: pd.DataFrame | None, strong: pd.DataFrame | None = None,
                  emulated: pd.DataFrame | None = None) -> pd.DataFrame:
    """Seconds per particle-step of one rank against CG, measured: the serial beds (paper_serial.csv, CG 50-5,000),
    the 20,000-body bed on one rank (parallel_strong.csv) and, measured by emulation, the rank with the most own +
    halo rows of 10^6 bodies on one node (emulated_scale.csv, CG 62,500; a step over its own rows). Medians over
    repeats; columns search, cg, t_particle_step, source."""
    out = []
    for frame, source in ((serial, "serial"), (strong, "serial")):
        if frame is None or not len(frame):
            continue
        d = ok_rows(frame[(frame["shape"] == shape) & (frame["resolver"] == resolver) & (frame["ranks"] == 1)])
        for (search, cg), g in d.groupby(["search", "n"]):
            out.append(dict(search=search, cg=int(cg), t_particle_step=float(g["t_step"].median()) / cg, source=source))
    if emulated is not None and len(emulated):
        e = ok_rows(emulated[(emulated["shape"] == shape) & (emulated["resolver"] == resolver)
                             & (emulated["n"] == 1_000_000) & (emulated["ranks"] == 16) & (emulated["rank"] >= 0)])
        for search, g in e.groupby("search"):
            busiest = g.loc[(g["own"] + g["halo"]) == (g["own"] + g["halo"]).max()]
            own = int(busiest["own"].iloc[0])
            out.append(dict(search=search, cg=62_500, t_particle_step=float(busiest["t_step"].median()) / own,
                            source="emulated"))
    return pd.DataFrame(out, columns=["search", "cg", "t_particle_step", "source"]).sort_values(["search", "cg"])


class CacheStudy:
    """cache_study.csv (experiments/cache_study.py: valgrind's simulated last level, per particle-step) beside
    the measured cost per particle-step (measured_cost)."""

    JUMP = 2.0      # LL misses per particle-step at least this many times the previous CG's: the set left the cache

    def __init__(self, path: Path, serial: Path, strong: Path, emulated: Path):
        self.path, self._serial, self._strong, self._emulated = path, serial, strong, emulated

    @cached_property
    def rows(self) -> pd.DataFrame:
        """Every row of cache_study.csv; FileNotFoundError when it does not exist (make cache-study)."""
        if not self.path.exists():
            raise FileNotFoundError(f"{self.path} does not exist (make cache-study)")
        return pd.read_csv(self.path)

    @cached_property
    def cost(self) -> pd.DataFrame:
        """The measured seconds per particle-step against CG of the study's shape and resolver (measured_cost
        over the serial, strong and emulated CSVs that exist)."""
        read = lambda p: pd.read_csv(p) if p.exists() else None
        r = self.rows
        return measured_cost(r["shape"].iloc[0], r["resolver"].iloc[0], read(self._serial), read(self._strong),
                             read(self._emulated))

    def provenance(self) -> str:
        """Where and at what commit the rows were measured (report.tables.provenance; every row counted)."""
        return provenance(self.rows.assign(status="ok"))

    def shape(self) -> str:
        """The shape the study ran (its first row's)."""
        return str(self.rows["shape"].iloc[0])

    def cgs(self) -> tuple[int, int]:
        """(least, most) CG of the rows."""
        return int(self.rows["cg"].min()), int(self.rows["cg"].max())

    def ll_mb(self, cache: str) -> float:
        """The last-level cache size (ll_bytes) of setting `cache` (here or paper), MB (2^20 bytes)."""
        return float(self.rows[self.rows["cache"] == cache]["ll_bytes"].iloc[0]) / 2 ** 20

    def misses(self, search: str, cache: str, column: str = "ll_misses_per_particle_step") -> pd.Series:
        """`column` (default LL misses per particle-step) of one search and cache setting, by CG ascending."""
        r = self.rows[(self.rows["search"] == search) & (self.rows["cache"] == cache)]
        return r.set_index("cg")[column].sort_index()

    def value(self, search: str, cache: str, cg: int, column: str = "ll_misses_per_particle_step") -> float:
        """`column` of one search and cache setting at one CG (misses)."""
        return float(self.misses(search, cache, column)[cg])

    def rises(self, search: str, cache: str) -> pd.Series:
        """LL misses per particle-step at each CG over the previous CG's."""
        m = self.misses(search, cache)
        return pd.Series(m.values[1:] / m.values[:-1], index=m.index[1:], dtype=float)

    def jump(self, search: str, cache: str) -> float:
        """The CG of the largest rise of LL misses per particle-step over the previous CG's, if it is at least
        JUMP-fold (nan: none is)."""
        r = self.rises(search, cache)
        return float(r.idxmax()) if len(r) and r.max() >= self.JUMP else float("nan")

    def per_instruction(self, search: str) -> pd.Series:
        """Measured seconds per simulated instruction (this machine's LL setting) at the CGs both have: a cost
        per particle that grows with the work alone stays flat."""
        ir = self.misses(search, "here", "Ir_per_particle_step")
        c = self.cost[self.cost["search"] == search].set_index("cg")["t_particle_step"]
        common = sorted(set(ir.index) & set(c.index))
        return pd.Series([c[k] / ir[k] for k in common], index=common, dtype=float)

    def bend(self, search: str) -> float:
        """The first CG whose measured time per instruction exceeds the previous CG's by more than LEVEL (nan: none)."""
        t = self.per_instruction(search)
        up = [cg for prev, cg in zip(t.index[:-1], t.index[1:]) if t[cg] > (1 + LEVEL) * t[prev]]
        return float(up[0]) if up else float("nan")

    def per_instruction_span(self, search: str) -> tuple[float, float]:
        """(least, most) of the time per instruction over its value at the smallest CG."""
        t = self.per_instruction(search)
        return float((t / t.iloc[0]).min()), float((t / t.iloc[0]).max())

    def words(self, search: str) -> str:
        """Where the misses jump (both LL settings) and whether the measured cost bends there, in words."""
        b, lo, hi = self.bend(search), *self.cgs()
        cg = lambda v: "no CG" if v != v else f"CG {v:,.0f}"
        parts = []
        for cache in ("here", "paper"):
            j = self.jump(search, cache)
            where = (f"no CG (no rise of {self.JUMP:g}×)" if j != j
                     else f"CG {j:,.0f} ({self.rises(search, cache)[j]:.1f}× the previous CG's)")
            parts.append(f"{where} with {'this machine' if cache == 'here' else 'the paper'}'s "
                         f"{self.ll_mb(cache):.3g} MB")
        top = self.misses(search, "here").index.max()
        text = (f"LL misses per particle-step rise most at {parts[0]} and at {parts[1]} (CG {lo:,}–{top:,}); "
                f"the measured time per instruction rises by more than {LEVEL:.0%} over one CG step at {cg(b)}")
        jh = self.jump(search, "here")
        if b != b:
            return text + (": the misses cost no time this machine resolves" if jh == jh else "")
        return text + (": the bend sits where this machine's misses jump" if b == jh
                       else ": the bend does not sit where this machine's misses jump")

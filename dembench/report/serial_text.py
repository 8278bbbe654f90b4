"""The serial study's words (Tables 1-5, paper_serial.csv and its kin: the Verlet sweep, the bed protocols, the
paper code's beds): medians by shape, search, resolver and CG beside the paper's values, the resolvers' cost per
pair, the peer's profile, the brute/cells crossover."""
from __future__ import annotations

import re
from functools import cached_property
from pathlib import Path

import numpy as np
import pandas as pd

from .. import paper, paper_code
from . import words
from .csv_text import Csv
from .formats import span
from .tables import split_by_machine, medians


class Serial(Csv):
    """A serial sweep's (paper_serial.csv, verlet_sweep.csv) medians per (shape, resolver, search, cg)
    (report.tables.medians)."""

    @cached_property
    def med(self) -> dict:
        """The one-rank medians per point (report.tables.medians), by (shape, resolver, search, cg)."""
        return {(r.shape, r.resolver, r.search, int(r.cg)): r for r in medians(self.rows).itertuples()}

    def v(self, shape, resolver, search, cg, col="t_step") -> float:
        """The median of `col` (s, or nsf as a fraction) at one point."""
        try:
            return float(getattr(self.med[(shape, resolver, search, int(cg))], col))
        except KeyError:
            raise KeyError(f"{self.path.name}: no point {shape}, {resolver}, {search}, CG {cg}") from None

    def ms(self, shape, resolver, search, cg, col="t_step") -> float:
        """The median of `col` at one point, in ms (v's value x 1e3)."""
        return 1e3 * self.v(shape, resolver, search, cg, col)

    def nsf(self, shape, resolver, search, cg) -> float:
        """NSF in %."""
        return 100.0 * self.v(shape, resolver, search, cg, "nsf")

    def ratio(self, shape, resolver, cg, col="t_step", a="brute", b="cells") -> float:
        """Search a's over search b's median `col` at one CG."""
        return self.v(shape, resolver, a, cg, col) / self.v(shape, resolver, b, cg, col)

    def over(self, shape, resolver, cg, col="t_resolution", search="cells", other=("sphere", "analytic")) -> float:
        """One shape's median `col` over another's at one CG (the same search)."""
        return self.v(shape, resolver, search, cg, col) / self.v(*other, search, cg, col)

    def over_interval(self, shape, resolver, cg, col="t_resolution", search="cells",
                      other=("sphere", "analytic")) -> str:
        """"[lo, hi]": the bootstrap 95% interval of `over` (report/intervals.py), 3 significant digits."""
        from .intervals import ratio_interval

        rows = self.rows[self.rows["ranks"] == 1] if "ranks" in self.rows.columns else self.rows
        pick = lambda sh, res: rows[(rows["shape"] == sh) & (rows["resolver"] == res) & (rows["search"] == search)
                                    & (rows["cg"] == cg)]
        _, lo, hi = ratio_interval(pick(shape, resolver), pick(*other), col)
        return f"[{lo:.3g}, {hi:.3g}]"

    def share(self, shape, resolver, search, cg, col="t_resolution") -> float:
        """A phase's share of the step (a fraction) at one point."""
        return self.v(shape, resolver, search, cg, col) / self.v(shape, resolver, search, cg)

    def slope(self, shape, resolver, search, col="t_neighbor") -> float:
        """The least-squares slope of log(col) against log(CG) over the CGs measured."""
        c = self.cgs(shape, resolver, search)
        return float(np.polyfit(np.log(c), np.log([self.v(shape, resolver, search, k, col) for k in c]), 1)[0])

    def spread_span(self) -> tuple[float, float]:
        """(min, max) over points of the whole step's spread over repeats, in %."""
        return span(100.0 * r.spread for r in self.med.values())

    def bed_span(self, col: str, shape: str | None = None) -> tuple[float, float]:
        """(min, max) of a bed column (bed_packing_fraction, bed_coordination, or pairs_per_particle: candidate
        pairs per particle) over the rows (of one shape)."""
        r = self.rows if shape is None else self.rows[self.rows["shape"] == shape]
        v = r["pairs"] / r["n"] if col == "pairs_per_particle" else r[col]
        return span(v)

    def only(self, **match) -> "Serial":
        """The same file's rows whose columns equal `match` (one bed seed, one protocol), as a Serial."""
        one = Serial(self.path)
        one.rows = self._matching(self.rows, match)
        return one

    def bed(self, shape: str, cg: int, col: str) -> float:
        """The median over a shape's rows at one CG of a bed column, or of "pairs" per body."""
        rows = self.where(shape=shape, cg=cg)
        return float((rows["pairs"] / rows["n"]).median() if col == "pairs" else rows[col].median())

    def per_pair(self, shape: str, resolver: str, cg: int, count: str = "pairs", search: str = "cells") -> float:
        """Resolution time per candidate pair (count "pairs") or per contact ("contacts"), s."""
        return self.v(shape, resolver, search, cg, "t_resolution") / self.v(shape, resolver, search, cg, count)

    def seed_spread(self, col: str = "bed_packing_fraction") -> float:
        """The largest difference of a bed column (packing fraction, coordination) between the bed seeds of
        one shape and CG; 0 where every point has one seed."""
        if "seed" not in self.rows.columns:
            return 0.0
        beds = self.rows.groupby(["shape", "cg", "seed"])[col].first()
        return float((beds.groupby(["shape", "cg"]).max() - beds.groupby(["shape", "cg"]).min()).max())

    def cgs(self, shape, resolver, search) -> list[int]:
        """The CGs measured for (shape, resolver, search), ascending."""
        return sorted(c for (s, r, se, c) in self.med if (s, r, se) == (shape, resolver, search))

    def nsf_span(self, shape, resolver, search) -> tuple[float, float]:
        """(min, max) NSF in % over CG."""
        return span(self.nsf(shape, resolver, search, c) for c in self.cgs(shape, resolver, search))

    def interval(self, shape, resolver, cg, col="t_step", a="brute", b="cells") -> tuple[float, float, float]:
        """(ratio, lo, hi): search a's over search b's median `col` at one CG and its bootstrap 95% interval
        (report/intervals.py)."""
        from .intervals import ratio_interval

        r = self.rows[(self.rows["shape"] == shape) & (self.rows["resolver"] == resolver) & (self.rows["cg"] == cg)]
        if "ranks" in r.columns:
            r = r[r["ranks"] == 1]
        return ratio_interval(r[r["search"] == a], r[r["search"] == b], col)

    def verdicts(self, cg, groups=(("sphere", "analytic"), ("ellipsoid", "yan2010"), ("ellipsoid", "support"),
                                   ("poly-ellipsoid", "yan2010"), ("poly-ellipsoid", "support"))) -> str:
        """Which (shape, resolver) groups have brute faster, level with, or slower than cells at `cg`, by
        whether the bootstrap interval of brute / cells excludes 1, in words."""
        from .intervals import verdict

        sides = {"below": [], "level": [], "above": []}
        for shape, resolver in groups:
            if self.has(shape, resolver, "brute", cg) and self.has(shape, resolver, "cells", cg):
                r, lo, hi = self.interval(shape, resolver, cg)
                sides[verdict(lo, hi)].append(f"{shape} {resolver} {r:.3f} [{lo:.3f}, {hi:.3f}]")
        words = {"below": "brute faster", "level": "level (the interval holds 1)", "above": "brute slower"}
        return "; ".join(f"{words[k]}: {', '.join(v)}" for k, v in sides.items() if v)

    def side(self, shape, resolver, cg) -> str:
        """'below', 'level' or 'above': brute / cells at `cg` by its bootstrap interval (intervals.verdict)."""
        from .intervals import verdict

        _, lo, hi = self.interval(shape, resolver, cg)
        return verdict(lo, hi)

    def named(self, groups, cg, side: str) -> str:
        """The groups (shape, resolver) whose brute / cells at `cg` lies on `side`, in words ('none' if none)."""
        return ", ".join(f"{s} {r}" for s, r in groups if self.side(s, r, cg) == side) or "none"

    def has(self, shape, resolver, search, cg) -> bool:
        """Whether the point (shape, resolver, search, cg) was measured."""
        return (shape, resolver, search, int(cg)) in self.med

    @cached_property
    def elsewhere(self) -> set:
        """The points measured on another machine than most (report.tables: marked †)."""
        return split_by_machine(self.rows)[1]

    def dag(self, shape, resolver, cg, searches=("brute", "cells")) -> str:
        """" †" when a point of (shape, resolver, cg) was measured on another machine than most, else ""."""
        return " †" if any((shape, resolver, se, int(cg)) in self.elsewhere for se in searches) else ""

    def missing(self, why: str) -> str:
        """A sentence naming the spec's points (paper.SHAPES x paper.CG x paper's and fast resolvers, brute and
        cells) not measured, and `why`, or "" when all are."""
        from ..shapes.registry import NAMES as KIND_NAMES
        from ..shapes.resolvers import default_resolver

        kinds = {name: kind for kind, name in KIND_NAMES.items()}
        gaps = []
        for shape in paper.SHAPES:
            for resolver in dict.fromkeys((paper.PAPER_RESOLVER[shape], default_resolver((kinds[shape],)))):
                cgs = [c for c in paper.CG if not (self.has(shape, resolver, "brute", c) and self.has(shape, resolver, "cells", c))]
                if cgs:
                    gaps.append(f"{shape} {resolver} at CG {', '.join(f'{c:,}' for c in cgs)}")
        if not gaps:
            return ""
        return f"Not measured yet ({why}): " + "; ".join(gaps) + "."

    def ratio_table(self) -> str:
        """Table 2's brute / cells rows, the ratio's bootstrap 95% interval in square brackets, the paper's in
        round ones beside its own methods' rows, as Markdown ("–": not measured; †: measured on another machine
        than most)."""
        cgs = paper.CG
        lines = ["| shape, resolver | " + " | ".join(f"CG {c:,}" for c in cgs) + " |",
                 "|---|" + "---:|" * len(cgs)]
        for shape, resolver in (("sphere", "analytic"), ("ellipsoid", "yan2010"), ("ellipsoid", "support"),
                                ("poly-ellipsoid", "yan2010"), ("poly-ellipsoid", "support")):
            own = paper.PAPER_RESOLVER[shape] == resolver
            label = f"{shape}, {resolver}" + (" (the paper's)" if own and shape != "sphere" else "")
            cells = []
            for c in cgs:
                if not (self.has(shape, resolver, "brute", c) and self.has(shape, resolver, "cells", c)):
                    cells.append("–")
                    continue
                r, lo, hi = self.interval(shape, resolver, c)
                digits = 3 if r < 10 else 2
                ours = f"{r:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]"
                theirs = paper_ratio(2, shape, c) if own else None
                cells.append(ours + (f" ({theirs:.3f})" if theirs is not None else "") + self.dag(shape, resolver, c))
            lines.append(f"| {label} | " + " | ".join(cells) + " |")
        return "\n".join(lines)


class ResolverCost(Csv):
    """resolver_cost.csv: µs per candidate pair by shape, resolver, CG and start."""

    def us(self, shape, resolver, cg, start=None) -> float:
        """µs per candidate pair (us_per_pair) at one shape, resolver, CG (and start, when given): the median
        where several rows match."""
        match = dict(shape=shape, resolver=resolver, cg=cg, **({"start": start} if start else {}))
        return float(self.one("us_per_pair", **match))

    def ratio_runs(self, a: tuple, b: tuple, cg: int) -> tuple[float, float]:
        """(min, max) over the file's runs (column `run`) of µs per pair of a = (shape, resolver[, start]) over
        b's."""
        runs = sorted(set(self.rows["run"])) if "run" in self.rows.columns else [None]

        def us(g, extra):
            match = dict(shape=g[0], resolver=g[1], cg=cg, **({"start": g[2]} if len(g) > 2 else {}), **extra)
            return float(self.one("us_per_pair", **match))

        return span(us(a, {} if r is None else {"run": r}) / us(b, {} if r is None else {"run": r}) for r in runs)

    def per_particle(self, col, shape, resolver, cg) -> float:
        """Candidate pairs or contacts (col) per particle of the bed it was measured on."""
        r = self.where(shape=shape, resolver=resolver, cg=cg).iloc[0]
        return float(r[col]) / float(r["cg"])


def _shape(rows: pd.DataFrame, prefix: str) -> pd.DataFrame:
    """The rows whose `shape` starts with prefix ("disk" for "disk 1:1:0.1")."""
    return rows[rows["shape"].astype(str).str.startswith(prefix)]


class Profile:
    """A cProfile listing (results/peer_liggghts_*_profile.txt): a function's share of the profiled time."""

    def __init__(self, path: Path):
        self.path = path

    @cached_property
    def text(self) -> str:
        """The listing's text."""
        return self.path.read_text()

    def share(self, function: str) -> float:
        """The fraction of the profiled seconds spent in `function` itself (its tottime)."""
        total = float(re.search(r"function calls in ([0-9.]+) seconds", self.text).group(1))
        for line in self.text.splitlines():
            if line.rstrip().endswith(f"({function})"):
                return float(line.split()[1]) / total
        raise KeyError(f"{self.path.name}: no function {function}")


def protocol_table(study: Serial, shape: str = "ellipsoid") -> str:
    """The same serial points on beds of protocol 1 (ours) and protocol 2 (the paper code's deposition), seed
    1, measured interleaved in one sweep (paper_protocol.csv), at the CGs both have, as Markdown: the beds
    (packing, coordination, candidate pairs per body), the step (cells) and its resolution per candidate
    pair and per contact with each resolver, and brute / cells with the paper's method with its interval (a
    bootstrap 95% one with 5 rows a side or more, else the min-max envelope, marked "range")."""
    from .intervals import interval_kind

    ours, theirs = study.only(protocol=1), study.only(protocol=2)
    cgs = sorted({c for (s, r, se, c) in theirs.med if s == shape} & {c for (s, r, se, c) in ours.med if s == shape})
    resolvers = [r for r in ("yan2010", "support") if any((shape, r, "cells", c) in theirs.med for c in cgs)]
    head = "| | protocol | " + " | ".join(f"CG {c:,}" for c in cgs) + " |"
    lines = [head, "|---|---|" + "---:|" * len(cgs)]

    for label, col, fmt in (("packing fraction", "bed_packing_fraction", ".3f"),
                            ("coordination", "bed_coordination", ".2f"),
                            ("candidate pairs per body", "pairs", ".2f")):
        for k, serial in ((1, ours), (2, theirs)):
            lines.append(f"| {label} | {k} | " + " | ".join(format(serial.bed(shape, c, col), fmt) for c in cgs) + " |")
    for resolver in resolvers:
        for label, col, scale, fmt in (("ms per step, cells", "t_step", 1e3, ".3g"),
                                       ("µs per candidate pair", "pairs", 1e6, ".3g"),
                                       ("µs per contact", "contacts", 1e6, ".3g")):
            for k, serial in ((1, ours), (2, theirs)):
                cells = []
                for c in cgs:
                    v = serial.v(shape, resolver, "cells", c) if col == "t_step" else serial.per_pair(shape, resolver, c, col)
                    cells.append(format(scale * v, fmt))
                lines.append(f"| {resolver}: {label} | {k} | " + " | ".join(cells) + " |")
    for k, serial in ((1, ours), (2, theirs)):
        cells = []
        for c in cgs:
            r, lo, hi = serial.interval(shape, "yan2010", c)
            rows = serial.where(shape=shape, resolver="yan2010", cg=c)
            kind = interval_kind(rows[rows["search"] == "brute"], rows[rows["search"] == "cells"])
            cells.append(f"{r:.3f} [{lo:.3f}, {hi:.3f}]" + (" range" if kind == "range" else ""))
        lines.append(f"| yan2010: brute / cells | {k} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def paper_code_table(ours: Serial, theirs: Serial) -> str:
    """Ellipsoids on our settled beds (paper_serial.csv, protocol 1, every seed) beside the same points on the
    paper code's own four beds (paper_code_beds.csv, protocol 3), with the paper's printed values and
    ParaEllip3d's own step on those beds (paper_code.SETTLED_BEDS_SECONDS, measured in another sitting): as
    Markdown, CG 150-5,000, the paper's method (yan2010)."""
    cgs = [c for c in paper.CG_345 if ("ellipsoid", "yan2010", "cells", c) in theirs.med]
    lines = ["| | beds | " + " | ".join(f"CG {c:,}" for c in cgs) + " |", "|---|---|" + "---:|" * len(cgs)]
    beds = (("ours (protocol 1)", ours), ("the paper code's (protocol 3)", theirs))
    for label, serial in beds:
        lines.append(f"| candidate pairs per body | {label} | " + " | ".join(
            f"{serial.bed('ellipsoid', c, 'pairs'):.2f}" for c in cgs) + " |")
    for search in ("brute", "cells"):
        for label, serial in beds:
            lines.append(f"| NSF %, {search} | {label} | " + " | ".join(
                f"{serial.nsf('ellipsoid', 'yan2010', search, c):.2f}" for c in cgs) + " |")
        lines.append(f"| NSF %, {search} | the paper's (Table 1) | " + " | ".join(
            f"{paper_nsf('ellipsoid', search, c):.1f}" for c in cgs) + " |")
    for search in ("brute", "cells"):
        for label, serial in beds:
            lines.append(f"| ms per step, {search} | {label} | " + " | ".join(
                f"{serial.ms('ellipsoid', 'yan2010', search, c):.3g}" for c in cgs) + " |")
    lines.append("| ms per step, ParaEllip3d O(n²) | the paper code's, its own code | " + " | ".join(
        f"{1e3 * paper_code.SETTLED_BEDS_SECONDS[c]:.3g}" for c in cgs) + " |")
    for label, serial in beds:
        cells = []
        for c in cgs:
            r, lo, hi = serial.interval("ellipsoid", "yan2010", c)
            cells.append(f"{r:.3f} [{lo:.3f}, {hi:.3f}]")
        lines.append(f"| brute / cells | {label} | " + " | ".join(cells) + " |")
    lines.append("| brute / cells | the paper's (Table 2, as printed) | " + " | ".join(
        f"{paper_ratio(2, 'ellipsoid', c):.3f}" for c in cgs) + " |")
    lines.append("| dembench brute / ParaEllip3d, same beds | the paper code's | " + " | ".join(
        f"{theirs.v('ellipsoid', 'yan2010', 'brute', c) / paper_code.SETTLED_BEDS_SECONDS[c]:.2f}" for c in cgs) + " |")
    return "\n".join(lines)


def paper_value(k: int, shape: str, search: str, cg: int, col: str | None = None) -> float | None:
    """The paper's Table k value (s per step; NSF as a fraction), None where it has none."""
    from .tables import VALUE

    t = paper.table(k)
    hit = t[(t["shape"] == shape) & (t["search"] == search) & (t["cg"] == cg)]
    return None if hit.empty else float(hit[col or VALUE[k]].iloc[0])


def paper_ms(k: int, shape: str, search: str, cg: int) -> float:
    """The paper's Table k step time at one point, in ms (paper_value x 1e3)."""
    return 1e3 * paper_value(k, shape, search, cg)


def paper_nsf(shape: str, search: str, cg: int) -> float:
    """The paper's Table 1 NSF at one point, in %."""
    return 100.0 * paper_value(1, shape, search, cg)


def paper_ratio(k: int, shape: str, cg: int) -> float | None:
    """Brute / cells as the paper prints it (Table 2); None where it prints none (derived_paper_ratio)."""
    return paper.printed_ratio(k, shape, cg)


def derived_paper_ratio(k: int, shape: str, cg: int) -> float | None:
    """Brute / cells computed from the paper's printed times of Table k (a ratio it does not print: say
    "derived" beside it)."""
    b, c = paper_value(k, shape, "brute", cg), paper_value(k, shape, "cells", cg)
    return b / c if b is not None and c else None


def search_crossover(bench: Csv, input: str = "bed", fast: str = "cells", slow: str = "brute") -> int:
    """The smallest n of search_bench.csv from which `fast` is faster per call than `slow` at every larger n."""
    t = bench.where(input=input).pivot_table(index="n", columns="method", values="seconds_per_call")
    t = t[[fast, slow]].dropna()
    wins = (t[fast] < t[slow]).to_numpy()
    k = len(wins)
    while k > 0 and wins[k - 1]:
        k -= 1
    if k == len(wins):
        raise ValueError(f"{fast} never beats {slow} on {input}")
    return int(t.index[k])

"""results/RESULTS.md rendered from its template, results/RESULTS.in.md, and the result CSVs beside it: no
number of the text is typed. `python -m dembench.report.results_text` (make results) writes it;
`--check` exits 1 naming the first line that differs (the test suite runs it on the committed results).

Template syntax: `{{ expr }}` or `{{ expr | spec }}` anywhere in the text, expr a Python expression over
the names of `namespace()` (the CSVs' accessors below; it may run over several lines), spec a format spec
applied to its value (a pair (lo, hi) is written "lo–hi" with the spec applied to each). `{{{{` writes a
literal `{{`.
"""
from __future__ import annotations

import argparse
import re
import sys
import tomllib
from functools import cached_property
from pathlib import Path

import numpy as np
import pandas as pd

from .. import paper, paper_code
from . import words
from .drift import Drift
from .findings import findings_table
from .intervals import paired_ratio_interval
from ..io.atomic import atomic_write_text
from ..io.store import ok_rows
from ..paths import CHECKOUT, REFERENCE, reference_studies
from .tables import split_by_machine, medians, model_table6

TEMPLATE, OUTPUT = "RESULTS.in.md", "RESULTS.md"
PLACEHOLDER = re.compile(r"\{\{(.+?)\}\}", re.S)
FORMAT_SPEC = re.compile(r"^\s*(?:.?[<>=^])?[+\- ]?#?0?\d*[,_]?(?:\.\d+)?[bcdeEfFgGnosxX%]?\s*$")
LITERAL = "\x00"                          # stands for an escaped "{{" while the placeholders are filled
EN_DASH = "–"


class TemplateError(ValueError):
    """A placeholder that does not evaluate: its line in the template and why."""


def span(values) -> tuple[float, float]:
    """(min, max) of values, NaNs left out."""
    v = np.asarray([x for x in values if x is not None], float)
    v = v[~np.isnan(v)]
    if v.size == 0:
        raise ValueError("span of no values")
    return float(v.min()), float(v.max())


def commits(rows: pd.DataFrame) -> str:
    """The commits rows were measured at, in words ('abc1234+' is uncommitted changes on top of abc1234)."""
    found = sorted(set(rows["git"].astype(str)))
    dirty = [c for c in found if c.endswith("+")]
    return ", ".join(found) + (f" ({', '.join(dirty)}: uncommitted changes on top of that commit)" if dirty else "")


def sig(x: float, digits: int = 3) -> str:
    """x to `digits` significant digits, trailing zeros kept (5.80, 0.0450, 297; 1,234 from 10**digits)."""
    x = float(x)
    if abs(float(f"{x:.{digits}g}")) >= 10 ** digits:    # rounded first: 999.7 is 1,000, not 1.00e+03
        return f"{x:,.0f}"
    return f"{x:#.{digits}g}".rstrip(".")


def sci(x: float, digits: int = 2, sign: bool = False, exp: bool = False) -> str:
    """x as the text writes measured errors: fixed from 0.01 to 100 (0.20, 5.2), else (or always, with
    `exp`) 5.5e-9 or 1.9e9; with `sign`, a leading + or −."""
    x = float(f"{float(x):.{digits}g}")                   # rounded first: 99.99 -> 100, then the branch
    a = abs(x)
    if a == 0 or (0.01 <= a < 100 and not exp):
        body = f"{a:#.{digits}g}".rstrip(".")
    else:
        mantissa, exponent = f"{a:.{digits - 1}e}".split("e")
        body = f"{mantissa}e{int(exponent)}"
    return ("−" if x < 0 else "+" if sign else "") + body


def sci_span(values, digits: int = 2, exp: bool = False) -> str:
    """(min, max) of values written with sci(), 'lo–hi' (one value when they are equal)."""
    lo, hi = (sci(v, digits, exp=exp) for v in span(values))
    return lo if lo == hi else f"{lo}{EN_DASH}{hi}"


def signed(x: float, spec: str = ".1f") -> str:
    """x formatted with spec and always signed, + or − (−19, +0.8)."""
    return ("−" if x < 0 else "+") + format(abs(float(x)), spec)


def pct(x: float, digits: int = 1, sign: bool = False) -> str:
    """A fraction x as a percentage with `digits` decimals (0.153 -> 15.3%); with `sign`, a leading + or −."""
    x = 100.0 * float(x)
    return ("−" if x < 0 else "+" if sign else "") + f"{abs(x):.{digits}f}%"


REASON = {"step": r"at step (\d+)",
          "energy": r"([0-9.e+-]+) of the run's energy scale",
          "overlap": r"overlap ([0-9.e+-]+) of the smaller radius"}


def from_reason(reason: str, field: str) -> float:
    """A number a guard wrote in a stopped run's reason: the step it stopped at ("step"), the energy grown as
    a fraction of the run's energy scale ("energy"), or the overlap over the smaller radius ("overlap")."""
    m = re.search(REASON[field], str(reason))
    if not m:
        raise ValueError(f"no {field} in the reason {reason!r}")
    return float(m.group(1))


class Csv:
    """The ok rows of one result CSV, read when first used."""

    def __init__(self, path: Path):
        self.path = path

    @cached_property
    def rows(self) -> pd.DataFrame:
        """The file's ok rows (io.store.ok_rows); FileNotFoundError when it does not exist."""
        if not self.path.exists():
            raise FileNotFoundError(f"{self.path} does not exist")
        return ok_rows(pd.read_csv(self.path))

    def _matching(self, rows: pd.DataFrame, match: dict) -> pd.DataFrame:
        # one mask over the matched columns, then one take: the text asks ~1,000 of these of wide frames
        mask = np.ones(len(rows), dtype=bool)
        for k, v in match.items():
            mask &= (rows[k] == v).to_numpy()
        if not mask.any():
            raise KeyError(f"{self.path.name}: no rows with {match}")
        return rows[mask]

    def provenance(self) -> str:
        """Where the rows were measured (report.tables.provenance)."""
        from .tables import provenance

        return provenance(self.rows)

    def where(self, **match) -> pd.DataFrame:
        """The ok rows whose columns equal `match` (column=value), at least one."""
        return self._matching(self.rows, match)

    def one(self, column: str, **match):
        """The value of `column` in the one row matching (the median when several match)."""
        v = self.where(**match)[column]
        return v.iloc[0] if len(v) == 1 else float(v.median())

    @cached_property
    def every(self) -> pd.DataFrame:
        """Every row, whatever its status (the runs a guard stopped included)."""
        return pd.read_csv(self.path)

    def where_any(self, **match) -> pd.DataFrame:
        """The rows of any status whose columns equal `match`, at least one."""
        return self._matching(self.every, match)

    def row(self, **match) -> pd.Series:
        """The first row of any status matching (the one row of a point measured once)."""
        return self.where_any(**match).iloc[0]

    def reason(self, field: str, **match) -> float:
        """A number from the reason of the one stopped row matching (from_reason's fields)."""
        return from_reason(self.where_any(**match)["reason"].iloc[0], field)

    def span(self, column: str, **match) -> tuple[float, float]:
        """(min, max) of `column` over the ok rows matching."""
        return span(self.where(**match)[column])

    def ratio_of(self, col: str, a: dict, b: dict) -> tuple[float, float, float]:
        """(ratio, lo, hi): `col`'s median over the rows matching `a` over the rows matching `b`, and the 95%
        interval of that ratio (report/intervals.ratio_interval)."""
        from .intervals import ratio_interval

        return ratio_interval(self.where(**a), self.where(**b), col)

    def compare(self, col: str, a: dict, b: dict, above: str = "above", below: str = "below",
                level: str = "not told apart from") -> str:
        """The word for `col`'s median over the rows matching `a` against the rows matching `b` (docs/words.md):
        `above` when the 95% interval of their ratio (report/intervals.ratio_interval) excludes 1 from above,
        `below` from below, else `level`."""
        _, lo, hi = self.ratio_of(col, a, b)
        s = words.side(lo, hi)
        return above if s == "above" else below if s == "below" else level

    def all_say(self, col: str, pairs, want: str) -> str:
        """For comparisons (a, b) of `col` (compare's): "every" when each one's interval says `want` ("above" or
        "below"), "not every" when one says the other side, else "unresolved"."""
        said = [self.compare(col, a, b) for a, b in pairs]
        return ("every" if all(w == want for w in said) else
                "not every" if any(w in ("above", "below") and w != want for w in said) else "unresolved")

    @property
    def commits(self) -> str:
        """The commits the ok rows were measured at, in words (commits)."""
        return commits(self.rows)

    @property
    def machines(self) -> str:
        """The machines the ok rows were measured on, in words: host and CPU of each (host, cpu) pair."""
        m = self.rows[["host", "cpu"]].drop_duplicates()
        return "; ".join(f"host `{h}`, {c}" for h, c in m.itertuples(index=False))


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
        from ..particles import KIND_NAMES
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


class PeerLiggghts(Csv):
    """peer_liggghts.csv: µs per particle-step (us_per_pstep, and each phase's t_*) of LIGGGHTS and of
    dembench's verlet and cells on the peer sphere scene, by N, over alternating repeats."""

    CODES = {"LIGGGHTS": "LIGGGHTS LIGGGHTS-PUBLIC 3.8.0", "verlet": "dembench verlet", "cells": "dembench cells"}

    def us(self, code: str, N: int, col: str = "us_per_pstep", stat: str = "median") -> float:
        """The median (or min) over repeats of `col` (µs per particle-step) of one code at N."""
        v = self.where(code=self.CODES[code], N=N)[col]
        return float(v.min() if stat == "min" else v.median())

    def table(self) -> str:
        """The peer table as Markdown: µs per particle-step min / median, contacts per particle, builds."""
        lines = ["| N | code | µs per particle-step, min / median | contacts per particle (2C/N) | neighbor builds |",
                 "|---:|---|---:|---:|---:|"]
        labels = {"LIGGGHTS": self.CODES["LIGGGHTS"].removeprefix("LIGGGHTS "), "verlet": "dembench `verlet`",
                  "cells": "dembench `cells`"}
        for N in sorted(self.rows["N"].unique()):
            for code, label in labels.items():
                r = self.where(code=self.CODES[code], N=N)
                med = f"{self.us(code, N):.4f}"
                lines.append(f"| {N:,} | {label} | {self.us(code, N, stat='min'):.4f} / {med}"
                             + f" | {r['contacts_per_particle'].median():.3f} | {int(r['neighbor_builds'].median()):,} |")
        return "\n".join(lines)


class SearchBench(Csv):
    """search_bench.csv: one neighbor-search call per row by input (bed, cloud), n and method; ns per
    particle, seconds per call, peak resident growth (MB)."""

    def value(self, n: int, method: str, input: str = "bed", col: str = "ns_per_particle") -> float:
        """`col` (default ns per particle) of one method at n on one input (the median where several rows
        match)."""
        return float(self.one(col, input=input, n=n, method=method))

    def ratios(self, a: str, b: str, n_min: int = 0, inputs=("bed", "cloud")) -> list[float]:
        """Method a's ns per particle over b's at every n >= n_min of the inputs where both ran."""
        out = []
        for i in inputs:
            t = self.where(input=i).pivot_table(index="n", columns="method", values="ns_per_particle")
            t = t[t.index >= n_min][[a, b]].dropna()
            out += list(t[a] / t[b])
        return out

    def values(self, method: str, col: str = "ns_per_particle", n_min: int = 0, n_max: float = np.inf,
               inputs=("bed", "cloud")) -> list[float]:
        """Every row's `col` of one method at n_min <= n <= n_max on the inputs."""
        r = self.where(method=method)
        r = r[r["input"].isin(inputs) & (r["n"] >= n_min) & (r["n"] <= n_max)]
        return list(r[col])

    def over(self, n: int, a: str, b: str, input: str = "bed") -> float:
        """Method a's ns per particle over b's at one n."""
        return self.value(n, a, input) / self.value(n, b, input)

    def pairs_per_particle(self, n_min: int = 0, input: str = "bed") -> list[float]:
        """Candidate pairs per particle of the inputs from n_min up."""
        r = self.where(input=input, method="cells")
        r = r[r["n"] >= n_min]
        return list(r["pairs"] / r["n"])

    def peak(self, method: str, n: int = 1_000_000) -> str:
        """Peak resident growth of one call at n, 'bed / cloud' in MB."""
        return " / ".join(f"{self.value(n, method, i, 'peak_mb'):.0f}" for i in ("bed", "cloud"))

    def auto_worst(self) -> dict:
        """auto's worst point against the best of brute, cells and tree: ratio, input, n, auto and best ns."""
        worst = None
        for i in ("bed", "cloud"):
            t = self.where(input=i).pivot_table(index="n", columns="method", values="ns_per_particle")
            best = t[["brute", "cells", "tree"]].min(axis=1)
            r = t["auto"] / best
            n = r.idxmax()
            if worst is None or r[n] > worst["ratio"]:
                worst = dict(ratio=float(r[n]), input=i, n=int(n), auto=float(t.loc[n, "auto"]), best=float(best[n]))
        return worst

    def table(self, ns, methods, input: str = "bed") -> str:
        """ns per particle per call as Markdown, one row per n (no cell marked: one process's min of 5 repeats
        carries no interval, so no cell is called the fastest)."""
        t = self.where(input=input).pivot_table(index="n", columns="method", values="ns_per_particle")
        lines = []
        for n in ns:
            r = t.loc[n]
            cells = []
            for m in methods:
                v = r.get(m, np.nan)
                cells.append("–" if v != v else f"{v:,.0f}")
            lines.append(f"| {n:,} | " + " | ".join(cells) + " |")
        return "\n".join(lines)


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


class Representation(Csv):
    """representation.csv: each rung of the shape ladder (sphere, clump-k, ellipsoid) by part: contacts
    (errors at the settled 500-ellipsoid bed's contacts), bed (its own settled bed), heap (a column collapse)."""

    LABELS = {"sphere": "sphere (volume-equivalent)", "clump-1": "clump-1 (the inscribed sphere)",
              "ellipsoid": "ellipsoid (support)"}

    def contact(self, rep: str, col: str, lying: bool = False) -> float:
        """A contacts-part value of a rung: at the bed's poses as they lie, or pushed to a matched overlap."""
        r = self.where(part="contacts", representation=rep)
        r = r[r["overlap"].astype(str).str.startswith("as it lies" if lying else "matched")]
        return float(r[col].iloc[0])

    def bed(self, rep: str, col: str) -> float:
        """A bed-part value (column `col`) of rung `rep`."""
        return float(self.one(col, part="bed", representation=rep))

    def heap(self, rep: str, col: str = "angle_of_repose") -> float:
        """A heap-part value of rung `rep` (default its angle of repose, degrees)."""
        return float(self.one(col, part="heap", representation=rep))

    def over_ellipsoid(self, rep: str, col: str, part: str = "bed") -> float:
        """A rung's `col` over the ellipsoid's, in its bed (or heap)."""
        get = self.bed if part == "bed" else self.heap
        return get(rep, col) / get("ellipsoid", col)

    @property
    def rungs(self) -> list[str]:
        """sphere, the clumps by members, ellipsoid."""
        clumps = self.where(part="bed").sort_values("members")["representation"]
        return ["sphere"] + [c for c in clumps if c.startswith("clump")] + ["ellipsoid"]

    def table(self) -> str:
        """The ladder as Markdown, a row per rung: fill, force and torque errors at a matched overlap, packing
        fraction, coordination, deposit angle (°) and µs per step per grain."""
        lines = ["| rung | fill | force error | torque error | packing fraction | coordination | deposit angle | "
                 "µs per step per grain |", "|---|---:|---:|---:|---:|---:|---:|---:|"]

        def short(v, spec):
            return "1" if spec == "fill" and abs(v - 1) < 1e-9 else "0" if v == 0 else format(v, ".2f")

        for rep in self.rungs:
            fill = self.contact(rep, "fill")
            lines.append(f"| {self.LABELS.get(rep, rep)} | {short(fill, 'fill')} | "
                         f"{short(self.contact(rep, 'force_error_median'), '')} | "
                         f"{short(self.contact(rep, 'torque_error_median'), '')} | "
                         f"{self.bed(rep, 'packing_fraction'):.3f} | {self.bed(rep, 'coordination'):.2f} | "
                         f"{self.heap(rep):.1f}° | {1e6 * self.bed(rep, 't_step_per_grain'):.2f} |")
        return "\n".join(lines)


class ResolverAccuracy(Csv):
    """resolver_accuracy.csv: each resolver against the 50-digit reference of its own definition, per pose
    (pair, seed) and overlap (of the pair's smallest semi-axis); relative depth and force errors, missed."""

    def poses(self, resolver: str, poly: bool = False) -> pd.DataFrame:
        """The resolver's rows of the poly-ellipsoid pairs (poly) or of the others."""
        r = self.where(resolver=resolver)
        return r[r["pair"].astype(str).str.startswith("poly") == poly]

    def worst(self, resolver, col="force_error", poly=False, overlap_min=0.0, overlap=None) -> float:
        """The largest `col` over the poses at overlaps >= overlap_min (or at one overlap)."""
        r = self.poses(resolver, poly)
        r = r[r["overlap"] == overlap] if overlap is not None else r[r["overlap"] >= overlap_min]
        return float(r[col].max())

    def between(self, resolver, poly=False, overlap_min=0.0, overlap_max=1.0) -> pd.DataFrame:
        """The resolver's rows (poly or not) at overlaps in [overlap_min, overlap_max]."""
        r = self.poses(resolver, poly)
        return r[(r["overlap"] >= overlap_min) & (r["overlap"] <= overlap_max)]

    def missed(self, resolver, poly=False, overlap_min=0.0, overlap_max=1.0) -> int:
        """How many cases at overlaps in [overlap_min, overlap_max] the resolver missed."""
        return int(self.between(resolver, poly, overlap_min, overlap_max)["missed"].astype(bool).sum())

    def worst_overlap(self, resolver, col="depth_error", poly=False) -> float:
        """The overlap at which `col` is worst."""
        r = self.poses(resolver, poly)
        return float(r.loc[r[col].idxmax(), "overlap"])

    def depth_over_reference(self, resolver, poly=False, overlap_max=1.0) -> float:
        """The largest depth / reference depth of the contacts found at overlaps up to overlap_max."""
        r = self.between(resolver, poly, 0.0, overlap_max)
        r = r[~r["missed"].astype(bool)]
        return float((r["depth"] / r["depth_ref"]).max())

    def cases(self, poly: bool = False) -> int:
        """How many pose-overlap cases each resolver is tried on."""
        return int(self.poses("support", poly).shape[0])

    def pose_count(self, poly: bool = False) -> int:
        """How many poses (pair, seed) each resolver is tried on (support's rows counted)."""
        return int(self.poses("support", poly).groupby(["pair", "seed"]).ngroups)

    def cells(self, resolver, cost: "ResolverCost", poly=False) -> str:
        """One row's measured cells as Markdown: µs per pair on the settled 2,000 bed (cost), worst force error
        at overlaps >= 1e-6, worst depth error at 1e-8 (with the misses among them), missed, bed contacts."""
        shape = "poly-ellipsoid" if poly else "ellipsoid"
        c = cost.where(shape=shape, resolver=resolver, cg=2000)
        c = c[c["start"] == "warm"] if (c["start"] == "warm").any() else c

        def err(v, misses):
            return sci(v) + (f" ({misses} missed)" if misses else "")

        contacts = f"{int(c['contacts'].iloc[0]):,}"
        return " | ".join([f"{c['us_per_pair'].iloc[0]:.2f}",
                           err(self.worst(resolver, "force_error", poly, 1e-6), self.missed(resolver, poly, 1e-6)),
                           err(self.worst(resolver, "depth_error", poly, overlap=1e-8),
                               self.missed(resolver, poly, 1e-8, 1e-8)),
                           str(self.missed(resolver, poly)),
                           contacts])


class Impact(Csv):
    """impact.csv: one elastic impact per row by resolver, shape, size (1 mm, 10 µm), speed and pose; its
    relative energy change and outcome. Hertz contact without gravity is scale-free, so where a resolver's
    two sizes give the same outcome in every case they are one case seen at two scales."""

    SIZES = (1e-3, 1e-5)

    def _pairs(self, resolver: str) -> pd.DataFrame:
        key = ["shape", "speed", "pose", "seed"]
        r = self.where(resolver=resolver)
        a, b = (r[r["size"] == z].set_index(key) for z in self.SIZES)
        return a.merge(b, left_index=True, right_index=True, suffixes=("_a", "_b"))

    def scale_free(self, resolver: str) -> bool:
        """Whether every case of the resolver ends the same (outcome) at both sizes."""
        j = self._pairs(resolver)
        return bool((j["outcome_a"] == j["outcome_b"]).all())

    def scale_gap(self, resolver: str) -> float:
        """The largest |relative energy change at 1 mm − at 10 µm| over the resolver's cases run to the end."""
        j = self._pairs(resolver)
        return float((j["energy_change_a"] - j["energy_change_b"]).abs().max())

    def paired(self, resolver: str) -> int:
        """How many of the resolver's cases ran at both sizes."""
        return len(self._pairs(resolver))

    def agree(self, resolver: str) -> int:
        """How many of the resolver's cases end the same (outcome) at both sizes."""
        j = self._pairs(resolver)
        return int((j["outcome_a"] == j["outcome_b"]).sum())

    def cases(self, resolver: str, shape: str = "", **match) -> pd.DataFrame:
        """The resolver's distinct cases matching: one size where the sizes agree (scale_free), both otherwise."""
        r = _shape(self.where(resolver=resolver), shape)
        for k, v in match.items():
            r = r[r[k] == v]
        return r[r["size"] == self.SIZES[0]] if self.scale_free(resolver) else r

    def count(self, resolver: str, shape: str = "", **match) -> int:
        """How many distinct cases of the resolver match (cases)."""
        return len(self.cases(resolver, shape, **match))

    def energies(self, resolver: str, shape: str = "", **match) -> list[float]:
        """The relative energy changes of the distinct cases matching."""
        return list(self.cases(resolver, shape, **match)["energy_change"])


class TimeStep(Csv):
    """timestep.csv: one elastic gas run per row by shape (ellipsoid 1:0.8:0.6, disk 1:1:0.2), resolver and
    dt_fraction (of the critical step); relative energy change, wall s per simulated s; runs the energy guard
    stopped carry its reason."""

    def run(self, shape: str, dt: float, resolver: str = "support") -> pd.Series:
        """The first row, of any status, of one run: shape (a prefix), dt_fraction `dt` and resolver."""
        r = _shape(self.where_any(resolver=resolver, dt_fraction=dt), shape)
        return r.iloc[0]

    def err(self, shape: str, dt: float, resolver: str = "support") -> float:
        """The relative energy change of one run (run's arguments)."""
        return float(self.run(shape, dt, resolver)["relative_energy_change"])

    def grown(self, shape: str, dt: float, resolver: str = "support") -> float:
        """The energy a stopped run gained, as a fraction of its energy scale (the guard's reason)."""
        return from_reason(self.run(shape, dt, resolver)["reason"], "energy")

    def grown_span(self, shape: str, resolver: str) -> tuple[float, float]:
        """(min, max) over the resolver's runs of a shape of the energy each gained, a fraction of its energy
        scale (the guard's reason: every such run must have been stopped)."""
        r = _shape(self.where_any(resolver=resolver), shape)
        return span(from_reason(x, "energy") for x in r["reason"])

    def stopped_at(self, shape: str, dt: float, resolver: str = "support") -> int:
        """The step at which the guard stopped the run."""
        return int(from_reason(self.run(shape, dt, resolver)["reason"], "step"))


class Resting(Csv):
    """resting.csv: one body resting on another per row by resolver, shape, size (m) and offset from the
    origin (m); outcome, equilibrium overlap and rise (thrown), both over the smallest semi-axis c."""

    def v(self, resolver: str, shape: str, size: float, offset: float = 0.0, col: str = "overlap"):
        """`col` (default the overlap over c) of the first case at one resolver, shape, size (m) and offset
        (m)."""
        r = _shape(self.where(resolver=resolver, size=size, offset=offset), shape)
        return r[col].iloc[0]

    def values(self, col: str, resolver: str, **match) -> list:
        """`col` of every ok row of the resolver matching `match`."""
        return list(self.where(resolver=resolver, **match)[col])

    def describe(self, resolver: str, outcome: str, offset: float) -> str:
        """The cases with an outcome in words, by shape: '1 mm and 0.1 mm ellipsoids, 1 mm disks'."""
        r = self.where(resolver=resolver, outcome=outcome, offset=offset)
        words = []
        for shape in ("ellipsoid", "disk", "needle"):
            sizes = sorted(_shape(r, shape)["size"], reverse=True)
            if sizes:
                named = [f"{z * 1e3:g} mm" if z >= 1e-4 else f"{z * 1e6:g} µm" for z in sizes]
                words.append(" and ".join([", ".join(named[:-1]), named[-1]] if len(named) > 1 else named)
                             + f" {shape}s")
        return ", ".join(words)


# µs per particle-step (min / median) of LIGGGHTS-PUBLIC with superquadrics on the peer ellipsoid scene, by
# (N, dt): figures quoted from ../shared/peers/liggghts/README.md, measured for this project on this machine
# type (the Debian build here has no superquadrics, so no CSV of ours can hold them)
LIGGGHTS_SUPERQUADRIC = {(1000, 6e-6): (0.624, 0.767), (1000, 1e-5): (0.680, 0.770),
                         (8000, 6e-6): (0.626, 0.684), (8000, 1e-5): (0.730, 0.810)}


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


class PeerEllipsoid(Csv):
    """peer_ellipsoid.csv: dembench on the peer ellipsoid scene by resolver, N and dt; µs per
    particle-step (us_per_pstep and each phase's t_*), medians over repeats."""

    def us(self, resolver: str, N: int, dt: float, col: str = "us_per_pstep") -> float:
        """The median `col` (µs per particle-step) of one resolver at N and dt (s)."""
        r = self.where(resolver=resolver, N=N)
        return float(r[np.isclose(r["dt"], dt)][col].median())

    def faster(self) -> list[float]:
        """LIGGGHTS' median over dembench support's per point."""
        return [med / self.us("support", N, dt) for (N, dt), (_, med) in LIGGGHTS_SUPERQUADRIC.items()]

    def table(self) -> str:
        """dembench's support and yan2010 beside LIGGGHTS' superquadrics (LIGGGHTS_SUPERQUADRIC) per N and dt,
        µs per particle-step, as Markdown."""
        lines = ["| N | Δt | dembench `support` µs/particle-step (median) | dembench `yan2010` | "
                 "LIGGGHTS superquadric (min / median) |", "|---:|---:|---:|---:|---:|"]
        for (N, dt), (lo, med) in LIGGGHTS_SUPERQUADRIC.items():
            lines.append(f"| {N:,} | {dt:g} | {self.us('support', N, dt):.3f} | {sig(self.us('yan2010', N, dt))} | "
                         f"{lo:.3f} / {med:.3f} |")
        return "\n".join(lines).replace("e-06", "e-6").replace("e-05", "e-5")


class RadiusLife(Csv):
    """hertz_radius_life.csv: a rolling body's floor contact under each Hertz radius law, its stiffness and
    approach at its load against Hertz's for the curvature under it."""

    MIN_SAMPLES = 100            # a case that loses the floor at once (an unstable rest) says nothing

    def cases(self, law: str | None = None):
        """Per (law, shape, rests_on, rolls_about) with at least MIN_SAMPLES samples, of one law or all: samples,
        median and worst |stiffness error|, worst |approach error|, the largest angle turned (°)."""
        r = self.rows if law is None else self.where(law=law)
        r = r.assign(err=r["stiffness_error"].abs(), app=r["approach_error"].abs())
        g = r.groupby(["law", "shape", "rests_on", "rolls_about"], sort=False)
        out = g.agg(samples=("err", "size"), median=("err", "median"), worst=("err", "max"),
                    approach=("app", "max"), angle=("angle", "max")).reset_index()
        return out[out["samples"] >= self.MIN_SAMPLES]

    def table(self) -> str:
        """The cases with at least MIN_SAMPLES samples in contact, by law, as Markdown."""
        lines = ["| law | body | rests on | rolls about | samples in contact | turned by | stiffness error: "
                 "median | worst | approach error: worst, of the depth at rest |", "|---|---|---|---|---:|---:|---:|---:|---:|"]
        for c in self.cases().itertuples():
            lines.append(f"| {c.law} | {c.shape} | {c.rests_on} | {c.rolls_about} | {c.samples:,} | {c.angle:.0f}° | "
                         f"{sci(100 * c.median)}% | {sci(100 * c.worst)}% | {100 * c.approach:.1f}% |")
        return "\n".join(lines)

    def worst(self, law: str = "first-touch", column: str = "worst") -> float:
        """The largest error (a fraction) of `column` (worst: stiffness, approach) over the law's cases."""
        return float(self.cases(law)[column].max())


class RadiusEnergy(Csv):
    """hertz_radius_energy.csv: an elastic frictionless ellipsoid spinning on a floor, each law's largest
    change of the total energy relative to its starting kinetic energy."""

    def change(self, law: str, spin: float | None = None) -> float:
        """The largest |energy change| of the law's runs (at `spin` rad/s, or any)."""
        r = self.where(law=law) if spin is None else self.where(law=law, spin=spin)
        return float(r["energy_change"].abs().max())

    def table(self) -> str:
        """Every run as Markdown: law, spin (rad/s), samples in contact, R* over the run (mm) and the largest
        energy change over the starting kinetic energy."""
        lines = ["| law | spin (rad/s) | samples in contact | R* over the run (mm) | largest energy change / "
                 "starting kinetic |", "|---|---:|---:|---:|---:|"]
        for r in self.rows.itertuples():
            lines.append(f"| {r.law} | {r.spin:.0f} | {r.in_contact} of {r.samples} | {1e3 * r.radius_min:.2f}–"
                         f"{1e3 * r.radius_max:.2f} | {sci(abs(r.energy_change))} |")
        return "\n".join(lines)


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


def model_jitter(results: Path) -> float:
    """The ranks' relative compute jitter sigma the model uses (model.predict.measured_jitter over the
    measured studies and comm.csv's allreduce), a fraction."""
    from ..io.store import read_rows, read_sweep_rows
    from ..model.predict import measured_jitter
    from ..model.study import STUDIES

    measured = pd.concat([read_sweep_rows(results / f"{name}.csv") for name in STUDIES], ignore_index=True)
    return measured_jitter(measured, float(read_rows(results / "comm.csv")["allreduce"].iloc[-1]))


def advice(results: Path, scene: str, *tolerances: str) -> str:
    """What `dembench advise experiments/advise/SCENE --tolerance ... --from results` prints."""
    from dataclasses import replace

    from ..advise import Tolerance, advise as advise_scene, load_tables
    from ..config import scene_from_toml
    from ..scene import build_particles
    from ..simulation import Simulation

    tol = Tolerance.parse(tolerances)
    sc = scene_from_toml(CHECKOUT / "experiments" / "advise" / scene)
    particles = build_particles(sc)
    critical = Simulation(replace(sc, allow_unstable=True), particles).critical.dt
    lines = [f"# {sc.name}: {particles.n} bodies; tolerances force {tol.force:g}, energy {tol.energy:g}, "
             f"bulk {tol.bulk:g}"]
    return "\n".join(lines + advise_scene(sc, particles, load_tables(results), tol, critical).lines())


def measured_csvs(results: Path) -> list[Path]:
    """The CSVs of measured rows under `results`: the committed studies (paths.REFERENCE_STUDIES; a CSV of
    one's own beside them is not read) but the emulation's (emulated_*.csv), read only by its accessors."""
    return [p for p in reference_studies(results) if not p.name.startswith("emulated_")]


def finding(ns: dict, fid: str) -> str:
    """Finding `fid`'s verdict by its interval, as the findings table at the top gives it (cached: drawn once)."""
    from .findings import verdicts

    if "_findings" not in ns:
        ns["_findings"] = findings_table(ns["serial"], ns["emulated_scale"], ns["parallel_weak_replicated"])
    return verdicts(ns["_findings"], fid)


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


def machines(results: Path) -> str:
    """The machines the CSVs under `results` were measured on, each with the CSVs it measured, in words."""
    seen: dict[str, list[str]] = {}
    for path in measured_csvs(results):
        rows = pd.read_csv(path)
        if not {"host", "cpu"} <= set(rows.columns):
            continue
        for m in sorted(set(rows["host"].astype(str) + " / " + rows["cpu"].astype(str))):
            seen.setdefault(m, []).append(path.name)
    return "; ".join(f"`{m}` ({', '.join(f'`{f}`' for f in files)})" for m, files in seen.items())


def namespace(results: Path) -> dict:
    """The names a template's expressions may use."""
    ns = {"np": np, "min": min, "max": max, "abs": abs, "all": all, "any": any, "format": format, "round": round, "len": len, "sorted": sorted, "sum": sum, "int": int, "float": float, "dict": dict,
          "span": span, "sig": sig, "sci": sci, "sci_span": sci_span, "pct": pct, "signed": signed, "paper_value": paper_value, "paper_ms": paper_ms,
          "paper_nsf": paper_nsf, "paper_ratio": paper_ratio, "derived_paper_ratio": derived_paper_ratio,
          "paper": paper, "paper_code": paper_code, "search_crossover": search_crossover,
          "serial": Serial(results / "paper_serial.csv"), "verlet_sweep": Serial(results / "verlet_sweep.csv"),
          "paper_protocol": Serial(results / "paper_protocol.csv"), "protocol_table": protocol_table,
          "paper_code_beds": Serial(results / "paper_code_beds.csv"), "paper_code_table": paper_code_table,
          "gate": Gate(results / "baseline" / "ratios.toml"),
          "verlet_profile": Profile(results / "peer_liggghts_verlet_profile.txt"),
          "jitter": lambda: model_jitter(results), "advice": lambda *a: advice(results, *a),
          "machines": lambda: machines(results), "words": words, "findings_table": findings_table,
          "finding": lambda fid: finding(ns, fid)}
    kinds = {"resolver_cost": ResolverCost, "resolver_cost_octant_pairs": ResolverCost, "hertz_radius_life": RadiusLife,
             "hertz_radius_energy": RadiusEnergy, "peer_liggghts": PeerLiggghts, "search_bench": SearchBench,
             "model_validation": ModelValidation, "model_loo": ModelLoo, "model": Model, "reliability": Reliability,
             "reliability_before": Reliability, "representation": Representation,
             "resolver_accuracy": ResolverAccuracy, "impact": Impact, "timestep": TimeStep, "resting": Resting,
             "peer_ellipsoid": PeerEllipsoid, "memory": Csv, "step_before_after": StepBeforeAfter}
    for name, kind in kinds.items():
        ns[name] = kind(results / f"{name}.csv")
    ns["parallel_strong"] = Scaling(results / "parallel_strong.csv", "strong")
    ns["parallel_weak"] = Scaling(results / "parallel_weak.csv", "weak")
    ns["parallel_weak_replicated"] = Scaling(results / "parallel_weak_replicated.csv", "weak")
    ns["parallel_strong_seeds"] = Scaling(results / "parallel_strong_seeds.csv", "strong")
    ns["parallel_strong_20000_seeds"] = Scaling(results / "parallel_strong_20000_seeds.csv", "strong")
    ns["pooled"] = pooled
    from .emulated_text import LEVEL, CacheStudy, EmulateCheck, EmulatedScale

    ns["level"] = LEVEL
    ns["emulate_check"] = EmulateCheck(results / "emulate_check.csv")
    ns["drift"] = Drift(results / "drift.csv")
    ns["cache_study"] = CacheStudy(results / "cache_study.csv", results / "paper_serial.csv",
                                   results / "parallel_strong.csv", results / "emulated_scale.csv")
    for path in reference_studies(results):
        if path.name.startswith("emulated_"):
            ns[path.stem] = EmulatedScale(path)
    for path in measured_csvs(results):
        ns.setdefault(path.stem, Csv(path))
    return ns


def _format(value, spec: str | None) -> str:
    if isinstance(value, tuple) and len(value) == 2:
        lo, hi = (_format(v, spec) for v in value)
        return lo if lo == hi else f"{lo}{EN_DASH}{hi}"
    if spec is None:
        return str(value)
    return format(value, spec.strip())


def render(template: str, results: Path, name: str = TEMPLATE) -> str:
    """The template with every placeholder replaced by its value over the CSVs in `results`."""
    ns = {"__builtins__": {}, **namespace(results)}     # globals: a generator's scope sees them

    def fill(m: re.Match) -> str:
        body = m.group(1)
        head, bar, tail = body.rpartition("|")
        expr, spec = (head, tail) if bar and FORMAT_SPEC.match(tail) else (body, None)
        expr = " ".join(line.strip() for line in expr.strip().splitlines())     # a placeholder over lines
        try:
            value = eval(expr, ns)                                # noqa: S307  (our own template)
            return _format(value, spec)
        except Exception as exc:                                  # noqa: BLE001  (said with its line)
            line = template.count("\n", 0, m.start()) + 1
            raise TemplateError(f"{name} line {line}: {{{{{body}}}}}: {type(exc).__name__}: {exc}") from None

    return PLACEHOLDER.sub(fill, template.replace("{{{{", LITERAL)).replace(LITERAL, "{{")


def first_difference(a: str, b: str) -> str | None:
    """'line N: <a's> != <b's>' for the first line where texts a and b differ, None when equal."""
    la, lb = a.splitlines(), b.splitlines()
    for k in range(max(len(la), len(lb))):
        x = la[k] if k < len(la) else "<end>"
        y = lb[k] if k < len(lb) else "<end>"
        if x != y:
            return f"line {k + 1}: {x!r} != {y!r}"
    return None


def main(argv=None) -> int:
    """Writes RESULTS.md from the template and the CSVs under --results, or with --check compares; 0, 1 when
    --check finds a difference, 2 when the template does not render."""
    ap = argparse.ArgumentParser(prog="python -m dembench.report.results_text", description=__doc__.split("\n")[0])
    ap.add_argument("--results", type=Path, default=REFERENCE, help="the results folder (default: the committed "
                    "reference, CHECKOUT/results)")
    ap.add_argument("--check", action="store_true", help="compare with the RESULTS.md there instead of writing it")
    args = ap.parse_args(argv)
    results = args.results
    template = results / TEMPLATE
    try:
        text = render(template.read_text(), results)
    except (TemplateError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    out = results / OUTPUT
    if args.check:
        diff = first_difference(out.read_text() if out.exists() else "", text)
        if diff:
            print(f"{out} is not what {template} and the CSVs give ({diff}): run `make results`", file=sys.stderr)
            return 1
        print(f"{out} is what {template} and the CSVs give")
        return 0
    atomic_write_text(out, text)
    print(f"wrote {out} from {template} and {len(measured_csvs(results))} CSVs of measurements")
    return 0


if __name__ == "__main__":
    sys.exit(main())

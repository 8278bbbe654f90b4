"""results/RESULTS.md rendered from its template, results/RESULTS.in.md, and the result CSVs beside it: no
number of the text is typed. `python -m dembench.report.results_text` (make results) writes it;
`--check` exits 1 naming the first line that differs (the test suite runs it on the committed results).

Template syntax: `{{ expr }}` or `{{ expr | spec }}` anywhere in the text, expr a Python expression over
the names of `namespace()` (the CSVs' accessors below), spec a format spec applied to its value (a pair
(lo, hi) is written "lo–hi" with the spec applied to each). `{{{{` writes a literal `{{`.
"""
from __future__ import annotations

import argparse
import re
import sys
from functools import cached_property
from pathlib import Path

import numpy as np
import pandas as pd

from .. import paper
from ..io.atomic import atomic_write_text
from ..io.store import ok_rows
from ..paths import results_dir
from .tables import medians

TEMPLATE, OUTPUT = "RESULTS.in.md", "RESULTS.md"
PLACEHOLDER = re.compile(r"\{\{(.+?)\}\}", re.S)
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


class Csv:
    """The ok rows of one result CSV, read when first used."""

    def __init__(self, path: Path):
        self.path = path

    @cached_property
    def rows(self) -> pd.DataFrame:
        if not self.path.exists():
            raise FileNotFoundError(f"{self.path} does not exist")
        return ok_rows(pd.read_csv(self.path))

    def where(self, **match) -> pd.DataFrame:
        """The rows whose columns equal `match` (column=value), at least one."""
        r = self.rows
        for k, v in match.items():
            r = r[r[k] == v]
        if r.empty:
            raise KeyError(f"{self.path.name}: no rows with {match}")
        return r

    def one(self, column: str, **match):
        """The value of `column` in the one row matching (the median when several match)."""
        v = self.where(**match)[column]
        return v.iloc[0] if len(v) == 1 else float(v.median())

    @property
    def commits(self) -> str:
        return commits(self.rows)

    @property
    def machines(self) -> str:
        m = self.rows[["host", "cpu"]].drop_duplicates()
        return "; ".join(f"host `{h}`, {c}" for h, c in m.itertuples(index=False))


class Serial(Csv):
    """paper_serial.csv's medians per (shape, resolver, search, cg) (report.tables.medians)."""

    @cached_property
    def med(self) -> dict:
        return {(r.shape, r.resolver, r.search, int(r.cg)): r for r in medians(self.rows).itertuples()}

    def v(self, shape, resolver, search, cg, col="t_step") -> float:
        """The median of `col` (s, or nsf as a fraction) at one point."""
        try:
            return float(getattr(self.med[(shape, resolver, search, int(cg))], col))
        except KeyError:
            raise KeyError(f"paper_serial.csv: no point {shape}, {resolver}, {search}, CG {cg}") from None

    def ms(self, shape, resolver, search, cg, col="t_step") -> float:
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

    def cgs(self, shape, resolver, search) -> list[int]:
        return sorted(c for (s, r, se, c) in self.med if (s, r, se) == (shape, resolver, search))

    def nsf_span(self, shape, resolver, search) -> tuple[float, float]:
        """(min, max) NSF in % over CG."""
        return span(self.nsf(shape, resolver, search, c) for c in self.cgs(shape, resolver, search))

    def ratio_span(self, shape, resolver, cgs, col="t_step") -> tuple[float, float]:
        return span(self.ratio(shape, resolver, c, col) for c in cgs)

    def ratio_table(self) -> str:
        """Table 2's brute / cells rows, the paper's in brackets, as Markdown."""
        cgs = paper.CG
        lines = ["| shape, resolver | " + " | ".join(f"CG {c:,}" for c in cgs) + " |",
                 "|---|" + "---:|" * len(cgs)]
        for shape, resolver in (("sphere", "analytic"), ("ellipsoid", "yan2010"), ("ellipsoid", "support"),
                                ("poly-ellipsoid", "support")):
            label = f"{shape}, {resolver}" + (" (the paper's)" if paper.PAPER_RESOLVER[shape] == resolver
                                              and shape == "ellipsoid" else "")
            cells = []
            for c in cgs:
                r = self.ratio(shape, resolver, c)
                ours = f"{r:.3f}" if r < 10 else f"{r:.2f}"
                theirs = paper_ratio(2, shape, c) if (shape, resolver) != ("ellipsoid", "support") else None
                cells.append(ours + (f" ({theirs:.3f})" if theirs is not None else ""))
            lines.append(f"| {label} | " + " | ".join(cells) + " |")
        return "\n".join(lines)


class ResolverCost(Csv):
    """resolver_cost.csv: µs per candidate pair by shape, resolver, CG and start."""

    def us(self, shape, resolver, cg, start=None) -> float:
        match = dict(shape=shape, resolver=resolver, cg=cg, **({"start": start} if start else {}))
        return float(self.one("us_per_pair", **match))

    def per_particle(self, col, shape, resolver, cg) -> float:
        """Candidate pairs or contacts (col) per particle of the bed it was measured on."""
        r = self.where(shape=shape, resolver=resolver, cg=cg).iloc[0]
        return float(r[col]) / float(r["cg"])


def paper_value(k: int, shape: str, search: str, cg: int, col: str | None = None) -> float | None:
    """The paper's Table k value (s per step; NSF as a fraction), None where it has none."""
    from .tables import VALUE

    t = paper.table(k)
    hit = t[(t["shape"] == shape) & (t["search"] == search) & (t["cg"] == cg)]
    return None if hit.empty else float(hit[col or VALUE[k]].iloc[0])


def paper_ms(k: int, shape: str, search: str, cg: int) -> float:
    return 1e3 * paper_value(k, shape, search, cg)


def paper_nsf(shape: str, search: str, cg: int) -> float:
    return 100.0 * paper_value(1, shape, search, cg)


def paper_ratio(k: int, shape: str, cg: int) -> float | None:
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


def namespace(results: Path) -> dict:
    """The names a template's expressions may use."""
    ns = {"np": np, "min": min, "max": max, "abs": abs, "round": round, "len": len, "sorted": sorted,
          "span": span, "paper_value": paper_value, "paper_ms": paper_ms, "paper_nsf": paper_nsf,
          "paper_ratio": paper_ratio, "paper": paper, "search_crossover": search_crossover,
          "serial": Serial(results / "paper_serial.csv")}
    ns["resolver_cost"] = ResolverCost(results / "resolver_cost.csv")
    for path in sorted(results.glob("*.csv")):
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
        expr, _, spec = body.rpartition("|") if "|" in body else (body, "", None)
        try:
            value = eval(expr.strip(), ns)                        # noqa: S307  (our own template)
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
    ap = argparse.ArgumentParser(prog="python -m dembench.report.results_text", description=__doc__.split("\n")[0])
    ap.add_argument("--results", type=Path, default=None, help="the results folder (default $DEMBENCH_RESULTS or ./results)")
    ap.add_argument("--check", action="store_true", help="compare with the RESULTS.md there instead of writing it")
    args = ap.parse_args(argv)
    results = results_dir(args.results)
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
    print(f"wrote {out} from {template} and {len(list(results.glob('*.csv')))} CSVs")
    return 0


if __name__ == "__main__":
    sys.exit(main())

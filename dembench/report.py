"""The paper's serial Tables 1-5 rebuilt from sweep rows, the paper's numbers beside ours.

    Table 1  NSF = T_neighbor / (T_neighbor + T_resolution), %
    Table 2  overall serial time per step, and the O(n^2) / O(n) ratio brute / cells
    Table 3  neighbor-estimate time per step, and brute / cells
    Table 4  contact-resolution time per step
    Table 5  overall computation time per step, with the shape ratios poly / ellipsoid, ellipsoid / sphere

Medians over repeats of the rows with status ok; each cell shows ours, then the paper's in brackets where
it has one (dembench/paper.py; the paper times a 2010 Xeon X5690 with its own resolvers, ours this
machine). The spread column is (max - min) / median of the whole step over repeats, the worst over CG.
"""
from __future__ import annotations

import pandas as pd

from . import paper

TITLES = {1: "Table 1: neighbor search fraction NSF (%)",
          2: "Table 2: overall serial time (ms per step) and the ratio brute / cells",
          3: "Table 3: neighbor-estimate time (ms per step) and the ratio brute / cells",
          4: "Table 4: contact-resolution time (ms per step)",
          5: "Table 5: overall computation time (ms per step) and shape ratios"}
VALUE = {1: "nsf", 2: "t_step", 3: "t_neighbor", 4: "t_resolution", 5: "t_step"}
SHAPE_ORDER = {"sphere": 0, "ellipsoid": 1, "poly-ellipsoid": 2}


def medians(rows: pd.DataFrame) -> pd.DataFrame:
    """Per (shape, resolver, search, cg): median phase times, NSF, and the whole-step spread over repeats."""
    if "status" in rows.columns:
        rows = rows[rows["status"].fillna("ok") == "ok"]
    g = rows.groupby(["shape", "resolver", "search", "cg"])
    med = g[["t_step", "t_neighbor", "t_resolution", "nsf", "pairs", "contacts"]].median()
    med["spread"] = g["t_step"].agg(lambda s: (s.max() - s.min()) / s.median() if len(s) > 1 else 0.0)
    med["repeats"] = g.size()
    return med.reset_index()


def _paper_value(k: int, shape: str, search: str, cg: int):
    if k not in (1, 2, 3, 4, 5):
        return None
    t = paper.table(k)
    hit = t[(t["shape"] == shape) & (t["search"] == search) & (t["cg"] == cg)]
    return None if hit.empty else float(hit[VALUE[k]].iloc[0])


def _fmt(k: int, v) -> str:
    if v is None or v != v:
        return "–"
    if k == 1:
        return f"{100 * v:.2f}"
    ms = 1e3 * v
    return f"{ms:.3g}" if ms < 100 else f"{ms:,.0f}"


def _ratio(a, b):
    return a / b if a is not None and b is not None and b > 0 else None


def _cell(ours, theirs, fmt) -> str:
    return fmt(ours) + (f" ({fmt(theirs)})" if theirs is not None else "")


def table(k: int, rows: pd.DataFrame) -> str:
    """Table k (1-5) as Markdown from sweep rows."""
    if k not in TITLES:
        raise ValueError(f"table = {k}: allowed: 1, 2, 3, 4, 5 (Table 6 needs the parallel runs)")
    med = medians(rows)
    if med.empty:
        raise ValueError("no finished sweep rows to build the table from")
    cgs = sorted(med["cg"].unique())
    value = VALUE[k]
    fmt = (lambda v: _fmt(k, v))
    ratio_fmt = (lambda v: "–" if v is None else f"{v:.3f}")
    lines = [f"**{TITLES[k]}** — ours (the paper's in brackets)", "",
             "| shape | resolver | search | " + " | ".join(f"CG {c:,}" for c in cgs) + " | spread |",
             "|---|---|---|" + "---:|" * len(cgs) + "---:|"]
    get = {(r.shape, r.resolver, r.search, r.cg): r for r in med.itertuples()}
    groups = sorted({(r.shape, r.resolver) for r in med.itertuples()}, key=lambda g: (SHAPE_ORDER[g[0]], g[1]))
    for shape, resolver in groups:
        searches = [s for s in ("brute", "cells", "tree", "verlet", "auto")
                    if any((shape, resolver, s, c) in get for c in cgs)]
        paperlike = resolver in ("analytic", "yan2010") or shape == "poly-ellipsoid"
        for search in searches:
            cells, spread = [], 0.0
            for c in cgs:
                r = get.get((shape, resolver, search, c))
                ours = getattr(r, value) if r is not None else None
                spread = max(spread, r.spread) if r is not None else spread
                theirs = _paper_value(k, shape, search, c) if paperlike else None
                cells.append(_cell(ours, theirs, fmt))
            lines.append(f"| {shape} | {resolver} | {search} | " + " | ".join(cells) + f" | {spread:.0%} |")
        if k in (2, 3) and {"brute", "cells"} <= set(searches):
            cells = []
            for c in cgs:
                b, l_ = get.get((shape, resolver, "brute", c)), get.get((shape, resolver, "cells", c))
                ours = _ratio(getattr(b, value, None), getattr(l_, value, None))
                theirs = _ratio(_paper_value(k, shape, "brute", c), _paper_value(k, shape, "cells", c)) \
                    if paperlike else None
                cells.append(_cell(ours, theirs, ratio_fmt))
            lines.append(f"| {shape} | {resolver} | **brute / cells** | " + " | ".join(cells) + " | |")
    if k == 5:
        for a, b in (("poly-ellipsoid", "ellipsoid"), ("ellipsoid", "sphere")):
            for search in ("brute", "cells"):
                ra, rb = _paper_resolver_rows(get, a, search), _paper_resolver_rows(get, b, search)
                if not ra or not rb:
                    continue
                cells = []
                for c in cgs:
                    ours = _ratio(getattr(ra.get(c), value, None), getattr(rb.get(c), value, None))
                    theirs = _ratio(_paper_value(5, a, search, c), _paper_value(5, b, search, c))
                    cells.append(_cell(ours, theirs, lambda v: "–" if v is None else f"{v:.2f}"))
                lines.append(f"| **{a} / {b}** | paper's | {search} | " + " | ".join(cells) + " | |")
    meta = rows.iloc[0]
    reps = int(med["repeats"].max())
    lines += ["", f"Measured on {meta['host']} / {meta['cpu']}, dembench {meta['version']} @ {meta['git']}; "
              f"median of {reps} repeats per point, each point in its own process on the settled bed of its "
              "size; the paper's values are for its own resolvers (spheres analytic, ellipsoids yan2010, "
              "poly-ellipsoids its octant-pair method; our poly rows use `support`)."]
    return "\n".join(lines)


def _paper_resolver_rows(get, shape, search):
    from .bench.runner import paper_resolver

    res = paper_resolver(shape)
    return {c: r for (s, rv, se, c), r in get.items() if s == shape and rv == res and se == search}

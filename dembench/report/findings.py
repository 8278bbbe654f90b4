"""The findings table at the top of RESULTS.md (issue 32, item 7): F1-F9, the paper's claim with its printed
numbers, ours with its interval, the verdict by report/words.py's rules, and where ours was measured.

Measured intervals are the bootstrap 95% intervals of report/intervals.py (widened by the between-sitting
drift when the two sides come from different sittings). An emulated value has no repeats to bootstrap: its
interval is ±LEVEL, the emulation's resolution against real 2-rank runs (emulate_check.csv).
"""
from __future__ import annotations

import pandas as pd

from .. import paper
from ..io.store import ok_rows
from .intervals import ratio_interval
from .drift import sitting_of
from .tables import machine_of
from .words import LEVEL, flat, flat_verdict, interval, linearity, verdict


def _pick(rows: pd.DataFrame, **match) -> pd.DataFrame:
    for k, v in match.items():
        rows = rows[rows[k] == v]
    return rows


def _where(rows: pd.DataFrame, how: str, ranks: str) -> str:
    rows = ok_rows(rows)
    labels = set(sitting_of(rows))
    recorded = sum(not x.startswith("unrecorded") for x in labels)
    sittings = f"{len(labels)} sitting{'s' if len(labels) > 1 else ''}" + (
        f" ({recorded} recorded)" if recorded else " (unrecorded)")
    return f"{how}; {machine_of(rows.iloc[0]).split(',')[0]}, {ranks}, {sittings}"


def _row(fid, claim, paper_says, ours, lo, hi, word, where, digits=3) -> str:
    return f"| {fid} | {claim} | {paper_says} | {interval(ours, lo, hi, digits)} | {word} | {where} |"


def verdicts(table: str, fid: str) -> str:
    """The verdict column of a findings table's rows of finding `fid`, joined ("; ")."""
    cells = [line.split(" | ") for line in table.splitlines() if line.startswith(f"| {fid} |")]
    return "; ".join(dict.fromkeys(c[4] for c in cells))


def _flat_words(lo, hi) -> str:
    word = flat(lo, hi)
    return flat_verdict(lo, hi) + (f" ({word})" if word not in ("flat", "not resolved") else "")


def findings_table(serial, emulated, weak) -> str:
    """Markdown: one row per finding (serial: paper_serial.csv; emulated: emulated_scale.csv; weak:
    parallel_weak_replicated.csv)."""
    s = ok_rows(serial.rows)
    s = s[s["ranks"] == 1] if "ranks" in s.columns else s
    lines = ["| | the paper's claim | the paper | ours [interval] | verdict | where ours was measured |",
             "|---|---|---:|---:|---|---|"]
    where_serial = _where(s, "measured", "1 rank")

    def nsf_row(fid, claim, mine, other, theirs, their_other):
        """An NSF ratio row: ours (rows `mine` over `other`) against the paper's Table 1 values (shape, search,
        CG index) divided, a ratio it does not print."""
        r, lo, hi = ratio_interval(_pick(s, **mine), _pick(s, **other), "nsf")
        pa, pb = (paper.NSF_PERCENT[k[:2]][k[2]] for k in (theirs, their_other))
        p = float(pa) / float(pb)
        lines.append(_row(fid, claim, f"{p:.3f} (derived: {pa} / {pb})", r, lo, hi, verdict(lo, hi, p), where_serial))

    brute = dict(resolver="yan2010", search="brute")
    nsf_row("F1", "NSF falls as the shape gets more complex: poly-ellipsoid / ellipsoid NSF, brute, CG 2,000",
            dict(shape="poly-ellipsoid", cg=2000, **brute), dict(shape="ellipsoid", cg=2000, **brute),
            ("poly-ellipsoid", "brute", paper.CG.index(2000)), ("ellipsoid", "brute", paper.CG.index(2000)))
    nsf_row("F2", "NSF falls as CG falls: ellipsoid brute NSF at CG 150 / at 5,000",
            dict(shape="ellipsoid", cg=150, **brute), dict(shape="ellipsoid", cg=5000, **brute),
            ("ellipsoid", "brute", paper.CG.index(150)), ("ellipsoid", "brute", paper.CG.index(5000)))
    # F3, F4: brute / cells of the whole step, ellipsoids (yan2010), CG 5,000 and 50 (Table 2's printed ratios)
    for fid, cg, claim in (("F3", 5000, "O(n) wins at coarse CG: brute / cells step, ellipsoids, CG 5,000"),
                           ("F4", 50, "at CG ≤ ~150 O(n²) is as fast or faster: brute / cells step, ellipsoids, CG 50")):
        r, lo, hi = serial.interval("ellipsoid", "yan2010", cg)
        p = paper.printed_ratio(2, "ellipsoid", cg)
        lines.append(_row(fid, claim, f"{p:.3f}", r, lo, hi, verdict(lo, hi, p), where_serial))
    # F5: resolution poly-ellipsoid / ellipsoid, brute, CG 2,000 (Table 4's printed poly/ellip)
    a = _pick(s, shape="poly-ellipsoid", resolver="yan2010", search="brute", cg=2000)
    b = _pick(s, shape="ellipsoid", resolver="yan2010", search="brute", cg=2000)
    r, lo, hi = ratio_interval(a, b, "t_resolution")
    p = paper.printed_ratio(4, "poly-ellipsoid", 2000, "brute")
    lines.append(_row("F5", "resolution cost by shape: poly-ellipsoid / ellipsoid, brute, CG 2,000", f"{p:.1f}",
                      r, lo, hi, verdict(lo, hi, p), where_serial))

    # F6-F8 at the paper's scale: emulated compute, modelled communication; the emulation's resolution as interval
    e = emulated.raw
    e = e[(e["shape"] == "ellipsoid") & (e["n"] == 1_000_000)]
    where_e = _where(e, "emulated (compute) + modelled (FDR communication)", "16–16,384 ranks")
    nodes = int(paper.CROSSOVER_NODES[("ellipsoid", 1_000_000)])
    r = emulated.ratio("ellipsoid", 1_000_000, nodes)
    p = float(paper.TABLE6[nodes][2])
    lo, hi = r * (1 - LEVEL), r * (1 + LEVEL)
    lines.append(_row("F6", f"O(n²) faster at fine CG: brute / cells step, 10⁶ ellipsoids, {nodes} nodes (CG "
                      f"{round(1_000_000 / (16 * nodes)):,})", f"{p:.2f}", r, lo, hi, verdict(lo, hi, p), where_e))
    top = emulated.most_nodes("ellipsoid", 1_000_000)
    ob = emulated.value("ellipsoid", 1_000_000, "brute", top, "overhead_pct_fdr")
    oc = emulated.value("ellipsoid", 1_000_000, "cells", top, "overhead_pct_fdr")
    r = ob / oc
    lo, hi = r * (1 - LEVEL), r * (1 + LEVEL)
    lines.append(_row("F7", f"overhead % higher for O(n²) at fine CG: brute / cells overhead, 10⁶ ellipsoids, "
                      f"{top:,.0f} nodes (communication modelled)", "> 1 (Fig. 14; no number printed)", r, lo, hi,
                      verdict(lo, hi, None, direction="above"), where_e))
    eff, at = emulated.peak_efficiency("ellipsoid", 1_000_000, "cells")
    lo, hi = eff * (1 - LEVEL), eff * (1 + LEVEL)
    p = max(float(v[7]) for v in paper.TABLE6.values())
    lines.append(_row("F8", f"superlinear speedup for both searches: cells' peak efficiency, 10⁶ ellipsoids "
                      f"({at:,.0f} nodes here)", f"{p:g} (its peak, Table 6)", eff, lo, hi,
                      f"{linearity(lo, hi)}; {verdict(lo, hi, p)}", where_e))
    for k in (1, top):
        r = emulated.ratio("ellipsoid", 1_000_000, k)
        lo, hi = r * (1 - LEVEL), r * (1 + LEVEL)
        p = float(paper.TABLE6[int(k)][2])
        lines.append(_row("F8", f"brute / cells step, 10⁶ ellipsoids, {k:,.0f} node{'s' if k > 1 else ''}",
                          f"{p:.2f}", r, lo, hi, verdict(lo, hi, p), where_e))

    # F9: weak scaling, measured on 2 ranks (one mirror copy a rank, CG 150, brute) and emulated to 2,048 nodes
    w = ok_rows(weak.rows)
    for shape, resolver in (("ellipsoid", "support"), ("sphere", "analytic")):
        one = _pick(w, shape=shape, resolver=resolver, search="brute", cg=150, ranks=1)
        two = _pick(w, shape=shape, resolver=resolver, search="brute", cg=150, ranks=2)
        r, lo, hi = ratio_interval(two, one, "t_step")
        lines.append(_row("F9", f"weak scaling near-constant: step on 2 ranks / 1 rank, {shape}s ({resolver}), CG 150, "
                          "brute, one bed copy a rank", "≈ 1 (Figs. 17–18)", r, lo, hi,
                          _flat_words(lo, hi), _where(_pick(w, shape=shape), "measured", "1–2 ranks")))
    first, last, growth = emulated.weak_growth()
    lo, hi = growth * (1 - LEVEL), growth * (1 + LEVEL)
    lines.append(_row("F9", f"the slowest rank's compute at {emulated.weak_nodes()[1]:,.0f} nodes / at 1, 2,500 "
                      "ellipsoids a node, brute", "≈ 1 (Figs. 17–18)", growth, lo, hi,
                      _flat_words(lo, hi),
                      _where(emulated.raw[emulated.raw["fixed_blocks"].astype(str) == "True"], "emulated", "16–32,768 ranks")))
    return "\n".join(lines)

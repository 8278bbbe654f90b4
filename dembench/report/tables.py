"""The paper's Tables 1-6 rebuilt from sweep rows, the paper's numbers beside ours, and a weak-scaling
Table 7 (the paper shows weak scaling only as Figs. 17-18).

    Table 1  NSF = T_neighbor / (T_neighbor + T_resolution), %
    Table 2  overall serial time per step, and the O(n^2) / O(n) ratio brute / cells
    Table 3  neighbor-estimate time per step, and brute / cells
    Table 4  contact-resolution time per step
    Table 5  overall computation time per step, with the shape ratios poly / ellipsoid, ellipsoid / sphere
    Table 6  strong scaling: wall time per step, speedup, efficiency, overhead % of brute and cells by ranks,
             brute / cells, beside the paper's 1M-ellipsoid table
    Table 7  weak scaling: time per step, efficiency, overhead % and per-rank throughput at fixed CG

Tables 1-5 use the one-rank rows. Medians over repeats of the rows with status ok; each cell shows ours, then the paper's in brackets where
it has one (dembench/paper.py; the paper times a 2010 Xeon X5690 with its own resolvers, ours this
machine). The step-time spread column is (max - min) / median of the whole step over a point's rows, the worst
over CG: the step time's spread, not the table value's.
"""
from __future__ import annotations

import pandas as pd

from .. import paper
from ..io.store import ResultsError, check_sweep_frame, ok_rows
from .intervals import MIN_SAMPLES, ratio_interval

TITLES = {6: "Table 6: strong scaling (ms per step, speedup, efficiency, parallel overhead %)",
          7: "Table 7: weak scaling at fixed CG (ms per step, efficiency, overhead %, throughput per rank)",
          1: "Table 1: neighbor search fraction NSF (%)",
          2: "Table 2: overall serial time (ms per step) and the ratio brute / cells",
          3: "Table 3: neighbor-estimate time (ms per step) and the ratio brute / cells",
          4: "Table 4: contact-resolution time (ms per step)",
          5: "Table 5: overall computation time (ms per step) and shape ratios"}
VALUE = {1: "nsf", 2: "t_step", 3: "t_neighbor", 4: "t_resolution", 5: "t_step"}
SHAPE_ORDER = {shape: k for k, shape in enumerate(paper.SHAPES)}


def _one_rank(rows: pd.DataFrame) -> pd.DataFrame:
    rows = ok_rows(rows)
    return rows[rows["ranks"] == 1] if "ranks" in rows.columns else rows


def medians(rows: pd.DataFrame) -> pd.DataFrame:
    """Per (shape, resolver, search, cg) of the one-rank rows: median phase times, NSF, and the whole-step
    spread over repeats."""
    rows = _one_rank(rows)
    g = rows.groupby(["shape", "resolver", "search", "cg"])
    cols = [c for c in ("t_step", "t_neighbor", "t_resolution", "t_force", "nsf", "pairs", "contacts", "n")
            if c in rows.columns]
    med = g[cols].median()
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


def table(k: int, rows: pd.DataFrame, beside: pd.DataFrame | None = None) -> str:
    """Table k (1-7) as Markdown from sweep rows; Tables 1-5 with `beside` (rows on the paper code's own beds,
    protocol 3: paper_code_beds.csv) get its ellipsoid rows, the paper's method, under ours."""
    if k not in TITLES:
        raise ValueError(f"table = {k}: allowed: {', '.join(map(str, sorted(TITLES)))}")
    check_sweep_frame(rows, "rows")
    if rows.empty or not len(rows.columns):
        raise ResultsError("rows: no sweep rows to build the table from (the CSV is empty)")
    rows = _with_provenance(rows)
    if beside is not None:
        check_sweep_frame(beside, "beside")
    if k in (6, 7):
        return scaling_table(k, rows)
    if "protocol" in rows.columns and rows["protocol"].fillna(1).nunique() > 1:
        found = ", ".join(str(int(p)) for p in sorted(rows["protocol"].fillna(1).unique()))
        raise ValueError(f"rows on beds of protocols {found}: a table is built from one protocol's rows "
                         "(give --from a CSV of one)")
    med = medians(rows)
    if med.empty:
        raise ValueError("no finished sweep rows to build the table from")
    cgs = sorted(med["cg"].unique())
    value = VALUE[k]
    fmt = (lambda v: _fmt(k, v))
    ratio_fmt = (lambda v: "–" if v is None else f"{v:.3f}")
    lines = [f"**{TITLES[k]}** — ours (the paper's in brackets)", "",
             "| shape | resolver | search | " + " | ".join(f"CG {c:,}" for c in cgs) + " | step-time spread |",
             "|---|---|---|" + "---:|" * len(cgs) + "---:|"]
    get = {(r.shape, r.resolver, r.search, r.cg): r for r in med.itertuples()}
    raw = _one_rank(rows)
    points = {key: g for key, g in raw.groupby(["shape", "resolver", "search", "cg"])}
    main, elsewhere = split_by_machine(rows)
    dagger = (lambda *points: " †" if any(p in elsewhere for p in points) else "")
    groups = sorted({(r.shape, r.resolver) for r in med.itertuples()}, key=lambda g: (SHAPE_ORDER[g[0]], g[1]))
    for shape, resolver in groups:
        searches = [s for s in ("brute", "cells", "tree", "verlet", "auto")
                    if any((shape, resolver, s, c) in get for c in cgs)]
        paperlike = resolver == paper.PAPER_RESOLVER[shape]
        for search in searches:
            cells, spread = [], 0.0
            for c in cgs:
                r = get.get((shape, resolver, search, c))
                ours = getattr(r, value) if r is not None else None
                spread = max(spread, r.spread) if r is not None else spread
                theirs = _paper_value(k, shape, search, c) if paperlike else None
                cells.append(_cell(ours, theirs, fmt) + dagger((shape, resolver, search, c)))
            lines.append(f"| {shape} | {resolver} | {search} | " + " | ".join(cells) + f" | {spread:.0%} |")
        if k in (2, 3) and {"brute", "cells"} <= set(searches):
            cells = []
            for c in cgs:
                b, l_ = get.get((shape, resolver, "brute", c)), get.get((shape, resolver, "cells", c))
                ours = _ratio(getattr(b, value, None), getattr(l_, value, None))
                theirs = (paper.printed_ratio(2, shape, c) if k == 2 else
                          _ratio(_paper_value(k, shape, "brute", c), _paper_value(k, shape, "cells", c))) \
                    if paperlike else None
                pb, pc = points.get((shape, resolver, "brute", c)), points.get((shape, resolver, "cells", c))
                interval = ""
                if ours is not None and pb is not None and pc is not None and min(len(pb), len(pc)) > 1:
                    _, lo, hi = ratio_interval(pb, pc, value)
                    interval = f" [{lo:.3f}, {hi:.3f}]"
                cells.append(ratio_fmt(ours) + interval + (f" ({ratio_fmt(theirs)})" if theirs is not None else "")
                             + dagger((shape, resolver, "brute", c), (shape, resolver, "cells", c)))
            lines.append(f"| {shape} | {resolver} | **brute / cells** | " + " | ".join(cells) + " | |")
    if beside is not None and len(ok_rows(beside)):
        lines += _beside_rows(k, beside, cgs, fmt, ratio_fmt)
    if k == 5:
        for a, b in (("poly-ellipsoid", "ellipsoid"), ("ellipsoid", "sphere")):
            for search in ("brute", "cells"):
                ra, rb = _paper_resolver_rows(get, a, search), _paper_resolver_rows(get, b, search)
                if not ra or not rb:
                    continue
                cells = []
                for c in cgs:
                    ours = _ratio(getattr(ra.get(c), value, None), getattr(rb.get(c), value, None))
                    theirs = (paper.printed_ratio(5, a, c, search) if b == "ellipsoid" else
                              _ratio(_paper_value(5, a, search, c), _paper_value(5, b, search, c)))
                    cells.append(_cell(ours, theirs, lambda v: "–" if v is None else f"{v:.2f}")
                                 + dagger((a, paper.PAPER_RESOLVER[a], search, c), (b, paper.PAPER_RESOLVER[b], search, c)))
                lines.append(f"| **{a} / {b}** | paper's | {search} | " + " | ".join(cells) + " | |")
    if k == 4:
        lines += _per_pair_block(get, groups, cgs, dagger)
    else:
        lines += _pairs_block(get, groups, cgs, beside)
    if beside is not None and len(ok_rows(beside)):
        lines += ["", "Rows \"ellipsoid, the paper code's beds\": the paper code's own four settled beds (ParaEllip3d's "
                  f"files, protocol 3, `paper_code_beds.csv`), measured {provenance(beside)}; the paper's method."]
    lo_reps, reps = int(med["repeats"].min()), int(med["repeats"].max())
    lines += ["", "Step-time spread: (max − min) / median of the whole step's time over a point's rows (repeats × "
              "bed seeds), the worst over CG; the spread of the step time, not of the value the table gives."]
    if k in (2, 3):
        lines += ["", "Brute / cells rows: the ratio of medians, in square brackets its interval (report/intervals.py): "
                  f"with {MIN_SAMPLES} rows a side or more, a bootstrap 95% interval (bed seeds resampled alike for "
                  "both searches, then repeats within each); with fewer, the min–max envelope of the ratio. Where "
                  "the points ran on one bed seed, either understates the spread between beds.",
                  "", "The paper's brute / cells in round brackets: " + (
                      "as it prints it (its Table 2's ratio column)." if k == 2 else
                      "derived (its Table 3's two times divided; it prints no such ratio).")]
    if k == 5:
        lines += ["", "The paper's poly-ellipsoid / ellipsoid in round brackets is as it prints it (its Table 5's "
                  "poly/ellip row); its ellipsoid / sphere is derived (its two times divided; it prints none)."]
    if elsewhere:
        lines += ["", f"† measured on another machine than the rest ({main}): points whose settled beds are not yet "
                  "deposited where the rest was measured (`dembench beds list`); compare across † with care."]
    lines += ["", f"Measured {provenance(rows)}; "
              f"median of {reps if lo_reps == reps else f'{lo_reps}–{reps}'} rows per point (repeats × bed seeds), each repeat in its own process on the "
              f"settled bed of its size: {beds_used(_one_rank(rows))}; the paper's values (in brackets beside the rows of its own methods: spheres analytic, "
              "ellipsoids yan2010, poly-ellipsoids yan2010's octant pairs) are for its code on its machine."]
    return "\n".join(lines)


def _beside_rows(k: int, beside: pd.DataFrame, cgs, fmt, ratio_fmt) -> list[str]:
    """Table k's rows of the paper code's beds (the paper's method on ellipsoids), in the main table's columns,
    the paper's values in brackets; for Tables 2-3 the brute / cells row with its interval."""
    from .intervals import ratio_interval

    med = {(r.search, int(r.cg)): r for r in medians(beside).itertuples() if r.shape == "ellipsoid"
           and r.resolver == paper.PAPER_RESOLVER["ellipsoid"]}
    value, label = VALUE[k], "ellipsoid, the paper code's beds"
    lines = []
    for search in ("brute", "cells"):
        cells = [_cell(getattr(med[(search, c)], value), _paper_value(k, "ellipsoid", search, c), fmt)
                 if (search, c) in med else "–" for c in cgs]
        lines.append(f"| {label} | yan2010 | {search} | " + " | ".join(cells) + " | |")
    if k in (2, 3):
        raw = _one_rank(ok_rows(beside))
        cells = []
        for c in cgs:
            pick = lambda se: raw[(raw["shape"] == "ellipsoid") & (raw["resolver"] == "yan2010") & (raw["cg"] == c)
                                  & (raw["search"] == se)]
            if pick("brute").empty or pick("cells").empty:
                cells.append("–")
                continue
            r, lo, hi = ratio_interval(pick("brute"), pick("cells"), value)
            theirs = paper.printed_ratio(2, "ellipsoid", c) if k == 2 else _ratio(
                _paper_value(k, "ellipsoid", "brute", c), _paper_value(k, "ellipsoid", "cells", c))
            cells.append(f"{ratio_fmt(r)} [{lo:.3f}, {hi:.3f}]" + (f" ({ratio_fmt(theirs)})" if theirs else ""))
        lines.append(f"| {label} | yan2010 | **brute / cells** | " + " | ".join(cells) + " | |")
    return lines


def _pairs_block(get, groups, cgs, beside: pd.DataFrame | None = None) -> list[str]:
    """The beds' candidate pairs per body by shape and CG (the step's mean, cells search), under every table:
    what the cost follows (issue 32: beds are compared by it)."""
    lines = ["", "The beds' candidate pairs per body (bounding spheres overlapping; the step's mean):", "",
             "| shape | " + " | ".join(f"CG {c:,}" for c in cgs) + " |", "|---|" + "---:|" * len(cgs)]
    for shape in sorted({s for s, _ in groups}, key=SHAPE_ORDER.get):
        resolver = next(rv for s, rv in groups if s == shape)
        cells = []
        for c in cgs:
            r = get.get((shape, resolver, "cells", c)) or get.get((shape, resolver, "brute", c))
            pairs, n = getattr(r, "pairs", None), getattr(r, "n", None) or c
            cells.append("–" if r is None or pairs is None or pairs != pairs else f"{pairs / n:.2f}")
        lines.append(f"| {shape} | " + " | ".join(cells) + " |")
    if beside is not None and len(ok_rows(beside)):
        theirs = {int(r.cg): r.pairs / r.n for r in medians(beside).itertuples()
                  if r.shape == "ellipsoid" and r.search == "cells" and r.resolver == "yan2010"}
        lines.append("| ellipsoid, the paper code's beds | " + " | ".join(
            f"{theirs[c]:.2f}" if c in theirs else "–" for c in cgs) + " |")
    return lines


def _per_pair_block(get, groups, cgs, dagger) -> list[str]:
    """Table 4's second part: resolution time per candidate pair and per contact (us, cells search; the
    pairs and contacts are the step's mean), and the candidate pairs per body and the coordination (2 x
    particle contacts per body), so that a
    difference of packing between beds is not read as a difference of method."""
    lines = ["", "Resolution per candidate pair and per contact (µs, cells search), and the beds' candidate pairs "
             "per body and coordination (2 × particle contacts per body; wall contacts left out):", "",
             "| shape | resolver | per | " + " | ".join(f"CG {c:,}" for c in cgs) + " |",
             "|---|---|---|" + "---:|" * len(cgs)]
    for shape, resolver in groups:
        for per, count in (("candidate pair", "pairs"), ("contact", "contacts")):
            cells = []
            for c in cgs:
                r = get.get((shape, resolver, "cells", c))
                v = _ratio(getattr(r, "t_resolution", None), getattr(r, count, None))
                cells.append(("–" if v is None else f"{1e6 * v:.3g}") + dagger((shape, resolver, "cells", c)))
            lines.append(f"| {shape} | {resolver} | {per} | " + " | ".join(cells) + " |")
    for shape in sorted({s for s, _ in groups}, key=SHAPE_ORDER.get):
        resolver = next(rv for s, rv in groups if s == shape)
        for what, count, times in (("candidate pairs per body", "pairs", 1), ("coordination", "contacts", 2)):
            cells = []
            for c in cgs:
                r = get.get((shape, resolver, "cells", c))
                cells.append("–" if r is None else f"{times * getattr(r, count) / r.n:.2f}")
            lines.append(f"| {shape} | | {what} | " + " | ".join(cells) + " |")
    return lines


def _paper_resolver_rows(get, shape, search):
    res = paper.PAPER_RESOLVER[shape]
    return {c: r for (s, rv, se, c), r in get.items() if s == shape and rv == res and se == search}


def beds_used(rows: pd.DataFrame) -> str:
    """The beds rows ran on, in words: their protocol (bench/beds.py PROTOCOLS; rows that do not record it
    ran on protocol 1) and their seeds, by CG where they differ."""
    from ..bench.beds import PROTOCOLS

    rows = ok_rows(rows)
    protocol = rows["protocol"].fillna(1).astype(int) if "protocol" in rows.columns else pd.Series(1, rows.index)
    seed = rows["seed"].fillna(1).astype(int) if "seed" in rows.columns else pd.Series(1, rows.index)
    said = "; ".join(f"protocol {k}, {PROTOCOLS[k]}" for k in sorted(set(protocol)))
    by_cg = {int(c): tuple(sorted(set(g))) for c, g in seed.groupby(rows["cg"])}
    runs = []                                  # consecutive CGs with the same seeds
    for c in sorted(by_cg):
        if runs and runs[-1][1] == by_cg[c]:
            runs[-1][0].append(c)
        else:
            runs.append(([c], by_cg[c]))
    words = [f"seed{'s' if len(sd) > 1 else ''} {', '.join(map(str, sd))}"
             + (f" at CG {cs[0]:,}" + (f"–{cs[-1]:,}" if len(cs) > 1 else "") if len(runs) > 1 else "")
             for cs, sd in runs]
    return f"{said}; {'; '.join(words)}"


def machine_of(r) -> str:
    """A row's machine in words: host, CPU, and its cores, caches and memory bandwidth where it records them."""
    cores = f", {int(r['cores'])} cores" if "cores" in r and pd.notna(r["cores"]) else ""
    caches = f", {r['cpu_caches']}" if "cpu_caches" in r and pd.notna(r["cpu_caches"]) else ""
    bw = f", {r['mem_bw_gbs']:g} GB/s" if "mem_bw_gbs" in r and pd.notna(r["mem_bw_gbs"]) else ""
    return f"{r['host']} / {r['cpu']}{cores}{caches}{bw}"


PROVENANCE = ("version", "git", "host", "cpu", "timestamp", "sitting")   # io/meta.metadata's words


def _with_provenance(rows: pd.DataFrame) -> pd.DataFrame:
    """rows, with "unrecorded" in every provenance column they lack (rows built by hand, or by an old
    dembench): a table says where its rows come from, and says so when they do not."""
    missing = [c for c in PROVENANCE if c not in rows.columns]
    return rows.assign(**{c: "unrecorded" for c in missing}) if missing else rows


def _machine_key(rows: pd.DataFrame) -> pd.Series:
    return rows["host"].astype(str) + " / " + rows["cpu"].astype(str)


def split_by_machine(rows: pd.DataFrame) -> tuple[str, set]:
    """(the machine (host / CPU) most of the rows were measured on, the (shape, resolver, search, cg) points
    measured on another)."""
    rows = ok_rows(rows)
    key = _machine_key(rows)
    if key.nunique() <= 1:
        return (key.iloc[0] if len(key) else ""), set()
    main = key.value_counts().index[0]
    other = rows[key != main]
    return main, {(r.shape, r.resolver, r.search, int(r.cg)) for r in other.itertuples()}


def provenance(rows: pd.DataFrame) -> str:
    """Where and at what commit `rows` were measured, in words: "on <machine>, dembench <version> @ <commits>",
    a machine being its host, CPU, cores, caches and memory bandwidth where the rows record them. Rows of
    several machines are said to be so, with the (shape, resolver) groups each measured."""
    rows = ok_rows(rows)
    key = _machine_key(rows)
    commits = ", ".join(sorted(set(rows["git"].astype(str))))
    tail = f", dembench {rows.iloc[0]['version']} @ {commits}, {len(rows):,} rows, {sittings_words(rows)}"
    if key.nunique() == 1:
        return f"on {machine_of(rows.iloc[0])}{tail}"
    parts = []
    for _, grp in rows.groupby(key, sort=True):
        groups = sorted({f"{s} {r}" for s, r in zip(grp["shape"], grp["resolver"])}) if "resolver" in grp else []
        name = machine_of(grp.iloc[0])
        parts.append(f"{name} ({', '.join(groups)})" if groups else name)
    return f"on {key.nunique()} machines (not one: compare across them with care): {'; '.join(parts)}{tail}"


def sittings_words(rows: pd.DataFrame) -> str:
    """The sittings `rows` come from, in words: each recorded one by its start (UTC, to the minute); rows from
    before sittings were recorded counted by machine and commit (report/drift.sitting_of)."""
    from .drift import sitting_of

    labels = sorted(set(sitting_of(rows)))
    recorded = [x.split("/")[0][:16].replace("T", " ") for x in labels if not x.startswith("unrecorded")]
    unrecorded = len(labels) - len(recorded)
    parts = ([f"{len(recorded)} recorded ({', '.join(recorded)})"] if recorded else []) + (
        [f"{unrecorded} unrecorded (told apart by machine and commit only)"] if unrecorded else [])
    return f"{len(labels)} sitting{'s' if len(labels) != 1 else ''}: " + "; ".join(parts)


def _footer(rows: pd.DataFrame, extra: str = "") -> str:
    return (f"Measured {provenance(rows)}; medians over repeats, each point in its own process (one "
            "rank: plain Python; more: the venv's mpiexec, bound to cores)." + extra)


def scaling_table(k: int, rows: pd.DataFrame) -> str:
    """Table 6 (strong scaling, the `scaling = strong` rows) or 7 (weak) as Markdown."""
    from ..bench.scaling import replicated_flags, size_column, with_scaling

    mode = "strong" if k == 6 else "weak"
    rows = ok_rows(rows)
    if "ranks" in rows.columns and (rows["ranks"] > 1).any():
        rows = with_scaling(rows)
        rows = rows[rows["scaling"] == mode]
    if "ranks" not in rows.columns or not (rows["ranks"] > 1).any():
        raise ValueError(f"table = {k}: no {mode}-scaling rows (run `dembench sweep "
                         + ("--n 20000" if k == 6 else "--cg 2500") + " --ranks 1,2` first)")
    copies = replicated_flags(rows["replicated"]) if "replicated" in rows.columns else pd.Series(False, rows.index)
    if copies.nunique() > 1:
        raise ValueError(f"table = {k}: rows on beds deposited whole and on replicated ones: a table is built from "
                         "one kind (give --from a CSV of one)")
    size = size_column(mode)
    cols = ["t_step", "t_neighbor", "speedup", "efficiency", "overhead_pct", "halo_mean", "t_comm"]
    cols += ["pairs"] if "pairs" in rows.columns else []
    med = rows.groupby(["shape", "resolver", size, "ranks", "search"])[cols].median()
    reps = int(rows.groupby(["shape", "resolver", size, "ranks", "search"]).size().max())
    over = rows.groupby(["shape", "resolver", size, "ranks"])["oversubscribed"].any() \
        if "oversubscribed" in rows.columns else None
    lines = [f"**{TITLES[k]}**", ""]
    if k == 6:
        lines += ["| shape | resolver | n | ranks | CG | brute ms | cells ms | speedup brute | speedup cells | "
                  "efficiency brute | efficiency cells | overhead % brute | overhead % cells | brute / cells | "
                  "brute neighbor speedup (n²/p argument) | candidate pairs per body |",
                  "|---|---|---:|---:|---:|" + "---:|" * 11]
    else:
        lines += ["| shape | resolver | CG | ranks | n | brute ms | cells ms | efficiency brute | "
                  "efficiency cells | overhead % brute | overhead % cells | brute / cells | "
                  "throughput brute (particle-steps/s/rank) | throughput cells | candidate pairs per body |",
                  "|---|---|---:|---:|---:|" + "---:|" * 10]
    get = med.to_dict("index")
    f3 = (lambda v: "–" if v is None or v != v else f"{v:.3g}")
    f1 = (lambda v: "–" if v is None or v != v else f"{v:.1f}")
    groups = sorted({(s, r, z) for s, r, z, _, _ in get}, key=lambda g: (SHAPE_ORDER[g[0]], g[1], g[2]))
    for shape, resolver, z in groups:
        ranks = sorted({p for s, r, zz, p, _ in get if (s, r, zz) == (shape, resolver, z)})
        one_b = get.get((shape, resolver, z, 1, "brute"))
        for p in ranks:
            b, c = get.get((shape, resolver, z, p, "brute"), {}), get.get((shape, resolver, z, p, "cells"), {})
            tb, tc = b.get("t_step"), c.get("t_step")
            ratio = f3(_ratio(tb, tc))
            flag = " (oversubscribed)" if over is not None and over.get((shape, resolver, z, p), False) else ""
            n = z if k == 6 else z * p
            cg = z // p if k == 6 else z
            ms = [f3(1e3 * t) if t is not None else "–" for t in (tb, tc)]
            per_body = (c or b).get("pairs")
            per_body = "–" if per_body is None or per_body != per_body else f"{per_body / n:.2f}"
            if k == 6:
                argument = "–"
                if one_b and b and p > 1:
                    measured = one_b["t_neighbor"] / b["t_neighbor"]
                    own, halo = n / p, b["halo_mean"]
                    expected = n * (n - 1) / 2 / (own * (own - 1) / 2 + own * halo)
                    argument = f"{measured:.2f} ({expected:.2f})"
                lines.append(f"| {shape} | {resolver} | {n:,} | {p}{flag} | {cg:,} | {ms[0]} | {ms[1]} | "
                             f"{f3(b.get('speedup'))} | {f3(c.get('speedup'))} | {f3(b.get('efficiency'))} | "
                             f"{f3(c.get('efficiency'))} | {f1(b.get('overhead_pct'))} | "
                             f"{f1(c.get('overhead_pct'))} | {ratio} | {argument} | {per_body} |")
            else:
                thr = [f"{cg / t:,.0f}" if t else "–" for t in (tb, tc)]
                lines.append(f"| {shape} | {resolver} | {cg:,} | {p}{flag} | {n:,} | {ms[0]} | {ms[1]} | "
                             f"{f3(b.get('efficiency'))} | {f3(c.get('efficiency'))} | {f1(b.get('overhead_pct'))} | "
                             f"{f1(c.get('overhead_pct'))} | {ratio} | {thr[0]} | {thr[1]} | {per_body} |")
    if k == 6:
        note = (" Speedup = T(1) / T(p), efficiency = speedup / p, overhead % = 100 T_comm / T_step (halo "
                "refresh, migration and the waiting inside them, mean over ranks). Brute neighbor speedup: "
                "brute's neighbor-estimate speedup, measured, and in brackets the pair-count argument "
                "n(n-1)/2 / (k(k-1)/2 + k h) with k = n/p own and h halo rows per rank. Candidate pairs per "
                "body: the cells rows' (else brute's) bounding-sphere pairs over all ranks (a pair with a halo "
                "copy counted one half on each side) / n.")
        lines += ["", _footer(rows, f" Median of up to {reps} repeats." + note), "",
                  "The paper's Table 6 (1,000,000 ellipsoids, 16 ranks per node; wall seconds of the whole run; "
                  "speedup and efficiency relative to one node, as the paper gives them):",
                  "", "| nodes | ranks | CG | brute s | cells s | speedup brute | speedup cells | efficiency brute | "
                  "efficiency cells | brute / cells |", "|---:|---:|---:|" + "---:|" * 7]
        for r in paper.table(6).itertuples():
            lines.append(f"| {r.nodes} | {r.ranks:,} | {1_000_000 // r.ranks:,} | {r.wall_brute:,.1f} | "
                         f"{r.wall_cells:,.1f} | {r.speedup_brute:g} | {r.speedup_cells:g} | "
                         f"{r.efficiency_brute:g} | {r.efficiency_cells:g} | {r.wall_ratio:.2f} |")
    else:
        beds = (" Beds: p mirror copies of the settled CG bed side by side, one per rank's block (the same work on "
                "each rank; bench/beds.py replicated_bed)." if copies.any() else
                " Beds: a settled bed of CG p bodies for p ranks, each deposited whole (its packing and "
                "coordination differ from the CG bed's: bed_coordination in the rows).")
        note = (" Efficiency = T(CG, 1) / T(CG p, p); throughput = CG / T (particle-steps per second per "
                "rank); constant time per step means perfect weak scaling (the paper's Figs. 17-18). Candidate pairs "
                "per body: the cells rows' (else brute's) bounding-sphere pairs over all ranks / n." + beds)
        lines += ["", _footer(rows, f" Median of up to {reps} repeats." + note)]
    return "\n".join(lines)


def model_table6(model: pd.DataFrame, shape: str = "ellipsoid", resolver: str = "yan2010", n: int = 1_000_000) -> str:
    """Table 6 at the paper's scale from the performance model (model.csv of `dembench model`): per node
    count, predicted ms per step of brute and cells, speedup and efficiency relative to one node (as the
    paper gives them), the model's overhead % and brute / cells; beside the paper's brute / cells."""
    m = model[(model["shape"] == shape) & (model["resolver"] == resolver) & (model["n"] == n)]
    m = ok_rows(m[m["nodes"] >= 1])
    if m.empty:
        raise ValueError(f"model.csv: no valid rows for {shape} ({resolver}), n = {n:,}: run `dembench model`")
    t = m.pivot_table(index="nodes", columns="search", values=["t_step", "overhead_pct", "cg", "ranks"])
    ref = paper.table(6).set_index("nodes")
    first = t.index.min()
    lines = [f"**Table 6 (model): strong scaling of {n:,} {shape}s ({resolver}), 16 ranks per node**", "",
             "| nodes | ranks | CG | brute ms | cells ms | speedup brute | speedup cells | efficiency brute | "
             "efficiency cells | overhead % brute | overhead % cells | brute / cells | paper: brute / cells |",
             "|---:|---:|---:|" + "---:|" * 10]
    for nodes, r in t.iterrows():
        b, c = r[("t_step", "brute")], r[("t_step", "cells")]
        sb, sc = t.loc[first, ("t_step", "brute")] / b, t.loc[first, ("t_step", "cells")] / c
        rel = nodes / first
        theirs = ref.loc[nodes] if nodes in ref.index and n == 1_000_000 else None    # the paper ran 1M
        paper_ratio = f"{theirs.wall_ratio:.2f}" if theirs is not None else "–"
        lines.append(f"| {nodes:g} | {int(r[('ranks', 'cells')]):,} | {r[('cg', 'cells')]:,.0f} | {1e3 * b:,.3g} | "
                     f"{1e3 * c:,.3g} | {sb:.3g} | {sc:.3g} | {sb / rel:.3g} | {sc / rel:.3g} | "
                     f"{r[('overhead_pct', 'brute')]:.1f} | {r[('overhead_pct', 'cells')]:.1f} | {b / c:.2f} | "
                     f"{paper_ratio} |")
    r0 = model.iloc[0]
    lines += ["", f"Predicted by the performance model (dembench/model/, `dembench model`) from costs measured on "
              f"{r0.get('host', '?')} ({r0.get('cpu', '?')}), dembench {r0.get('version', '?')} @ {r0.get('git', '?')}; "
              "the paper's ratio from its Table 6 (wall seconds of the whole run)."]
    return "\n".join(lines)


def emulated_table6(rows: pd.DataFrame, model: pd.DataFrame | None = None, shape: str = "ellipsoid",
                    resolver: str = "yan2010", n: int = 1_000_000, network: str = "fdr") -> str:
    """Table 6 at the paper's scale from the emulation (emulated rows, bench/emulate.py; their P-rank steps by
    emulate.system_rows): per node count, the emulated ms per step of brute and cells (compute measured rank by rank, communication
    modelled on `network`), speedup and efficiency relative to one node, the modelled overhead %, brute /
    cells, the load imbalance; beside the paper's brute / cells (its Table 6 ran 10^6 ellipsoids) and the
    performance model's (model.csv)."""
    from ..bench.emulate import system_rows

    mine = rows[(rows["shape"] == shape) & (rows["resolver"] == resolver) & (rows["n"] == n)]
    s = system_rows(mine) if len(mine) else mine
    if s.empty:
        raise ValueError(f"no emulated rows for {n:,} {shape}s ({resolver}): run `make emulate`")
    t = s.pivot_table(index="nodes", columns="search", values=[f"t_step_{network}", f"overhead_pct_{network}",
                                                              "cg", "ranks", "imbalance_own", "sampled"])
    ref = paper.table(6).set_index("nodes")
    mod = None
    if model is not None and len(model):
        m = ok_rows(model[(model["shape"] == shape) & (model["resolver"] == resolver) & (model["n"] == n)])
        mod = m.pivot_table(index="nodes", columns="search", values="t_step") if len(m) else None
    first = t.index.min()
    label = {"fdr": "FDR InfiniBand between nodes", "here": "this machine's shared memory"}[network]
    lines = [f"**Table 6 (emulated): strong scaling of {n:,} {shape}s ({resolver}), 16 ranks per node; "
             f"compute measured rank by rank, communication modelled ({label})**", "",
             "| nodes | ranks | CG | brute ms | cells ms | speedup brute | speedup cells | efficiency brute | "
             "efficiency cells | overhead % brute (modelled) | overhead % cells (modelled) | brute / cells | "
             "imbalance (own rows) | paper: brute / cells | model: brute / cells |",
             "|---:|---:|---:|" + "---:|" * 12]

    def get(r, col, search):
        return r[(col, search)] if (col, search) in r.index else float("nan")

    for nodes, r in t.iterrows():
        b, c = get(r, f"t_step_{network}", "brute"), get(r, f"t_step_{network}", "cells")
        sb = get(t.loc[first], f"t_step_{network}", "brute") / b
        sc = get(t.loc[first], f"t_step_{network}", "cells") / c
        rel = nodes / first
        theirs = ref.loc[nodes] if nodes in ref.index and n == 1_000_000 and shape == "ellipsoid" else None
        paper_ratio = f"{theirs.wall_ratio:.2f}" if theirs is not None else "–"
        model_ratio = "–"
        if mod is not None and nodes in mod.index and {"brute", "cells"} <= set(mod.columns):
            model_ratio = f"{mod.loc[nodes, 'brute'] / mod.loc[nodes, 'cells']:.2f}"
        ranks = get(r, "ranks", "cells") if get(r, "ranks", "cells") == get(r, "ranks", "cells") else get(r, "ranks", "brute")
        cg = get(r, "cg", "cells") if get(r, "cg", "cells") == get(r, "cg", "cells") else get(r, "cg", "brute")
        lines.append(f"| {nodes:g} | {int(ranks):,} | {cg:,.0f} | {1e3 * b:,.4g} | {1e3 * c:,.4g} | {sb:.3g} | {sc:.3g} | "
                     f"{sb / rel:.3g} | {sc / rel:.3g} | {get(r, f'overhead_pct_{network}', 'brute'):.1f} | "
                     f"{get(r, f'overhead_pct_{network}', 'cells'):.1f} | {b / c:.2f} | "
                     f"{get(r, 'imbalance_own', 'cells'):.3f} | {paper_ratio} | {model_ratio} |")
    skipped = mine[mine["status"] == "infeasible"]
    if len(skipped):
        lines += ["", "Not run (no block grid leaves every block as thick as the border, the one-hop halo's need): "
                  + ", ".join(sorted({f"{int(r.ranks) // 16:g} nodes {r.search}" for r in skipped.itertuples()}))
                  + "."]
    measured = ok_rows(mine[mine["rank"] >= 0])
    lines += ["", "Emulated (bench/emulate.py, `make emulate`), not measured on that many ranks: each sampled rank's "
              "step measured on this machine's cores beside one other emulated rank, its halo held still; the P-rank "
              "step is the slowest sampled rank's compute plus its modelled halo refresh, plus the modelled "
              "allreduce (communication counted exactly, its time modelled). Speedup and efficiency against one "
              f"node (16 ranks), as the paper gives them. Emulated {provenance(measured)}."]
    return "\n".join(lines)

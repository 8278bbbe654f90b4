"""The paper's figures redrawn from measured tables, and the ones it lacked: each figure a pure function of
the result CSVs (no simulation is run), written as PNG deterministically (Agg, fixed fonts and sizes, no
timestamps in the file): the same CSVs give the same bytes.

    fig06_nsf                NSF vs CG, three shapes, brute and cells (the paper's Figs. 6 and 8)
    fig07_phase_shares       phase time shares at CG 2,000 per shape and search (Fig. 7)
    fig09_neighbor_time      neighbor-estimate time vs CG, ellipsoids and poly-ellipsoids (Fig. 9)
    fig10_resolution_time    contact-resolution time vs CG (Fig. 10)
    fig11_wall_vs_ranks      wall time per step vs ranks, log and log-log (Figs. 11-12)
    fig13_overhead           parallel overhead % vs ranks, by shape and by search (Figs. 13-14)
    fig15_speedup            speedup and efficiency vs ranks, with the ideal line (Figs. 15-16)
    fig17_weak_scaling       weak scaling: time per step and per-rank throughput vs ranks (Figs. 17-18)
    speed_accuracy           cost per candidate pair against energy error, per resolver (ours)
    resolver_pareto          cost against force error, and depth error against overlap, for every resolver
                             and its weaker variants (issue 10)
    timestep_accuracy        energy error against dt / dt_crit and against cost (issue 10)
    skin_rule                Verlet skin and rebuild rule against cost and missed contacts (issue 10)
    stability_map            outcome by shape, resolver and dt / dt_crit; resting pairs and beds by resolver
    impact_energy            energy change of elastic impacts by resolver, shape, pose and grain size
    representation_ladder    sphere / clumps / ellipsoid: contact error, and bulk error against cost
    fig11_emulated ... fig17_emulated_weak, cache_study
                             the paper's Figs. 11-18 at its scales by emulation, and the cache study
                             (report/emulated_figures.py)
    bed_<snapshot>           a picture of each snapshot under snapshots/ (render.py)

Every figure names the machine and the repeats it was measured with; error bars span the repeats (min to
max around the median). The performance model (issue 11) adds its curves to Figs. 11 and 15 by writing
`model.csv` beside the sweep CSVs (columns shape, resolver, search, ranks, t_step, speedup, efficiency);
until then they show the measured points only. Inputs named "?file" are optional.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from .. import paper
from ..io.atomic import atomic_write_bytes, atomic_write_text
from ..io.store import ok_rows

from .emulated_figures import FIGURES as EMULATED_FIGURES
from .palette import COLOR, RC, SHORT, png_bytes

SHAPES = paper.SHAPES
STYLE = {"brute": "-", "cells": "--"}
MARK = {"brute": "o", "cells": "s"}
PHASES = ("neighbor", "resolution", "force", "integrate")
RESOLVER_COLOR = {("ellipsoid", "support"): "#ff7f0e",      # the fast resolver beside the paper's (red, green)
                  ("poly-ellipsoid", "support"): "#bcbd22"}
PAPER_RESOLVER = paper.PAPER_RESOLVER
# the performance model's lines: thin, and never a measurement's style (solid brute, dashed cells); one per search
MODEL = {"brute": {"ls": "-.", "lw": 0.8, "alpha": 0.85}, "cells": {"ls": ":", "lw": 0.9, "alpha": 0.85}}
def stats(rows: pd.DataFrame, keys: list[str], value: str) -> pd.DataFrame:
    """Median, min and max of `value` over repeats per `keys`, and the repeat count."""
    g = ok_rows(rows).groupby(keys)[value]
    return pd.DataFrame({"median": g.median(), "lo": g.min(), "hi": g.max(), "repeats": g.size()}).reset_index()


def _footer(fig, rows: pd.DataFrame, repeats: int, extra: str = "", bars: bool = True):
    from .tables import provenance

    what = f"median of {repeats} repeats"
    if "seed" in rows.columns and rows["seed"].nunique() > 1:      # points on several bed seeds
        keys = [k for k in ("shape", "resolver", "search", "cg", "ranks", "n") if k in rows.columns]
        n = ok_rows(rows).groupby(keys).size()
        count = f"{n.min()}" if n.min() == n.max() else f"{n.min()}–{n.max()}"
        what = f"median of {count} rows per point (repeats × bed seeds)"
    fig.text(0.01, 0.005, f"measured {provenance(rows)}\n"
             f"{what}{', bars: min-max' if bars else ''}{extra}", fontsize=7, color="0.35",
             ha="left", va="bottom", wrap=True)


def _note(fig, rows: pd.DataFrame, text: str, sep: str = "\n"):
    """The footer of a study's figure: where its rows were measured (tables.provenance: several machines
    said so), then `text`."""
    from .tables import provenance

    fig.text(0.01, 0.005, f"measured {provenance(rows)}{sep}{text}", fontsize=7, color="0.35", ha="left",
             va="bottom")


def _color(shape: str, resolver: str) -> str:
    return RESOLVER_COLOR.get((shape, resolver), COLOR[shape])


def _errorbar(ax, x, s: pd.DataFrame, **kw):
    med = s["median"].to_numpy()
    err = np.vstack([med - s["lo"].to_numpy(), s["hi"].to_numpy() - med])
    kw = {"lw": 1.3, "ms": 4, **kw}
    ax.errorbar(x, med, yerr=err, capsize=2, **kw)


def _serial(rows: pd.DataFrame) -> pd.DataFrame:
    """One-rank rows with each shape's paper resolver, or (a shape without rows of it) its fast one: the
    drawn resolver is named wherever the figure names one (_serial_resolver)."""
    rows = ok_rows(rows)
    if "ranks" in rows.columns:
        rows = rows[rows["ranks"] == 1]
    return rows[rows["resolver"] == rows["shape"].map(_serial_resolver(rows))]


def _serial_resolver(rows: pd.DataFrame) -> dict:
    """shape -> the resolver its serial curves show: the paper's where rows of it exist, else `support`."""
    have = set(zip(rows["shape"], rows["resolver"]))
    return {shape: res if (shape, res) in have or shape == "sphere" else "support"
            for shape, res in PAPER_RESOLVER.items()}


# ---- serial: Figs. 6-10 ---------------------------------------------------------------------------------
def fig06_nsf(rows: pd.DataFrame):
    """Figs. 6 and 8: NSF (%) against CG per shape and search from the one-rank rows, beside the paper's Table 1."""
    import matplotlib.pyplot as plt

    drawn = _serial_resolver(ok_rows(rows))
    rows = _serial(rows)
    fig, ax = plt.subplots(figsize=(8.4, 4.4))
    s = stats(rows, ["shape", "search", "cg"], "nsf")
    for shape in SHAPES:
        for search in ("brute", "cells"):
            d = s[(s["shape"] == shape) & (s["search"] == search)]
            if d.empty:
                continue
            d = d.assign(median=100 * d["median"], lo=100 * d["lo"], hi=100 * d["hi"])
            _errorbar(ax, d["cg"], d, color=COLOR[shape], ls=STYLE[search], marker=MARK[search],
                      label=f"{shape} ({drawn[shape]}), {search}")
    t1 = paper.table(1)
    for (shape, search), d in t1.groupby(["shape", "search"]):
        ax.plot(d["cg"], 100 * d["nsf"], ls="none", marker=MARK[search], mfc="none", mec=COLOR[shape], ms=7,
                mew=1.0, label=f"paper: {shape}, {search}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    from matplotlib.ticker import NullFormatter

    ax.xaxis.set_minor_formatter(NullFormatter())       # a narrow CG range would label 2e2, 3e2, ... on top
    ax.set_xlabel("CG (particles per core)")
    ax.set_ylabel("NSF = T_neighbor / (T_neighbor + T_resolution)  (%)")
    ax.set_title("Neighbor search fraction vs granularity (paper Figs. 6, 8)")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), framealpha=0.9)
    _footer(fig, rows, int(s["repeats"].max()), "; hollow: the paper's Table 1 (its own resolvers)")
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    return fig


def fig07_phase_shares(rows: pd.DataFrame, cg: int = 2000):
    """Fig. 7: each phase's share of the median step at `cg` per shape and search, as pies, with the paper's
    shares (Tables 3-5) where it has that CG; ResultsError without one-rank rows there."""
    import matplotlib.pyplot as plt

    from ..io.store import ResultsError

    rows = _serial(rows)
    rows = rows[rows["cg"] == cg]
    if rows.empty:
        raise ResultsError(f"no one-rank rows at CG {cg:,}, the CG of Fig. 7's phase shares")
    fig, axes = plt.subplots(2, 3, figsize=(8.6, 5.6))
    colors = ["#4c72b0", "#dd8452", "#55a868", "#c44e52", "#bbbbbb"]
    reps = 1
    for col, shape in enumerate(SHAPES):
        for row, search in enumerate(("brute", "cells")):
            ax = axes[row, col]
            ax.grid(False)
            d = rows[(rows["shape"] == shape) & (rows["search"] == search)]
            if d.empty:
                ax.set_axis_off()
                continue
            reps = max(reps, len(d))
            med = d[[f"t_{p}" for p in PHASES] + ["t_step"]].median()
            parts = [med[f"t_{p}"] for p in PHASES]
            parts.append(max(med["t_step"] - sum(parts), 0.0))
            ax.pie(parts, colors=colors, startangle=90, counterclock=False,
                   autopct=lambda v: f"{v:.0f}%" if v >= 4 else "", pctdistance=0.72, textprops={"fontsize": 7})
            theirs = ""
            if cg in paper.CG_345:          # the paper's shares at this CG, derived from its Tables 3-5
                def t(k, col, shape=shape, search=search):
                    p = paper.table(k)
                    return float(p[(p["shape"] == shape) & (p["search"] == search) & (p["cg"] == cg)][col].iloc[0])
                whole = t(5, "t_step")
                theirs = (f"\npaper: search {100 * t(3, 't_neighbor') / whole:.0f}%, "
                          f"resolution {100 * t(4, 't_resolution') / whole:.0f}%")
            ax.set_title(f"{shape} ({d['resolver'].iloc[0]}), {search}\n{1e3 * med['t_step']:.3g} ms per step{theirs}",
                         fontsize=7.5)
    fig.legend(list(PHASES) + ["driver"], loc="upper center", ncol=5, frameon=False)
    fig.suptitle(f"Phase time shares at CG {cg:,} (paper Fig. 7)", y=0.93, fontsize=10)
    _footer(fig, rows, reps, "; shares of the median step; the paper's shares derived from its Tables 3-5 "
            "(neighbor and resolution over overall computation)", bars=False)
    fig.subplots_adjust(top=0.80, bottom=0.08, wspace=0.1, hspace=0.45)
    return fig


def _time_vs_cg(rows: pd.DataFrame, value: str, k: int, title: str, ylabel: str):
    import matplotlib.pyplot as plt

    from ..io.store import ResultsError

    rows = _serial(rows)
    shapes = [shape for shape in ("ellipsoid", "poly-ellipsoid") if (rows["shape"] == shape).any()]
    if not shapes:
        raise ResultsError("no one-rank ellipsoid or poly-ellipsoid rows (the paper's Figs. 9-10 have no spheres)")
    fig, axes = plt.subplots(1, len(shapes), figsize=(4.0 * len(shapes), 3.8), sharey=True, squeeze=False)
    axes = axes[0]
    t = paper.table(k)
    reps = 1
    for ax, shape in zip(axes, shapes):
        s = stats(rows[rows["shape"] == shape], ["search", "cg"], value)
        for search in ("brute", "cells"):
            d = s[s["search"] == search]
            if not d.empty:
                reps = max(reps, int(d["repeats"].max()))
                _errorbar(ax, d["cg"], d.assign(median=1e3 * d["median"], lo=1e3 * d["lo"], hi=1e3 * d["hi"]),
                          color=COLOR[shape], ls=STYLE[search], marker=MARK[search], label=f"{search} (here)")
            p = t[(t["shape"] == shape) & (t["search"] == search)]
            if not p.empty:
                ax.plot(p["cg"], 1e3 * p[value], ls=STYLE[search], color="0.5", marker=MARK[search], mfc="none",
                        ms=6, lw=0.9, label=f"{search} (paper)")
        ax.set_xscale("log")
        ax.set_yscale("log")
        from matplotlib.ticker import NullFormatter

        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.set_xlabel("CG (particles per core)")
        drawn = _serial_resolver(rows)[shape]
        ax.set_title(f"{shape} ({drawn}{'' if drawn == PAPER_RESOLVER[shape] else ': the paper method not measured yet'})",
                     fontsize=8)
        ax.legend(loc="upper left")
    axes[0].set_ylabel(ylabel)
    fig.suptitle(title, fontsize=10)
    _footer(fig, rows, reps, "; grey: the paper's (Xeon X5690, its own resolvers)")
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    return fig


def fig09_neighbor_time(rows: pd.DataFrame):
    """Fig. 9: neighbor-estimate time (ms per step) against CG, ellipsoids and poly-ellipsoids, beside the
    paper's Table 3."""
    return _time_vs_cg(rows, "t_neighbor", 3, "Neighbor-estimate time vs granularity (paper Fig. 9)",
                       "neighbor estimate (ms per step)")


def fig10_resolution_time(rows: pd.DataFrame):
    """Fig. 10: contact-resolution time (ms per step) against CG, ellipsoids and poly-ellipsoids, beside
    the paper's Table 4."""
    return _time_vs_cg(rows, "t_resolution", 4, "Contact-resolution time vs granularity (paper Fig. 10)",
                       "contact resolution (ms per step)")


# ---- parallel: Figs. 11-18 ------------------------------------------------------------------------------
def _parallel(rows: pd.DataFrame) -> pd.DataFrame:
    from ..bench.scaling import with_scaling

    return with_scaling(ok_rows(rows))


def _groups(rows: pd.DataFrame):
    """(shape, resolver) pairs present, shapes in order."""
    pairs = sorted({(s, r) for s, r in zip(rows["shape"], rows["resolver"])},
                   key=lambda g: (SHAPES.index(g[0]), g[1]))
    return pairs


def _model(model: pd.DataFrame | None, shape: str, resolver: str, search: str, column: str, n: int | None = None):
    """The performance model's curve (ranks, value) for one series at n particles, or None (model.csv of
    `dembench model`; its valid points)."""
    if model is None or model.empty:
        return None
    m = model[(model["shape"] == shape) & (model["resolver"] == resolver) & (model["search"] == search)]
    if n is not None and "n" in m.columns:
        m = m[m["n"] == n]
    if "status" in m.columns:
        m = ok_rows(m)
    return None if m.empty or column not in m.columns else (m["ranks"].to_numpy(), m[column].to_numpy())


def _model_ranks(model: pd.DataFrame | None, n: int) -> set:
    """The rank counts the model predicts at n particles (for the axes' ticks)."""
    if model is None or model.empty or "n" not in model.columns:
        return set()
    return set(ok_rows(model[model["n"] == n])["ranks"].astype(int))


def fig11_wall_vs_ranks(rows: pd.DataFrame, model: pd.DataFrame | None = None):
    """Figs. 11-12's analog: wall time per step (ms) against ranks of the strong-scaling rows, linear and
    log time, with the model's curves (model.csv) where given."""
    import matplotlib.pyplot as plt

    rows = _parallel(rows)
    fig, axes = plt.subplots(1, 2, figsize=(8.4, 5.0))
    reps = 1
    for shape, resolver in _groups(rows):
        for search in ("brute", "cells"):
            d = stats(rows[(rows["shape"] == shape) & (rows["resolver"] == resolver) & (rows["search"] == search)],
                      ["ranks"], "t_step")
            if d.empty:
                continue
            reps = max(reps, int(d["repeats"].max()))
            for ax in axes:
                _errorbar(ax, d["ranks"], d.assign(median=1e3 * d["median"], lo=1e3 * d["lo"], hi=1e3 * d["hi"]),
                          color=_color(shape, resolver), ls=STYLE[search], marker=MARK[search], ms=6.5, lw=1.8,
                          label=f"{shape} ({resolver}), {search}, measured" if ax is axes[0] else None)
                curve = _model(model, shape, resolver, search, "t_step", int(rows["n"].iloc[0]))
                if curve is not None:
                    ax.plot(curve[0], 1e3 * curve[1], color=_color(shape, resolver), **MODEL[search])
    ranks = sorted(set(rows["ranks"].unique()) | _model_ranks(model, int(rows["n"].iloc[0])))
    for ax, loglog in zip(axes, (False, True)):
        ax.set_xscale("log", base=2)
        ax.set_xticks(ranks, [str(r) for r in ranks])
        if loglog:
            ax.set_yscale("log")
        ax.set_xlabel("MPI ranks")
        ax.set_ylabel("wall time (ms per step)")
        ax.set_title("log ranks, log time" if loglog else "log ranks, linear time")
    n = int(rows["n"].iloc[0])
    _model_legend(axes[0], model)
    fig.legend(loc="lower center", bbox_to_anchor=(0.5, 0.1), ncol=3, frameon=False, fontsize=7)
    fig.suptitle(f"Strong scaling, {n:,} particles: wall time vs ranks (our analog of the paper's Figs. 11-12,\n"
                 "whose values are for 10^6 ellipsoids on up to 16,384 ranks: Table 6)", y=0.99, fontsize=9)
    _footer(fig, rows, reps, _MODEL_NOTE if model is not None and not model.empty else "")
    fig.tight_layout(rect=(0, 0.30, 1, 0.92))
    return fig


_MODEL_NOTE = "; points: measured; thin lines: the model (model.csv): beyond 2 ranks, extrapolation"


def _model_legend(ax, model):
    """A legend entry (collected by the figure's legend) telling the model's dotted lines from the points."""
    if model is not None and not model.empty:
        for search in ("brute", "cells"):
            ax.plot([], [], color="0.3", **MODEL[search], label=f"model, {search} (dembench model): a prediction")


def fig13_overhead(rows: pd.DataFrame):
    """Figs. 13-14's analog: overhead % (100 T_comm / T_step) on more than one rank, by shape (cells) and by
    search, as median bars spanning min to max."""
    import matplotlib.pyplot as plt

    rows = _parallel(rows)
    rows = rows[rows["ranks"] > 1]
    fig, axes = plt.subplots(1, 2, figsize=(11.0, 3.9), gridspec_kw={"width_ratios": (1.2, 2.4)})
    reps = 1
    labels, values, colors = [], [], []
    for shape, resolver in _groups(rows):
        d = rows[(rows["shape"] == shape) & (rows["resolver"] == resolver) & (rows["search"] == "cells")]
        if not d.empty:
            reps = max(reps, len(d))
            labels.append(f"{SHORT[shape]}\n{resolver}")
            values.append(d["overhead_pct"].agg(["median", "min", "max"]).to_numpy())
            colors.append(_color(shape, resolver))
    _bars(axes[0], labels, values, colors, fontsize=6)
    axes[0].set_title("by shape (cells)")
    labels, values, colors = [], [], []
    for shape, resolver in _groups(rows):
        for search in ("brute", "cells"):
            d = rows[(rows["shape"] == shape) & (rows["resolver"] == resolver) & (rows["search"] == search)]
            if not d.empty:
                labels.append(f"{SHORT[shape]}\n{resolver}\n{search}")
                values.append(d["overhead_pct"].agg(["median", "min", "max"]).to_numpy())
                colors.append(_color(shape, resolver) if search == "brute" else "0.6")
    _bars(axes[1], labels, values, colors, fontsize=6)
    axes[1].set_title("by search (grey: cells)")
    for ax in axes:
        ax.set_ylabel("overhead % (100 T_comm / T_step)")
    ranks = sorted(rows["ranks"].unique())
    fig.suptitle(f"Parallel overhead on {', '.join(map(str, ranks))} ranks, {int(rows['n'].iloc[0]):,} particles "
                 "(our analog of the paper's Figs. 13-14, whose values are not tabulated)", fontsize=9)
    _footer(fig, rows, reps)
    fig.tight_layout(rect=(0, 0.07, 1, 0.95))
    return fig


def _bars(ax, labels, values, colors, fontsize=7):
    x = np.arange(len(labels))
    v = np.array(values).reshape(-1, 3) if values else np.zeros((0, 3))
    ax.bar(x, v[:, 0], color=colors, yerr=np.vstack([v[:, 0] - v[:, 1], v[:, 2] - v[:, 0]]), capsize=2)
    ax.set_xticks(x, labels, fontsize=fontsize)
    ax.grid(axis="x", visible=False)


def fig15_speedup(rows: pd.DataFrame, model: pd.DataFrame | None = None):
    """Figs. 15-16's analog: speedup T(1) / T(p) and efficiency against ranks, with the ideal line and the
    model's curves where given."""
    import matplotlib.pyplot as plt

    rows = _parallel(rows)
    fig, axes = plt.subplots(1, 2, figsize=(8.4, 5.0))
    ranks = sorted(set(rows["ranks"].unique()) | _model_ranks(model, int(rows["n"].iloc[0])))
    reps = 1
    for shape, resolver in _groups(rows):
        for search in ("brute", "cells"):
            d = rows[(rows["shape"] == shape) & (rows["resolver"] == resolver) & (rows["search"] == search)]
            if d.empty:
                continue
            for ax, col in zip(axes, ("speedup", "efficiency")):
                s = stats(d, ["ranks"], col)
                reps = max(reps, int(s["repeats"].max()))
                _errorbar(ax, s["ranks"], s, color=_color(shape, resolver), ls=STYLE[search], marker=MARK[search],
                          ms=6.5, lw=1.8, label=f"{shape} ({resolver}), {search}, measured" if col == "speedup" else None)
                curve = _model(model, shape, resolver, search, col, int(rows["n"].iloc[0]))
                if curve is not None:
                    ax.plot(*curve, color=_color(shape, resolver), **MODEL[search])
    axes[0].plot(ranks, ranks, color="k", lw=0.8, label="ideal")
    axes[1].axhline(1.0, color="k", lw=0.8)
    for ax, name in zip(axes, ("speedup T(1) / T(p)", "efficiency speedup / p")):
        ax.set_xscale("log", base=2)
        ax.set_xticks(ranks, [str(r) for r in ranks])
        ax.set_xlabel("MPI ranks")
        ax.set_ylabel(name)
    _model_legend(axes[0], model)
    fig.legend(loc="lower center", bbox_to_anchor=(0.5, 0.1), ncol=3, frameon=False, fontsize=7)
    fig.suptitle(f"Strong scaling, {int(rows['n'].iloc[0]):,} particles: speedup and efficiency (our analog of the "
                 "paper's Figs. 15-16,\nwhose values are for 10^6 ellipsoids on up to 16,384 ranks: Table 6)", y=0.99,
                 fontsize=9)
    _footer(fig, rows, reps, _MODEL_NOTE if model is not None and not model.empty else "")
    fig.tight_layout(rect=(0, 0.30, 1, 0.92))
    return fig


def fig17_weak_scaling(rows: pd.DataFrame):
    """Figs. 17-18 from the replicated weak-scaling study (one mirror copy of the CG bed per rank: the same work
    on every rank): each series' step on P ranks over its step on one, with the bootstrap 95% interval of that
    ratio (report/intervals.py), on a linear axis; the band is the report's "flat" (within ±10% of 1)."""
    import matplotlib.pyplot as plt

    from .intervals import ratio_interval
    from .words import LEVEL

    rows = ok_rows(rows)
    fig, ax = plt.subplots(figsize=(7.6, 4.2))
    ranks = sorted(rows["ranks"].unique())
    series = sorted({(s, c, se) for s, c, se in zip(rows["shape"], rows["cg"], rows["search"])},
                    key=lambda g: (SHAPES.index(g[0]), g[1], g[2]))
    ax.axhspan(1 - LEVEL, 1 + LEVEL, color="0.9", zorder=0, label=f"within ±{LEVEL:.0%} of 1 (\"flat\")")
    ax.axhline(1.0, color="0.5", lw=0.8, zorder=1)
    offsets = np.linspace(-0.12, 0.12, max(len(series), 1))
    reps = 1
    for (shape, cg, search), dx in zip(series, offsets):
        d = rows[(rows["shape"] == shape) & (rows["cg"] == cg) & (rows["search"] == search)]
        one = d[d["ranks"] == ranks[0]]
        if one.empty:
            continue
        pts = []
        for p in ranks:
            mine = d[d["ranks"] == p]
            if len(mine):
                r, lo, hi = ratio_interval(mine, one, "t_step")
                pts.append((p, r, lo, hi))
                reps = max(reps, len(mine))
        x = np.array([p for p, *_ in pts], dtype=float) + dx
        r = np.array([v for _, v, _, _ in pts])
        err = np.array([[v - lo for _, v, lo, _ in pts], [hi - v for _, v, _, hi in pts]])
        ax.errorbar(x, r, yerr=err, color=COLOR[shape], ls=STYLE[search], marker=MARK[search], capsize=3,
                    mfc=COLOR[shape] if cg == rows["cg"].max() else "white", label=f"{shape}, CG {cg:,}, {search}")
    ax.set_xticks(ranks, [str(r) for r in ranks])
    ax.set_xlabel("MPI ranks (one copy of the CG bed a rank)")
    ax.set_ylabel("step time / its time on 1 rank")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, frameon=False)
    fig.suptitle("Weak scaling at fixed CG (paper Figs. 17-18), measured: step on P ranks over 1 rank", fontsize=10)
    _footer(fig, rows, reps, "; bars: bootstrap 95% intervals of the ratio; filled: the coarse CG", bars=False)
    fig.tight_layout(rect=(0, 0.08, 1, 0.95))
    return fig


# ---- ours: speed against accuracy -------------------------------------------------------------------------
def speed_accuracy(cost: pd.DataFrame, drift: pd.DataFrame):
    """µs per candidate pair (resolver_cost.csv, the largest CG) against the relative energy change of an
    elastic ellipsoid gas (energy_drift.csv), per resolver: the accuracy axis issue 10 widens."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.0, 4.2))
    cg = cost["cg"].max()
    c = cost[(cost["cg"] == cg) & (cost["shape"] == "ellipsoid")]
    c = c[c["start"] == "cold"]                      # like for like: every resolver from a cold start
    gas = drift[drift["scene"].str.contains("gas")]
    for _, r in c.iterrows():
        d = gas[gas["resolver"] == r["resolver"]]
        if d.empty:
            continue
        err = abs(float(d["relative_energy_change"].iloc[0]))
        ax.plot(r["us_per_pair"], err, "o", color=COLOR["ellipsoid"] if r["resolver"] == "support" else "0.3",
                ms=8)
        ax.annotate(f"{r['resolver']} ({r['start']} start)\n{r['us_per_pair']:.2f} µs, {err:.1e}",
                    (r["us_per_pair"], err), textcoords="offset points", xytext=(8, -4), fontsize=8)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(0.1, 30)
    ax.set_ylim(1e-7, 1)
    ax.set_xlabel("cost per candidate pair (µs), settled ellipsoid bed")
    ax.set_ylabel("|relative energy change|, elastic ellipsoid gas")
    ax.set_title("Speed against accuracy, ellipsoid resolvers, cold starts (lower left is better)")
    steps = int(gas["steps"].iloc[0]) if len(gas) else 0
    _footer(fig, pd.concat([cost.iloc[:1], drift.iloc[:1]]).ffill(), int(c["repeats"].max()) if len(c) else 1,
            f"; energy over {steps:,} steps of a frictionless elastic gas", bars=False)
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    return fig


VARIANT_STYLE = {"yan2010": ("#d62728", "o"), "yan2010+paper-thresholds": ("#8c564b", "v"),
                 "yan2010-f32": ("#e377c2", "X"), "support": ("#ff7f0e", "s"), "support-few": ("#bcbd22", "^"),
                 "support-plain": ("#17becf", "D")}


def resolver_pareto(accuracy: pd.DataFrame, cost: pd.DataFrame, resting=(1e-6, 1e-2)):
    """One Pareto chart per shape: cost per candidate pair (the settled bed of that shape,
    resolver_cost.csv, largest CG) against the worst normal-force error over the poses of
    resolver_accuracy.csv with overlaps in `resting` (of the smallest semi-axis; a missed contact counts
    1): ellipsoids (every resolver) and poly-ellipsoids (the support family). Right: the worst depth
    error of each resolver against the overlap (solid: ellipsoid poses, dashed: poly-ellipsoid poses)."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(13.2, 5.0))
    cg = cost["cg"].max()
    poly_pose = accuracy["pair"].astype(str).str.startswith("poly")
    band = (accuracy["overlap"] >= resting[0]) & (accuracy["overlap"] <= resting[1])
    for ax, shape, poses, title in ((axes[0], "ellipsoid", ~poly_pose, "Ellipsoids"),
                                    (axes[1], "poly-ellipsoid", poly_pose, "Poly-ellipsoids")):
        c = cost[(cost["shape"] == shape) & (cost["cg"] == cg)]
        c = c[~((c["resolver"] == "support") & (c["start"] == "cold"))].set_index("resolver")["us_per_pair"]
        worst = accuracy[band & poses].groupby("resolver")["force_error"].max()
        for name, (color, marker) in VARIANT_STYLE.items():
            if name in c.index and name in worst.index:       # hollow and smaller where two may coincide
                hollow = name in ("support-plain", "support-few", "yan2010-f32")
                ax.plot(c[name], max(worst[name], 1e-16), marker=marker, color=color, ms=7 if hollow else 11,
                        mfc="none" if hollow else color, mew=1.6, ls="none", label=name)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlim(0.2, 20)
        ax.set_xlabel(f"cost per candidate pair (µs), settled bed of {cg:,}")
        decade = lambda v: f"$10^{{{int(round(np.log10(v)))}}}$"
        ax.set_ylabel(f"worst normal-force error, overlaps {decade(resting[0])}–{decade(resting[1])}")
        ax.set_title(f"{title}: speed against accuracy", fontsize=10)
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=3, fontsize=7, frameon=False)
    ax = axes[2]
    for poses, ls in ((~poly_pose, "-"), (poly_pose, "--")):
        curve = accuracy[poses].groupby(["resolver", "overlap"])["depth_error"].max().reset_index()
        for name, (color, marker) in VARIANT_STYLE.items():
            d = curve[curve["resolver"] == name]
            if not d.empty:
                ax.plot(d["overlap"], np.maximum(d["depth_error"], 1e-16), marker=marker, color=color, ms=4, lw=1.1,
                        ls=ls, label=name if ls == "-" else None)
    ax.axhline(1.0, color="k", lw=0.6, ls=":")
    ax.text(2e-4, 1.6, "missed or 100% off", fontsize=7)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("overlap / smallest semi-axis of the pair")
    ax.set_ylabel("worst relative depth error")
    ax.set_title("Where each resolver fails (dashed: poly)", fontsize=10)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=3, fontsize=6, frameon=False)
    n_pairs = accuracy[~poly_pose].groupby(["pair", "seed"]).ngroups
    n_poly = accuracy[poly_pose].groupby(["pair", "seed"]).ngroups
    _note(fig, accuracy, f"accuracy: {n_pairs} ellipsoid poses (1:0.8:0.6, disks 1:1:0.1, needles 1:0.1:0.1, needle-disk) and "
          f"{n_poly} poly-ellipsoid poses x {accuracy['overlap'].nunique()} overlaps against 50-digit references; "
          f"cost: min of {int(cost['repeats'].max())} repeats; support-few measured from cold starts")
    fig.tight_layout(rect=(0, 0.1, 1, 1))
    return fig


def timestep_accuracy(rows: pd.DataFrame):
    """Energy error of the elastic gas (timestep.csv) against dt / dt_crit, and against the wall time per
    simulated second: the time step's speed-accuracy trade; runs stopped by a guard are marked at the top."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(9.6, 4.2))
    colors = {"ellipsoid 1:0.8:0.6": COLOR["ellipsoid"], "disk 1:1:0.2": "#9467bd"}
    styles = {"support": ("-", "s"), "yan2010": ("--", "o")}
    top = 1.0
    for (shape, resolver), d in rows.groupby(["shape", "resolver"], sort=True):
        d = d.sort_values("dt_fraction")
        ok = ok_rows(d)
        bad = d[d["status"] != "ok"]
        ls, marker = styles.get(resolver, (":", "^"))
        color = colors.get(shape, "0.3")
        err = np.maximum(ok["relative_energy_change"].abs(), 1e-12)
        axes[0].plot(ok["dt_fraction"], err, ls=ls, marker=marker, color=color, ms=4, label=f"{shape}, {resolver}")
        axes[1].plot(ok["wall_per_sim_second"], err, ls=ls, marker=marker, color=color, ms=4)
        if len(bad):
            axes[0].plot(bad["dt_fraction"], [top] * len(bad), ls="none", marker="x", color=color, ms=9, mew=2)
    axes[0].axvline(1.0, color="k", lw=0.6, ls=":")
    axes[0].set_xlabel("dt / dt_crit (dotted: the engine's critical step)")
    axes[1].set_xlabel("wall seconds per simulated second (200 bodies, one core)")
    for ax in axes:
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_ylabel("|relative energy change| over 2 ms")
    axes[0].set_title("Energy error against the time step (x: stopped by a guard)")
    axes[1].set_title("... against its cost")
    axes[0].legend(loc="lower right", fontsize=7)
    _note(fig, rows, "elastic, frictionless gas of 200 bodies, 1 m/s, no gravity; one run per point")
    fig.tight_layout(rect=(0, 0.08, 1, 1))
    return fig


OUTCOME_COLOR = {"at rest": "#2ca02c", "settled": "#2ca02c", "slides": "#ff7f0e", "chatter": "#ff7f0e",
                 "boils": "#ff7f0e", "contact lost": "#d62728", "falls through": "#7f0000", "explodes": "#7f0000",
                 "stopped": "#7f0000"}


def stability_map(rows: pd.DataFrame, resting: pd.DataFrame | None = None, beds: pd.DataFrame | None = None):
    """The stability map as far as measured. Top: for each shape x resolver and dt / dt_crit, the energy
    error of an elastic gas (timestep.csv) as a colour, the runs a guard stopped marked with its reason.
    Bottom (resting.csv and bed_stability.csv, when present): whether a body resting on another, and a
    settled bed, stay at rest, by shape, grain size (the overlap scale), distance from the origin and
    resolver."""
    import matplotlib.pyplot as plt

    keys = sorted({(sh, r) for sh, r in zip(rows["shape"], rows["resolver"])})
    fracs = sorted(rows["dt_fraction"].unique())
    grid = np.full((len(keys), len(fracs)), np.nan)
    cases = []          # bottom rows: (label, {resolver: (outcome, overlap or nan)})
    if resting is not None and len(resting):
        for (shape, size, off), d in resting.groupby(["shape", "size", "offset"], sort=False):
            cases.append((f"{shape}, {1e3 * size:g} mm, {100 * off:g} cm off",
                          {r["resolver"]: (r["outcome"], r["overlap"]) for _, r in d.iterrows()}))
    if beds is not None and len(beds):
        for (shape, n, off), d in beds.groupby(["shape", "n", "offset"], sort=False):
            cases.append((f"bed of {n} {shape}s, {100 * off:g} cm off",
                          {r["resolver"]: (r["outcome"], np.nan) for _, r in d.iterrows()}))
    if cases:
        fig, (ax, ax2) = plt.subplots(2, 1, figsize=(8.4, 0.6 * len(keys) + 0.32 * len(cases) + 3.2),
                                      gridspec_kw={"height_ratios": [len(keys) + 1, 0.5 * len(cases) + 1]})
    else:
        fig, ax = plt.subplots(figsize=(8.4, 0.6 * len(keys) + 2.2))
        ax2 = None
    for a, (shape, resolver) in enumerate(keys):
        for b, f in enumerate(fracs):
            d = rows[(rows["shape"] == shape) & (rows["resolver"] == resolver) & (rows["dt_fraction"] == f)]
            if d.empty:
                continue
            r = d.iloc[0]
            if r["status"] == "ok":
                grid[a, b] = np.log10(max(abs(r["relative_energy_change"]), 1e-12))
            else:
                why = "energy" if "energy" in r["reason"] else "overlap" if "overlap" in r["reason"] else "NaN"
                ax.text(b, a, f"x\n{why}", ha="center", va="center", fontsize=7, color="k")
    im = ax.imshow(grid, cmap="viridis", vmin=-9, vmax=0, aspect="auto")
    ax.set_xticks(range(len(fracs)), [f"{f:g}" for f in fracs])
    ax.set_yticks(range(len(keys)), [f"{sh}, {r}" for sh, r in keys])
    ax.set_xlabel("dt / dt_crit")
    ax.grid(False)
    fig.colorbar(im, ax=ax, label="log10 |relative energy change| over 2 ms", shrink=0.9)
    ax.set_title("Elastic gases, 200 bodies at 1 m/s: energy error (x: stopped by the named guard;\n"
                 "a white cell without an x: not run at that dt)", fontsize=9)
    if ax2 is not None:
        resolvers = list(dict.fromkeys(r for _, cells in cases for r in cells))
        for a, (_, cells) in enumerate(cases):
            for b, res in enumerate(resolvers):
                if res not in cells:
                    continue
                out, overlap = cells[res]
                ax2.add_patch(plt.Rectangle((b - 0.5, a - 0.5), 1, 1, color=OUTCOME_COLOR.get(out, "0.7")))
                note = f" {overlap:.0e}" if out == "at rest" and overlap == overlap else ""
                ax2.text(b, a, out + note, ha="center", va="center", fontsize=6, color="w")
        ax2.set_xlim(-0.5, len(resolvers) - 0.5)
        ax2.set_ylim(len(cases) - 0.5, -0.5)
        ax2.set_xticks(range(len(resolvers)), resolvers, fontsize=7)
        ax2.set_yticks(range(len(cases)), [label for label, _ in cases], fontsize=6)
        ax2.grid(False)
        ax2.set_title("At rest? A body on another (overlap at rest / smallest semi-axis), and settled beds",
                      fontsize=9)
    _note(fig, rows, "restitution 1, friction 0 (gases), 0.5 and 0.5 (resting); one run per cell", sep="; ")
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    return fig


def impact_energy(rows: pd.DataFrame):
    """Elastic frictionless impacts (impact.csv): the energy change of each impact by resolver, coloured by
    shape, marker by pose (random / near-parallel), hollow for the 10 µm grains; impacts a guard stopped
    are drawn at the top, missed ones at the bottom."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(9.6, 4.6))
    resolvers = list(dict.fromkeys(rows["resolver"]))
    shapes = list(dict.fromkeys(rows["shape"]))
    palette = [COLOR["ellipsoid"], "#9467bd", "#8c564b", "#17becf"]
    markers = {"random": "o", "parallel": "s"}
    top, floor = 1e3, 1e-9
    for b, res in enumerate(resolvers):
        for k, shape in enumerate(shapes):
            for pose, marker in markers.items():
                d = rows[(rows["resolver"] == res) & (rows["shape"] == shape) & (rows["pose"] == pose)]
                if d.empty:
                    continue
                x = b + 0.16 * (k - (len(shapes) - 1) / 2) + (0.04 if pose == "parallel" else -0.04)
                y = np.where(d["outcome"] == "stopped", top,
                             np.where(d["outcome"] == "missed", floor,
                                      np.clip(d["energy_change"].abs().fillna(top), floor, top)))
                small = d["size"] < 1e-4
                color = palette[k % len(palette)]
                ax.scatter(np.full(int((~small).sum()), x), y[~small.to_numpy()], marker=marker, color=color, s=18,
                           label=f"{shape}, {pose}" if b == 0 else None)
                ax.scatter(np.full(int(small.sum()), x), y[small.to_numpy()], marker=marker, facecolors="none",
                           edgecolors=color, s=18)
    ax.axhline(1e-3, color="k", lw=0.6, ls=":")
    ax.set_yscale("log")
    ax.set_ylim(floor / 3, top * 3)
    ax.set_xticks(range(len(resolvers)), resolvers, fontsize=8)
    ax.set_ylabel("|kinetic energy change| over the impact")
    ax.set_title("Elastic impacts: energy kept? (dotted: 1e-3; top row: stopped by the energy guard; "
                 "hollow: 10 µm grains)", fontsize=9)
    ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.0, 0.5))
    _note(fig, rows, "two bodies, 1 m/s and 1 cm/s, restitution 1, friction 0, 0.2 dt_crit; one impact per point", sep="; ")
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    return fig


def representation_ladder(rows: pd.DataFrame):
    """The shape representation ladder (representation.csv): left, contact force and torque error at a
    matched overlap against the ellipsoid, by representation; right, each bulk outcome's error against
    the ellipsoid's (packing fraction, coordination number, angle of repose) against the cost per step
    per grain of the representation's settled bed."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10.4, 4.4))
    order = list(dict.fromkeys(rows["representation"]))
    con = rows[(rows["part"] == "contacts") & rows["overlap"].astype(str).str.startswith("matched")]
    con = con.set_index("representation").reindex([r for r in order if r in set(con["representation"])])
    xs = np.arange(len(con))
    for col, label, color in (("force_error", "force", "#1f77b4"), ("torque_error", "torque", "#d62728")):
        med, p90 = con[f"{col}_median"].to_numpy(float), con[f"{col}_p90"].to_numpy(float)
        axes[0].bar(xs + (-0.2 if label == "force" else 0.2), med, width=0.38, color=color, alpha=0.8,
                    label=f"{label}: median (bar), 90th percentile (tick)")
        axes[0].plot(xs + (-0.2 if label == "force" else 0.2), p90, ls="none", marker="_", ms=14, color="k")
    axes[0].set_xticks(xs, con.index, rotation=30, ha="right", fontsize=8)
    axes[0].set_ylabel("error against the ellipsoid, same contacts, matched overlap")
    axes[0].set_title("Per contact", fontsize=10)
    axes[0].legend(fontsize=7)
    bed = rows[rows["part"] == "bed"].set_index("representation")
    heap = rows[rows["part"] == "heap"].set_index("representation")
    if "ellipsoid" in bed.index:
        ref = bed.loc["ellipsoid"]
        markers = {"packing_fraction": ("o", "packing fraction"), "coordination": ("s", "coordination number")}
        for col, (marker, label) in markers.items():
            err = (bed[col] / ref[col] - 1.0).abs()
            axes[1].plot(1e6 * bed["t_step_per_grain"], np.maximum(err, 1e-4), ls="none", marker=marker, ms=6,
                         label=label)
        if "ellipsoid" in heap.index and heap["angle_of_repose"].notna().any():
            err = (heap["angle_of_repose"] / heap.loc["ellipsoid", "angle_of_repose"] - 1.0).abs()
            cost = 1e6 * bed["t_step_per_grain"].reindex(err.index)
            axes[1].plot(cost, np.maximum(err, 1e-4), ls="none", marker="^", ms=6, label="angle of repose")
        for k, (rep, r) in enumerate(bed.sort_values("t_step_per_grain").iterrows()):
            axes[1].annotate(rep, (1e6 * r["t_step_per_grain"], 1e-4), xytext=(0, 4 + 28 * (k % 2)),
                             textcoords="offset points", fontsize=6, rotation=90, va="bottom", ha="center",
                             color="0.4")
        axes[1].set_xscale("log")
        axes[1].set_yscale("log")
        from matplotlib.ticker import NullFormatter

        axes[1].xaxis.set_minor_formatter(NullFormatter())       # 3e1 and 4e1 would collide
        axes[1].yaxis.set_minor_formatter(NullFormatter())
        axes[1].set_xlabel("cost: wall µs per step per grain, settled bed of 500 (one core)")
        axes[1].set_ylabel("|relative error| against the ellipsoid (floor 1e-4)")
        axes[1].set_title("Bulk outcome against cost", fontsize=10)
        axes[1].legend(fontsize=7)
    _note(fig, rows, "grains 1.2 x 0.96 x 0.72 mm +- 1/6; clumps of k spheres fitted inside; one run per point", sep="; ")
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    return fig


def skin_rule(rows: pd.DataFrame):
    """Verlet skin and rebuild rule (skin.csv): time per step against the skin for each rule beside link
    cells without a list, and the contacts each missed (runs a missed contact ended are marked x)."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(9.6, 4.0))
    cells = rows[rows["search"] == "cells"]
    v = rows[rows["search"] == "verlet"]
    rules = list(dict.fromkeys(v["rule"]))
    palette = ["#ff7f0e", "#1f77b4", "#2ca02c", "#9467bd", "#8c564b"]
    for color, rule in zip(palette, rules):
        d = v[v["rule"] == rule].sort_values("skin_fraction")
        label = "displacement rule (dembench)" if rule == "displacement" else f"rebuild {rule} steps"
        axes[0].plot(d["skin_fraction"], 1e6 * d["t_step"], marker="o", color=color, label=label)
        bad = d[d["status"] != "ok"]
        axes[0].plot(bad["skin_fraction"], 1e6 * bad["t_step"], ls="none", marker="x", color="k", ms=9, mew=2)
        per = 1000.0 * d["missed"] / d["steps"].clip(lower=1)
        axes[1].plot(d["skin_fraction"], np.maximum(per, 1e-2), marker="o", color=color, label=label)
    if len(cells):
        axes[0].axhline(1e6 * cells["t_step"].iloc[0], color="0.4", ls="--", lw=1, label="cells, no list")
    axes[0].set_ylabel("time per step (µs)")
    axes[0].set_title("Cost (x: stopped by the overlap guard)")
    axes[1].set_ylabel("missed contacts per 1,000 steps")
    axes[1].set_yscale("log")
    axes[1].set_ylim(5e-3, 1e3)
    axes[1].text(0.05, 1.3e-2, "none missed", fontsize=7, color="0.3")
    axes[1].set_title("Contacts the list did not return")
    skins = sorted(v["skin_fraction"].unique())
    for ax in axes:
        ax.set_xscale("log")
        ax.set_xticks(skins, [f"{k:g}" for k in skins])
        ax.minorticks_off()
        ax.set_xlabel("skin / largest radius")
    axes[0].legend(fontsize=7, loc="upper right")
    r = rows.iloc[0]
    _note(fig, rows, f"{int(r['n']):,} spheres in a rapid flow (5 m/s), {int(rows['steps'].max()):,} steps at 0.2 dt_crit; "
          "one run per point")
    fig.tight_layout(rect=(0, 0.08, 1, 1))
    return fig


# ---- the registry and the writer ----------------------------------------------------------------------------
FIGURES = (
    ("fig06_nsf", ("paper_serial.csv",), fig06_nsf),
    ("fig07_phase_shares", ("paper_serial.csv",), fig07_phase_shares),
    ("fig09_neighbor_time", ("paper_serial.csv",), fig09_neighbor_time),
    ("fig10_resolution_time", ("paper_serial.csv",), fig10_resolution_time),
    ("fig11_wall_vs_ranks", ("parallel_strong.csv", "?model.csv"), fig11_wall_vs_ranks),
    ("fig13_overhead", ("parallel_strong.csv",), fig13_overhead),
    ("fig15_speedup", ("parallel_strong.csv", "?model.csv"), fig15_speedup),
    ("fig17_weak_scaling", ("parallel_weak_replicated.csv",), fig17_weak_scaling),
    ("speed_accuracy", ("resolver_cost.csv", "energy_drift.csv"), speed_accuracy),
    ("resolver_pareto", ("resolver_accuracy.csv", "resolver_cost.csv"), resolver_pareto),
    ("timestep_accuracy", ("timestep.csv",), timestep_accuracy),
    ("skin_rule", ("skin.csv",), skin_rule),
    ("stability_map", ("timestep.csv", "?resting.csv", "?bed_stability.csv"), stability_map),
    ("impact_energy", ("impact.csv",), impact_energy),
    ("representation_ladder", ("representation.csv",), representation_ladder),
) + tuple(EMULATED_FIGURES)


def label_overlaps(fig, slack: float = 1.0) -> list[tuple[str, str]]:
    """Pairs of the figure's visible, non-empty texts (titles, labels, tick labels, legend entries, notes)
    whose boxes overlap by more than `slack` pixels each way, drawn as the PNG will be."""
    from matplotlib.text import Text

    fig.draw_without_rendering()               # the layout and the texts' extents, no pixels
    renderer = fig.canvas.get_renderer()
    ticks, drawn = set(), []                   # tick labels: only those of ticks inside the view, as drawn
    for ax in fig.axes:
        if ax.name == "3d":                    # a bed picture: matplotlib lays out its projected axes' labels
            ticks.update(id(t) for t in ax.findobj(Text))
            continue
        for axis in (ax.xaxis, ax.yaxis):
            lo, hi = sorted(axis.get_view_interval())
            span = (hi - lo) * 1e-9
            for tick in axis.get_major_ticks() + axis.get_minor_ticks():
                for label in (tick.label1, tick.label2):
                    ticks.add(id(label))
                    if lo - span <= tick.get_loc() <= hi + span and tick.get_visible():
                        drawn.append(label)
    texts = [t for t in fig.findobj(Text) if id(t) not in ticks] + drawn
    boxes = []
    for t in texts:
        if t.get_visible() and t.get_text().strip() and t.get_alpha() != 0:
            b = t.get_window_extent(renderer)
            if b.width > 0 and b.height > 0:
                boxes.append((t.get_text().strip(), b))
    out = []
    for i, (ta, a) in enumerate(boxes):
        for tb, b in boxes[i + 1:]:
            w = min(a.x1, b.x1) - max(a.x0, b.x0)
            h = min(a.y1, b.y1) - max(a.y0, b.y0)
            if w > slack and h > slack:
                out.append((ta, tb))
    return out


def mixed_beds(rows: pd.DataFrame | None) -> str:
    """What sets rows apart that one curve must not pool, in words: beds of several protocols (bench/beds.py)
    or weak-scaling beds both deposited whole and replicated; empty when the rows are of one kind."""
    if rows is None or not len(rows):
        return ""
    said = []
    if "protocol" in rows.columns and rows["protocol"].fillna(1).nunique() > 1:
        said.append("beds of protocols " + ", ".join(str(int(v)) for v in sorted(rows["protocol"].fillna(1).unique())))
    if "replicated" in rows.columns:
        from ..bench.scaling import replicated_flags

        many = rows[rows["ranks"] > 1] if "ranks" in rows.columns else rows   # one rank: the same bed either way
        if replicated_flags(many["replicated"]).nunique() > 1:
            said.append("weak-scaling beds deposited whole and replicated")
    return " and ".join(said)


def _drawn(name, draw, tables, files):
    """(out name, PNG bytes, its texts) of one figure; rows it cannot be drawn from raise ResultsError naming the files,
    and so do rows of two kinds of bed (mixed_beds)."""
    import matplotlib.pyplot as plt

    from ..io.store import ResultsError

    mixed = "; ".join(filter(None, map(mixed_beds, tables)))
    if mixed:
        raise ResultsError(f"{', '.join(map(str, files))}: figure {name}: rows on {mixed}; a figure is drawn from "
                           "one kind (give --from a CSV of one)")
    try:
        fig = draw(*tables)
    except ResultsError as exc:                 # the figure says which rows it lacks
        plt.close("all")
        raise ResultsError(f"{', '.join(map(str, files))}: figure {name}: {exc}") from None
    except (KeyError, ValueError, TypeError, IndexError) as exc:
        plt.close("all")
        raise ResultsError(f"{', '.join(map(str, files))}: figure {name} cannot be drawn from it "
                           f"({type(exc).__name__}: {' '.join(str(exc).split())[:120]}): not the rows it "
                           "expects") from None
    data = png_bytes(fig)
    return f"{name}.png", data, figure_texts(fig)


def figure_texts(fig) -> list[str]:
    """Every visible text of a drawn figure (titles, labels, tick labels, legend entries, footer), in draw order:
    what a figure says, independent of how its pixels are rasterised."""
    from matplotlib.text import Text

    return [t.get_text() for t in fig.findobj(Text) if t.get_visible() and t.get_text().strip()]


def render_all(src: Path, out: Path, log=None) -> list[Path]:
    """Every figure whose CSVs are in the results folder `src`, written to `out`; returns the paths written.
    All are drawn before any is written, so a CSV a figure cannot be drawn from (ResultsError, naming the
    figure and the file) leaves every figure in `out` as it was."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..io.store import read_rows
    from .render import render

    src, out = Path(src), Path(out)
    drawn, notes = [], []
    with plt.rc_context(RC):
        for name, inputs, draw in FIGURES:
            paths = [(src / f.lstrip("?"), f.startswith("?")) for f in inputs]
            missing = [p.name for p, optional in paths if not optional and not p.exists()]
            if missing:
                notes.append(f"{name}: skipped (no {', '.join(missing)} in {src})")
                continue
            tables = [read_rows(p) if p.exists() else None for p, _ in paths]
            drawn.append(_drawn(name, draw, tables, [p for p, _ in paths if p.exists()]))
    written = _write(drawn, out)
    import json

    atomic_write_text(out / "texts.json", json.dumps({name[:-4]: texts for name, _, texts in drawn},
                                                     indent=0, ensure_ascii=False) + "\n")
    for snap in sorted((src / "snapshots").glob("*.h5")):     # pictures of the committed snapshots
        written.append(render(snap, out / f"bed_{snap.stem}.png"))
    if log:
        for line in notes + [f"{p.stem}: {p}" for p in written]:
            log(line)
    return written


def _scaling_rows(rows: pd.DataFrame, kind: str) -> pd.DataFrame:
    """The rows a sweep over rank counts marked `kind` (strong or weak); none unless it ran several counts."""
    if "scaling" not in rows or rows["ranks"].nunique() < 2:
        return rows.iloc[:0]
    return rows[rows["scaling"] == kind]


# which rows of a sweep CSV stand for each study's CSV
SWEEP_STUDIES = {"paper_serial.csv": lambda r: r[r["ranks"] == 1],
                 "parallel_strong.csv": lambda r: _scaling_rows(r, "strong"),
                 "parallel_weak_replicated.csv": lambda r: _scaling_rows(r, "weak")}


def render_sweep(csv: Path, out: Path, log=None) -> list[Path]:
    """The figures a sweep CSV of the user's can give (the serial ones from its one-rank rows, strong and weak
    scaling from rows a multi-rank sweep marked so), written to `out`; figures its rows cannot give are
    skipped with a note. ResultsError when it gives none."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..io.store import ResultsError, read_sweep_rows

    rows = read_sweep_rows(csv)
    rows = ok_rows(rows)
    drawn, notes = [], []
    with plt.rc_context(RC):
        for name, inputs, draw in FIGURES:
            needed = [f for f in inputs if not f.startswith("?")]
            if not all(f in SWEEP_STUDIES for f in needed):
                continue
            tables = [SWEEP_STUDIES[f](rows) if f in SWEEP_STUDIES else None for f in inputs]
            if any(t is not None and t.empty for t in tables):
                notes.append(f"{name}: skipped (no rows of its kind in {csv})")
                continue
            try:
                drawn.append(_drawn(name, draw, tables, [csv]))
            except ResultsError as exc:
                notes.append(f"{name}: skipped ({exc})")
    if not drawn:
        raise ResultsError(f"{csv}: no figure can be drawn from its rows ({'; '.join(notes)})")
    written = _write(drawn, Path(out))
    if log:
        for line in notes + [f"{p.stem}: {p}" for p in written]:
            log(line)
    return written


def _write(drawn, out: Path) -> list[Path]:
    for name, data, _ in drawn:
        atomic_write_bytes(out / name, data)
    return [out / name for name, _, _ in drawn]


def draw(src=None, results_dir=None, out=None, log=None) -> tuple[list[Path], Path]:
    """`dembench figures`: (the files written, the folder). `src` a results folder (every figure its CSVs give;
    default the committed results/) or a sweep CSV of the user's (render_sweep). Where they go unless `out`:
    beside a CSV as <stem>-figures; a folder's into <folder>/figures; the committed folder's (or any with
    `results_dir`) into paths.figures_dir(results_dir), never into the committed results/."""
    from .. import paths
    from ..io.outputs import require_writable
    from ..validate import InputError

    src = Path(src) if src else paths.REFERENCE
    if not src.exists():
        raise InputError(f"{src}: no such results folder; give --from a folder or a sweep CSV")
    own = src.is_file()
    if out is None and own:
        out = src.with_name(f"{src.stem}-figures")
    elif out is None:
        reference = src.resolve() == paths.REFERENCE.resolve()
        out = paths.figures_dir(results_dir) if reference or results_dir else src / "figures"
    out = Path(out)
    require_writable(out / "figure.png", "--out")
    return (render_sweep if own else render_all)(src, out, log=log), out

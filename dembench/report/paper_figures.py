"""The paper's figures redrawn from the measured tables: Figs. 6-10 (serial: NSF, phase shares, neighbor and
resolution time against CG) and Figs. 11-18 (2-rank strong scaling, overhead, speedup, weak scaling), the
performance model's curves beside them where model.csv is given. Each a pure function of its CSVs."""
from __future__ import annotations

import numpy as np
import pandas as pd

from .. import paper
from ..io.store import ok_rows
from .figure_parts import MARK, MODEL, PAPER_RESOLVER, PHASES, SHAPES, STYLE, curve_color, measured_footer, median_bars, stats
from .palette import COLOR, SHORT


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
            median_bars(ax, d["cg"], d, color=COLOR[shape], ls=STYLE[search], marker=MARK[search],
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
    measured_footer(fig, rows, int(s["repeats"].max()), "; hollow: the paper's Table 1 (its own resolvers)")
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
    measured_footer(fig, rows, reps, "; shares of the median step; the paper's shares derived from its Tables 3-5 "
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
                median_bars(ax, d["cg"], d.assign(median=1e3 * d["median"], lo=1e3 * d["lo"], hi=1e3 * d["hi"]),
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
    measured_footer(fig, rows, reps, "; grey: the paper's (Xeon X5690, its own resolvers)")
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
                median_bars(ax, d["ranks"], d.assign(median=1e3 * d["median"], lo=1e3 * d["lo"], hi=1e3 * d["hi"]),
                          color=curve_color(shape, resolver), ls=STYLE[search], marker=MARK[search], ms=6.5, lw=1.8,
                          label=f"{shape} ({resolver}), {search}, measured" if ax is axes[0] else None)
                curve = _model(model, shape, resolver, search, "t_step", int(rows["n"].iloc[0]))
                if curve is not None:
                    ax.plot(curve[0], 1e3 * curve[1], color=curve_color(shape, resolver), **MODEL[search])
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
    measured_footer(fig, rows, reps, _MODEL_NOTE if model is not None and not model.empty else "")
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
            colors.append(curve_color(shape, resolver))
    _bars(axes[0], labels, values, colors, fontsize=6)
    axes[0].set_title("by shape (cells)")
    labels, values, colors = [], [], []
    for shape, resolver in _groups(rows):
        for search in ("brute", "cells"):
            d = rows[(rows["shape"] == shape) & (rows["resolver"] == resolver) & (rows["search"] == search)]
            if not d.empty:
                labels.append(f"{SHORT[shape]}\n{resolver}\n{search}")
                values.append(d["overhead_pct"].agg(["median", "min", "max"]).to_numpy())
                colors.append(curve_color(shape, resolver) if search == "brute" else "0.6")
    _bars(axes[1], labels, values, colors, fontsize=6)
    axes[1].set_title("by search (grey: cells)")
    for ax in axes:
        ax.set_ylabel("overhead % (100 T_comm / T_step)")
    ranks = sorted(rows["ranks"].unique())
    fig.suptitle(f"Parallel overhead on {', '.join(map(str, ranks))} ranks, {int(rows['n'].iloc[0]):,} particles "
                 "(our analog of the paper's Figs. 13-14, whose values are not tabulated)", fontsize=9)
    measured_footer(fig, rows, reps)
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
                median_bars(ax, s["ranks"], s, color=curve_color(shape, resolver), ls=STYLE[search], marker=MARK[search],
                          ms=6.5, lw=1.8, label=f"{shape} ({resolver}), {search}, measured" if col == "speedup" else None)
                curve = _model(model, shape, resolver, search, col, int(rows["n"].iloc[0]))
                if curve is not None:
                    ax.plot(*curve, color=curve_color(shape, resolver), **MODEL[search])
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
    measured_footer(fig, rows, reps, _MODEL_NOTE if model is not None and not model.empty else "")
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
    measured_footer(fig, rows, reps, "; bars: bootstrap 95% intervals of the ratio; filled: the coarse CG", bars=False)
    fig.tight_layout(rect=(0, 0.08, 1, 0.95))
    return fig

"""The paper's Figs. 11-18 at its scales, from the emulation (emulated_scale.csv, bench/emulate.py), with the
performance model's lines (model.csv) and what was measured (the paper's Table 6, on its cluster; our real
runs, parallel_strong.csv, on this machine's ranks), each told apart by its marker and line and named in
the legend and the caption; and the cache study beside Fig. 15 (cache_study.csv).

Styles: emulated points hollow markers on thin lines (diamonds brute, triangles cells); the model dashed,
legend "model"; measured points filled (the paper's crosses, ours circles and squares)."""
from __future__ import annotations

import numpy as np
import pandas as pd

from .. import paper
from ..io.store import ok_rows
from .palette import COLOR, SHORT

EMULATED = {"brute": dict(marker="D", mfc="none", ls="-", lw=0.8, ms=5),
            "cells": dict(marker="v", mfc="none", ls="-", lw=0.8, ms=5)}
MODEL = dict(ls="--", lw=1.1, alpha=0.8)
SEARCH_SHADE = {"brute": 1.0, "cells": 0.55}
NET = "fdr"
CAPTION = ("hollow markers: emulated (each sampled rank's compute measured on this machine, 2 ranks at once, "
           "halo held still; communication counted exactly, its time modelled: FDR InfiniBand between nodes); "
           "dashed: model (dembench model, a prediction); crosses: measured by the paper (Table 6, 10^6 "
           "ellipsoids on its Xeon E5-2670 cluster); speedup and efficiency against the fewest nodes of each series")


def _shade(color: str, search: str):
    import matplotlib.colors as mc

    r, g, b = mc.to_rgb(color)
    k = SEARCH_SHADE[search]
    return (r * k + (1 - k) * 0.15, g * k + (1 - k) * 0.15, b * k + (1 - k) * 0.15)


def _system(emulated: pd.DataFrame) -> pd.DataFrame:
    from ..bench.emulate import system_rows

    return system_rows(emulated)


def _model_curve(model, shape, resolver, search, n, column):
    if model is None or model.empty:
        return None
    m = ok_rows(model[(model["shape"] == shape) & (model["resolver"] == resolver) & (model["search"] == search)
                      & (model["n"] == n) & (model["nodes"] >= 1)])
    return (m["nodes"].to_numpy(), m[column].to_numpy()) if len(m) else None


def _caption(fig, emulated: pd.DataFrame, extra: str = ""):
    import textwrap

    from .tables import provenance

    width = int(fig.get_size_inches()[0] * 19)
    text = f"emulated {provenance(ok_rows(emulated[emulated['rank'] >= 0]))}. {CAPTION}{extra}"
    fig.text(0.01, 0.005, textwrap.fill(text, width), fontsize=6.5, color="0.35", ha="left", va="bottom")


def _finish(fig, axes, emulated, ylabel: str, title: str):
    """A row of panels against nodes: axis labels, one legend below them, the title and the caption."""
    for ax in axes[0]:
        ax.set_xlabel("nodes (16 ranks each)")
    axes[0][0].set_ylabel(ylabel)
    fig.legend(loc="lower center", bbox_to_anchor=(0.5, 0.14), ncol=5, frameon=False, fontsize=7)
    fig.suptitle(title, fontsize=9)
    _caption(fig, emulated)
    fig.tight_layout(rect=(0, 0.24, 1, 0.93))
    return fig


def _panels(k: int):
    import matplotlib.pyplot as plt

    return plt.subplots(1, max(k, 1), figsize=(max(8.4, 2.6 * max(k, 1) + 0.8), 4.4), squeeze=False)


def _strong(system, shape):
    """The strong-scaling series (not the weak one: its beds grow with the nodes)."""
    d = system[system["shape"] == shape]
    return d[d["tiles"].astype(str).ne("") & d.groupby("n")["ranks"].transform("nunique").gt(1)]


def wall_vs_nodes(emulated: pd.DataFrame, model: pd.DataFrame | None, shape: str, resolver: str, title: str):
    """Wall time per step (ms) against nodes of a shape's emulated strong series, a panel per bed size, brute
    and cells, with the model's curves (model.csv) where given."""
    import matplotlib.pyplot as plt

    system = _system(emulated)
    d = _strong(system, shape)
    d = d[d["resolver"] == resolver]
    sizes = sorted(d["n"].unique())
    fig, axes = _panels(len(sizes))
    for ax, n in zip(axes[0], sizes):
        for search in ("brute", "cells"):
            s = d[(d["n"] == n) & (d["search"] == search)].sort_values("nodes")
            color = _shade(COLOR[shape], search)
            ax.plot(s["nodes"], 1e3 * s[f"t_step_{NET}"], color=color, **EMULATED[search],
                    label=f"{search}, emulated" if n == sizes[0] else None)
            curve = _model_curve(model, shape, resolver, search, n, "t_step")
            if curve is not None:
                ax.plot(curve[0], 1e3 * curve[1], color=color, **MODEL, label=f"{search}, model" if n == sizes[0] else None)
        ax.set_xscale("log", base=2)
        ax.set_yscale("log")
        ax.set_title(f"{n:,} {SHORT[shape]}s", fontsize=9)
    return _finish(fig, axes, emulated, "wall time (ms per step)", title)


def fig11_emulated(emulated, model=None):
    """Fig. 11 by emulation: wall time per step of ellipsoids (yan2010) against nodes (wall_vs_nodes)."""
    return wall_vs_nodes(emulated, model, "ellipsoid", "yan2010",
                         "Figs. 11: wall time per step of ellipsoids (yan2010) against nodes, emulated at the paper's scales")


def fig12_emulated(emulated, model=None):
    """Fig. 12 by emulation: wall time per step of poly-ellipsoids (yan2010) against nodes (wall_vs_nodes)."""
    return wall_vs_nodes(emulated, model, "poly-ellipsoid", "yan2010",
                         "Fig. 12: wall time per step of poly-ellipsoids (the paper's octant pairs) against nodes, emulated")


def fig13_emulated_overhead(emulated, model=None):
    """Figs. 13-14 by emulation: overhead % against nodes at 10^6 bodies (yan2010), by shape (cells) and
    by search (ellipsoids); `model` is not drawn."""
    import matplotlib.pyplot as plt

    system = _system(emulated)
    fig, axes = plt.subplots(1, 2, figsize=(8.4, 4.2))
    for ax, shapes, title in ((axes[0], ("ellipsoid", "poly-ellipsoid"), "by shape (cells), 10^6 bodies"),
                              (axes[1], ("ellipsoid",), "by search, 10^6 ellipsoids")):
        for shape in shapes:
            for search in (("cells",) if len(shapes) > 1 else ("brute", "cells")):
                s = system[(system["shape"] == shape) & (system["n"] == 1_000_000) & (system["search"] == search)
                           & (system["resolver"] == "yan2010")].sort_values("nodes")
                if s.empty:
                    continue
                ax.plot(s["nodes"], s[f"overhead_pct_{NET}"], color=_shade(COLOR[shape], search), **EMULATED[search],
                        label=f"{SHORT[shape]} {search}, emulated")
        ax.set_xscale("log", base=2)
        if not ax.lines:
            ax.text(0.5, 0.5, "no emulated 10^6 points yet", transform=ax.transAxes, ha="center", color="0.4")
        ax.set_xlabel("nodes (16 ranks each)")
        ax.set_ylabel("overhead % (communication modelled)")
        ax.set_title(title, fontsize=9)
        if ax.lines:
            ax.legend(fontsize=7)
    fig.suptitle("Figs. 13-14: parallel overhead at 10^6 bodies, emulated (its communication modelled)", fontsize=9)
    _caption(fig, emulated)
    fig.tight_layout(rect=(0, 0.16, 1, 0.93))
    return fig


def _speedup(emulated, model, column: str, ylabel: str, title: str, ideal):
    import matplotlib.pyplot as plt

    system = _system(emulated)
    d = _strong(system, "ellipsoid")
    d = d[d["resolver"] == "yan2010"]
    sizes = sorted(d["n"].unique())
    fig, axes = _panels(len(sizes))
    ref = paper.table(6)
    for ax, n in zip(axes[0], sizes):
        for search in ("brute", "cells"):
            s = d[(d["n"] == n) & (d["search"] == search)].sort_values("nodes")
            color = _shade(COLOR["ellipsoid"], search)
            ax.plot(s["nodes"], s[f"{column}_{NET}"], color=color, **EMULATED[search],
                    label=f"{search}, emulated" if n == sizes[0] else None)
            curve = _model_curve(model, "ellipsoid", "yan2010", search, n, "t_step")
            base_nodes = s["base_nodes"].min() if len(s) else np.nan
            if curve is not None and base_nodes in set(curve[0]):
                nodes, t = curve
                speedup = t[nodes == base_nodes][0] / t          # the model against the same base, as the paper
                y = speedup if column == "speedup" else speedup / (nodes / base_nodes)
                ax.plot(nodes, y, color=color, **MODEL, label=f"{search}, model" if n == sizes[0] else None)
            if n == 1_000_000:
                col = f"{column}_{search}"
                if col in ref.columns:
                    ax.plot(ref["nodes"], ref[col], "x", color=color, label=f"{search}, paper (measured)")
        nodes = np.array(sorted(d[d["n"] == n]["nodes"].unique()))
        if len(nodes):
            ax.plot(nodes, ideal(nodes / nodes.min()), color="0.5", lw=0.8, label="ideal" if n == sizes[0] else None)
        ax.set_xscale("log", base=2)
        if column == "speedup":
            ax.set_yscale("log", base=2)
        ax.set_title(f"{n:,} ellipsoids", fontsize=9)
    return _finish(fig, axes, emulated, ylabel, title)


def fig15_emulated_speedup(emulated, model=None):
    """Fig. 15 by emulation: speedup of ellipsoids (yan2010) against the fewest nodes, with the model's,
    the paper's (Table 6) and the ideal line."""
    return _speedup(emulated, model, "speedup", "speedup against one node",
                    "Fig. 15: speedup of ellipsoids (yan2010) against one node, emulated at the paper's scales",
                    lambda r: r)


def fig16_emulated_efficiency(emulated, model=None):
    """Fig. 16 by emulation: efficiency (speedup / nodes) of ellipsoids (yan2010), with the model's, the
    paper's (Table 6) and the ideal 1."""
    return _speedup(emulated, model, "efficiency", "efficiency (speedup / nodes)",
                    "Fig. 16: efficiency of ellipsoids (yan2010) against one node, emulated", lambda r: np.ones_like(r))


def fig17_emulated_weak(emulated):
    """Figs. 17-18 by emulation: the weak series' (2,500 ellipsoids a node, brute) compute (measured) and
    communication (modelled), ms per step against nodes."""
    import matplotlib.pyplot as plt

    system = _system(emulated)
    # the weak series: one tile a node, its blocks fixed to the tiles (the strong 2,500 series' are not)
    weak = system[system["fixed_blocks"].astype(str).eq("True") & (system["search"] == "brute")]
    fig, ax = plt.subplots(figsize=(5.2, 4.4))
    s = weak.sort_values("nodes")
    ax.plot(s["nodes"], 1e3 * s["t_compute"], color=COLOR["ellipsoid"], **EMULATED["brute"],
            label="compute (measured by emulation)")
    ax.plot(s["nodes"], 1e3 * s[f"t_comm_{NET}"], color="0.4", **{**EMULATED["cells"], "marker": "o"},
            label="communication (modelled)")
    ax.set_xscale("log", base=2)
    ax.set_yscale("log")
    ax.set_xlabel("nodes (2,500 ellipsoids each, 16 ranks)")
    ax.set_ylabel("ms per step")
    ax.legend(fontsize=7)
    fig.suptitle("Figs. 17-18: weak scaling, 2,500 ellipsoids a node, brute (yan2010), emulated", fontsize=9)
    _caption(fig, emulated)
    fig.tight_layout(rect=(0, 0.26, 1, 0.93))
    return fig


def cache_study(cache: pd.DataFrame, serial: pd.DataFrame | None = None, strong: pd.DataFrame | None = None,
                emulated: pd.DataFrame | None = None):
    """LL misses per particle-step against CG (valgrind's callgrind, two LL sizes), beside the measured seconds
    per particle-step of one rank of the same shape and resolver (report.emulated_text.measured_cost: the
    serial beds, and the busiest rank of 10^6 bodies on one node measured by emulation, its own marker)."""
    import matplotlib.pyplot as plt

    from .emulated_text import measured_cost

    fig, axes = plt.subplots(1, 2, figsize=(8.4, 3.8))
    shape, resolver = cache["shape"].iloc[0], cache["resolver"].iloc[0]
    cost = measured_cost(shape, resolver, serial, strong, emulated)
    for search in ("brute", "cells"):
        for name, ls in (("here", "-"), ("paper", "--")):
            c = cache[(cache["search"] == search) & (cache["cache"] == name)].sort_values("cg")
            if c.empty:
                continue
            axes[0].plot(c["cg"], c["ll_misses_per_particle_step"], ls=ls, marker="o" if search == "brute" else "s",
                         color=_shade(COLOR[shape], search),
                         label=f"{search}, LL {c['ll_bytes'].iloc[0] / 2 ** 20:.3g} MB ({name})")
        g = cost[cost["search"] == search]
        m = g[g["source"] == "serial"]
        color = _shade(COLOR[shape], search)
        if len(m):
            axes[1].plot(m["cg"], 1e6 * m["t_particle_step"], marker="o" if search == "brute" else "s", color=color,
                         label=f"{search} (measured)")
        e = g[g["source"] == "emulated"]
        if len(e):
            axes[1].plot(e["cg"], 1e6 * e["t_particle_step"], color=color, **{**EMULATED[search], "ls": "none"},
                         label=f"{search} (measured by emulation)")
    for ax in axes:
        ax.set_xscale("log")
        ax.set_xlabel("CG (bodies a rank)")
    axes[0].set_yscale("log")
    axes[0].set_ylabel("LL misses per particle-step (simulated)")
    axes[1].set_ylabel("µs per particle-step (measured)")
    axes[0].legend(fontsize=6.5)
    axes[1].legend(fontsize=7)
    fig.suptitle(f"Cache study beside Fig. 15: {shape}s ({resolver}), valgrind's simulated last level against the "
                 "measured cost", fontsize=9)
    from .tables import provenance

    fig.text(0.01, 0.005, f"simulated {provenance(cache.assign(status='ok'))} (valgrind callgrind: deterministic "
             "counts, not times);\nright: paper_serial.csv, parallel_strong.csv (1 rank), emulated_scale.csv (the busiest "
             "rank of 10^6 on one node, beside a second rank)", fontsize=6.5, color="0.35", ha="left", va="bottom")
    fig.tight_layout(rect=(0, 0.1, 1, 0.93))
    return fig


FIGURES = [
    ("fig11_emulated", ("emulated_scale.csv", "?model.csv"), fig11_emulated),
    ("fig12_emulated", ("emulated_scale.csv", "?model.csv"), fig12_emulated),
    ("fig13_emulated_overhead", ("emulated_scale.csv",), fig13_emulated_overhead),
    ("fig15_emulated_speedup", ("emulated_scale.csv", "?model.csv"), fig15_emulated_speedup),
    ("fig16_emulated_efficiency", ("emulated_scale.csv", "?model.csv"), fig16_emulated_efficiency),
    ("fig17_emulated_weak", ("emulated_scale.csv",), fig17_emulated_weak),
    ("cache_study", ("cache_study.csv", "?paper_serial.csv", "?parallel_strong.csv", "?emulated_scale.csv"),
     cache_study),
]

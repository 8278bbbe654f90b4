"""The figures the paper lacked, from the accuracy and stability studies: cost against accuracy per resolver,
the time step, the Verlet skin, the stability map, elastic impacts and the shape representation ladder.
Each a pure function of its CSVs."""
from __future__ import annotations

import numpy as np
import pandas as pd

from ..io.store import ok_rows
from .figure_parts import measured_footer, study_note
from .palette import COLOR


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
    measured_footer(fig, pd.concat([cost.iloc[:1], drift.iloc[:1]]).ffill(), int(c["repeats"].max()) if len(c) else 1,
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
    study_note(fig, accuracy, f"accuracy: {n_pairs} ellipsoid poses (1:0.8:0.6, disks 1:1:0.1, needles 1:0.1:0.1, needle-disk) and "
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
    study_note(fig, rows, "elastic, frictionless gas of 200 bodies, 1 m/s, no gravity; one run per point")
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
    study_note(fig, rows, "restitution 1, friction 0 (gases), 0.5 and 0.5 (resting); one run per cell", sep="; ")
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
    study_note(fig, rows, "two bodies, 1 m/s and 1 cm/s, restitution 1, friction 0, 0.2 dt_crit; one impact per point", sep="; ")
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
    study_note(fig, rows, "grains 1.2 x 0.96 x 0.72 mm +- 1/6; clumps of k spheres fitted inside; one run per point", sep="; ")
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
    study_note(fig, rows, f"{int(r['n']):,} spheres in a rapid flow (5 m/s), {int(rows['steps'].max()):,} steps at 0.2 dt_crit; "
          "one run per point")
    fig.tight_layout(rect=(0, 0.08, 1, 1))
    return fig


# ---- ours: the superquadric beside the ellipsoid ---------------------------------------------------------
def superquadric_contact(accuracy: pd.DataFrame, ellipsoid: pd.DataFrame, cost: pd.DataFrame):
    """Left: the worst depth error of `support` against the overlap (of the smallest semi-axis) per
    superquadric pair (resolver_accuracy_superquadric.csv: blockiness n1 n2 of the two bodies), the 1:0.8:0.6
    ellipsoid poses of resolver_accuracy.csv dashed beside them. Right: µs per candidate pair on the settled
    beds (resolver_cost_superquadric.csv: the superquadric bed, blockiness 4 4, and the ellipsoid bed timed in
    the same run), warm and cold starts."""
    import matplotlib.pyplot as plt

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(9.5, 4.0))
    sup = accuracy[accuracy["resolver"] == "support"]
    for k, (pair, g) in enumerate(sup.groupby("pair", sort=True)):
        worst = g.groupby("overlap")["depth_error"].max()
        ax.plot(worst.index, worst.clip(lower=1e-17), "o-", color=plt.cm.viridis(k / max(1, sup["pair"].nunique() - 1)),
                ms=4, label=f"blockiness {pair}")
    ell = ellipsoid[(ellipsoid["resolver"] == "support") & (ellipsoid["pair"] == "1:0.8:0.6 | 1:0.8:0.6")]
    if len(ell):
        worst = ell.groupby("overlap")["depth_error"].max()
        ax.plot(worst.index, worst.clip(lower=1e-17), "s--", color=COLOR["ellipsoid"], ms=4,
                label="ellipsoid (its own resolver)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("overlap / smallest semi-axis")
    ax.set_ylabel("worst relative depth error, support")
    ax.set_title("Depth against the 50-digit references")
    ax.legend(fontsize=7)
    labels, values, colors = [], [], []
    for (shape, start), g in cost.groupby(["shape", "start"], sort=True):
        g = g[g["resolver"] == "support"]
        if len(g):
            labels.append(f"{shape}\n{start}")
            values.append(float(g["us_per_pair"].median()))
            colors.append(COLOR.get(shape, "0.5"))
    bx.bar(range(len(values)), values, color=colors)
    for x, v in enumerate(values):
        bx.annotate(f"{v:.2f}", (x, v), textcoords="offset points", xytext=(0, 3), ha="center", fontsize=8)
    bx.set_xticks(range(len(values)), labels)
    bx.set_ylabel("µs per candidate pair, support")
    cg = int(cost["cg"].max()) if len(cost) else 0
    bx.set_title(f"Cost on settled beds of {cg} bodies, one run")
    repeats = int(cost["repeats"].max()) if len(cost) else 0
    measured_footer(fig, pd.concat([accuracy.iloc[:1], cost.iloc[:1]]).ffill(), repeats, bars=False,
                    what=f"errors: the worst over {accuracy['seed'].nunique()} poses per overlap; cost: the least of "
                         f"{repeats} repeats")
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    return fig

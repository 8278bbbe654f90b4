"""Predictions at the paper's scales and beside every measured point (`dembench model`).

Geometry: a bed of n particles keeps the shape of the settled beds here (a square column, bench/beds.py),
so its sides scale as (n / n0)^(1/3) from the cached n0-particle bed of that shape, whose halo border
(parallel.decomposition.halo_width: the largest bounding diameter plus the default skin) is kept;
the paper's Eq. 2 form psi <= (sigma + phi) / (sigma + phi / p + kappa) is reported per point: sigma = 0
(every part of a step is per rank here), phi = T(n, 1), kappa = T(n, p) - phi / p (negative where the
measured cache effect makes the speedup superlinear); each rank count gets the block
grid with the least halo (predict.best_dims). A point where every grid's blocks would be thinner than the
border (too many ranks for n) or hold under one particle is reported `invalid`.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from ..io.store import ok_rows
from ..parallel.decomposition import halo_width
from .comm import CommModel
from .compute import ComputeTable
from .predict import best_dims, predict, predict_decomposed

REFERENCE_N = 20000
MODEL_COLUMNS = ["shape", "resolver", "search", "n", "nodes", "ranks", "cg", "halo", "t_step", "t_compute",
                 "t_wait", "t_comm", "speedup", "efficiency", "overhead_pct", "sigma", "phi", "kappa", "status"]


def bed_geometry(shape: str, n0: int = REFERENCE_N):
    """(sides (3,) m of the settled n0 bed: its box's base and its height, the halo border m)."""
    from ..bench.beds import settled_bed

    scene, p, _ = settled_bed(shape, n0)
    sides = np.array(scene["box"]["hi"], float) - np.array(scene["box"]["lo"], float)
    sides[2] = float((p.x[:, 2] + p.r_bound).max())
    return sides, halo_width(float(p.r_bound.max()))


def scale_rows(table: ComputeTable, comm: CommModel, shape: str, resolver: str, search: str, ns, ranks_list,
               ranks_per_node: int, geometry, jitter: float = 0.0) -> list[dict]:
    """Model rows for every n and rank count (ranks 1 first: the speedup's reference)."""
    sides0, width = geometry
    rows = []
    for n in ns:
        sides = sides0 * (n / REFERENCE_N) ** (1.0 / 3.0)
        base = predict(table, comm, (shape, search, resolver), n, 1, sides, width).t_step
        for ranks in [1] + [r for r in ranks_list if r > 1]:
            thin = best_dims(ranks, sides, width) is None
            row = dict(shape=shape, resolver=resolver, search=search, n=n, ranks=ranks,
                       nodes=ranks / ranks_per_node, cg=n / ranks)
            if thin or n / ranks < 1:
                rows.append(dict(row, status="invalid: blocks thinner than the border" if thin else
                                 "invalid: under one particle per rank"))
                continue
            pr = predict(table, comm, (shape, search, resolver), n, ranks, sides, width, jitter=jitter)
            speedup = base / pr.t_step
            rows.append(dict(row, halo=pr.halo, t_step=pr.t_step, t_compute=pr.compute, t_wait=pr.wait, t_comm=pr.comm,
                             speedup=speedup, efficiency=speedup / ranks, overhead_pct=100 * pr.comm / pr.t_step,
                             sigma=0.0, phi=base, kappa=pr.t_step - base / ranks, status="ok"))
    return rows


def crossovers(model: pd.DataFrame) -> pd.DataFrame:
    """Per (shape, resolver, n): the fewest ranks at which brute's predicted step is below cells' (nan:
    never in the range), and its particles per rank."""
    ok = ok_rows(model)
    out = []
    for (shape, resolver, n), d in ok.groupby(["shape", "resolver", "n"]):
        b = d[d["search"] == "brute"].set_index("ranks")["t_step"]
        c = d[d["search"] == "cells"].set_index("ranks")["t_step"]
        common = sorted(set(b.index) & set(c.index))
        wins = [r for r in common if b[r] < c[r]]
        first = wins[0] if wins else math.nan
        out.append(dict(shape=shape, resolver=resolver, n=n, ranks=first, cg=n / first if wins else math.nan))
    return pd.DataFrame(out)


def validation_rows(table: ComputeTable, comm: CommModel, measured: pd.DataFrame, jitter: float = 0.0) -> list[dict]:
    """The model beside every measured multi-rank point (median over repeats), each decomposed for real."""
    from ..bench.beds import settled_bed

    d = ok_rows(measured[measured["ranks"] > 1])
    agg = d.groupby(["experiment", "shape", "search", "resolver", "n", "ranks"]).agg(
        t_measured=("t_step", "median"), halo_measured=("halo_mean", "median"),
        comm_measured=("t_comm", "median")).reset_index()
    rows = []
    for _, r in agg.iterrows():
        _, p, _ = settled_bed(r["shape"], int(r["n"]))
        pr = predict_decomposed(table, comm, (r["shape"], r["search"], r["resolver"]), p.x,
                                halo_width(float(p.r_bound.max())), int(r["ranks"]), jitter=jitter)
        rows.append(dict(r, t_model=pr.t_step, error=pr.t_step / r["t_measured"] - 1, halo_model=pr.halo,
                         comm_model=pr.comm))
    return rows


def leave_one_cg_out(measured: pd.DataFrame, comm: CommModel) -> list[dict]:
    """The model tested only on what it was not fitted on. Serial: for each series (shape, search, resolver)
    and each of its measured one-rank CGs, the compute curves fitted without that CG predict its step
    (interpolated between its neighbours, or extrapolated past the ends). Multi-rank: each measured point
    predicted with the one-rank CG nearest its ranks' own rows left out of the curves and its own rows left
    out of the jitter fit."""
    from ..bench.beds import settled_bed
    from .predict import measured_jitter

    one = ok_rows(measured[measured["ranks"] == 1])
    out = []
    for (shape, search, resolver), g in one.groupby(["shape", "search", "resolver"]):
        cgs = sorted(g["cg"].unique())
        for cg in cgs if len(cgs) > 2 else ():
            table = ComputeTable.from_rows(one[~((one["shape"] == shape) & (one["search"] == search)
                                                 & (one["resolver"] == resolver) & (one["cg"] == cg))])
            t = float(g[g["cg"] == cg]["t_step"].median())
            p = table((shape, search, resolver), float(cg))
            out.append(dict(kind="serial", shape=shape, search=search, resolver=resolver, n=int(cg), ranks=1,
                            left_out=int(cg), t_measured=t, t_model=p, error=p / t - 1,
                            where="extrapolated" if cg in (cgs[0], cgs[-1]) else "interpolated"))
    multi = ok_rows(measured[measured["ranks"] > 1])
    keys = ["experiment", "shape", "search", "resolver", "n", "ranks"]
    for k, g in multi.groupby(keys):
        point = dict(zip(keys, k))
        own = point["n"] / point["ranks"]
        series = one[(one["shape"] == point["shape"]) & (one["search"] == point["search"])
                     & (one["resolver"] == point["resolver"])]
        if series.empty:
            continue
        cgs = np.array(sorted(series["cg"].unique()), float)
        nearest = float(cgs[np.argmin(np.abs(np.log(cgs / own)))])
        table = ComputeTable.from_rows(one[~((one["shape"] == point["shape"]) & (one["search"] == point["search"])
                                             & (one["resolver"] == point["resolver"]) & (one["cg"] == nearest))])
        others = multi[~np.logical_and.reduce([multi[c] == v for c, v in point.items()])]
        jitter = measured_jitter(others, comm.allreduce)
        _, p, _ = settled_bed(point["shape"], int(point["n"]))
        try:
            pr = predict_decomposed(table, comm, (point["shape"], point["search"], point["resolver"]), p.x,
                                    halo_width(float(p.r_bound.max())), int(point["ranks"]), jitter=jitter)
        except KeyError:
            continue
        t = float(g["t_step"].median())
        out.append(dict(kind="multi-rank", shape=point["shape"], search=point["search"], resolver=point["resolver"],
                        n=int(point["n"]), ranks=int(point["ranks"]), left_out=int(nearest), t_measured=t,
                        t_model=pr.t_step, error=pr.t_step / t - 1, where=point["experiment"]))
    return out

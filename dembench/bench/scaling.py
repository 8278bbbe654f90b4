"""Speedup, efficiency and parallel overhead of sweep rows, against the same point on one rank.

    strong scaling (a bed of n split over p ranks):  speedup = T(n, 1) / T(n, p),  efficiency = speedup / p
    weak scaling (CG particles per rank):            efficiency = T(CG, 1) / T(CG p, p),  speedup = p efficiency
    parallel overhead % = 100 T_comm / (T_comm + T_compute) = 100 t_comm_mean / t_step_mean

T is the wall time per step (the slowest rank's, `t_step`); T(., 1) the median over the one-rank point's
repeats on the same bed (seed, protocol, and for weak scaling whether the bed is replicated per rank).
T_comm holds the halo refresh, the migrations and the waiting for the other ranks they include.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

GROUP = ["experiment", "scaling", "shape", "search", "resolver"]
BED = ("seed", "protocol", "replicated")    # the bed's key columns (rows without them: seed 1, protocol 1, not)


def replicated_flags(column: pd.Series) -> pd.Series:
    """A `replicated` column as booleans, however it was read back (bool, 'True'/'False', 1/0, empty: False)."""
    return column.map(lambda v: False if pd.isna(v) else str(v).strip().lower() in ("true", "1", "1.0")).astype(bool)


def size_column(scaling: str) -> str:
    """The column held fixed across ranks: the bed size n (strong) or the particles per rank cg (weak)."""
    return "n" if scaling == "strong" else "cg"


def with_scaling(rows: pd.DataFrame) -> pd.DataFrame:
    """rows with speedup, efficiency and overhead_pct filled in (NaN where the one-rank point is missing or
    failed); rows without a `scaling` column are taken as weak (one rank: both are the same)."""
    out = rows.copy()
    if out.empty:
        return out
    if "ranks" not in out.columns:
        out["ranks"] = 1
    if "t_step" not in out.columns:           # only failed rows so far
        out["t_step"] = np.nan
    if "scaling" not in out.columns:
        out["scaling"] = "weak"
    out["scaling"] = out["scaling"].astype(object).fillna("weak")      # an all-empty column is read as float
    for column in ("seed", "protocol"):
        out[column] = out[column].fillna(1) if column in out.columns else 1
    out["replicated"] = replicated_flags(out["replicated"]) if "replicated" in out.columns else False
    ok = out["status"].fillna("ok") == "ok" if "status" in out.columns else pd.Series(True, index=out.index)
    comm = next((out[c].fillna(0.0) for c in ("t_comm_mean", "t_comm") if c in out.columns), 0.0)
    step = out["t_step_mean"].fillna(out["t_step"]) if "t_step_mean" in out.columns else out["t_step"]
    out["overhead_pct"] = np.where(ok & (step > 0), 100.0 * comm / step, np.nan)
    out["speedup"] = np.nan
    out["efficiency"] = np.nan
    for scaling in ("strong", "weak"):
        mode = ok & (out["scaling"] == scaling)
        keys = GROUP + list(BED) + [size_column(scaling)]
        base = out[mode & (out["ranks"] == 1)].groupby(keys)["t_step"].median().rename("t_one")
        if base.empty:
            continue
        sub = out[mode].join(base, on=keys)
        ratio = sub["t_one"] / sub["t_step"]
        p = sub["ranks"].astype(float)
        out.loc[sub.index, "speedup"] = ratio if scaling == "strong" else p * ratio
        out.loc[sub.index, "efficiency"] = ratio / p if scaling == "strong" else ratio
    return out

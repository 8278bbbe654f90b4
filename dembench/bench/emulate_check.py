"""The emulation checked against measurement (`dembench emulate --check`): for each series (shape, search,
resolver) on the strong-scaling bed, a real `mpiexec -n 2` point with a row per rank (its own phase
times: runner.measure's per_rank) and the emulation of the same two ranks, repeat by repeat in turn
(real repeat k of a series, then its emulated repeat k, before the next series: the machine's drift
falls on both alike), the same timed and warm-up steps for both (emulate.auto_steps at the ranks' own rows).

Compared per rank and phase, medians over the repeats: the emulated rank's phases against the real rank's,
and its step against the real rank's step less its communication (halo refresh, the reduction and the
wait in it, migration: what the emulation does not do). The comparison's CSV holds a row per (series, rank,
phase) with both medians, their repeats' spread and the error, emulated / measured - 1; beside it the
measurement against itself (its even repeats' median over its odd repeats': how far two halves of the same
real runs disagree on this machine) and the same comparison on the lower quartiles and on the least repeats
(the runs a slow spell of the machine did not reach; the least is what emulate.system_rows takes).
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from ..io.atomic import atomic_write_text
from ..io.meta import metadata
from ..io.store import ok_rows, read_rows
from . import emulate as em

SERIES = (("sphere", "brute", "analytic"), ("sphere", "cells", "analytic"),
          ("ellipsoid", "brute", "yan2010"), ("ellipsoid", "cells", "yan2010"),
          ("ellipsoid", "brute", "support"), ("ellipsoid", "cells", "support"),
          ("poly-ellipsoid", "brute", "yan2010"), ("poly-ellipsoid", "cells", "yan2010"),
          ("poly-ellipsoid", "brute", "support"), ("poly-ellipsoid", "cells", "support"))
N = 20000
RANKS = 2
PHASES = ("neighbor", "resolution", "force", "integrate", "step")
BOUND = 0.10          # every step's error must be within this (issue 31)


def _specs(series, repeats: int, measured_out: str, emulated_out: str, table):
    """(sweep spec, emulation spec) of one series, the same steps and warm-up for both."""
    from .spec import spec_from_dict as sweep_spec

    shape, search, resolver = series
    probe = em.EmulatedPoint(shape, N, (1, 1), search, resolver, RANKS)
    steps, warmup = em.auto_steps(probe, table)
    real = sweep_spec({"name": "emulate-check", "out": measured_out, "shapes": [shape], "n": [N],
                       "search": [search], "resolver": [resolver], "ranks": [RANKS], "steps": steps,
                       "warmup": warmup, "repeats": repeats, "interleave": True, "per_rank": True})
    emulated = em.spec_from_dict({"name": "emulate-check", "out": emulated_out, "repeats": repeats,
                                  "interleave": True, "scale": [
                                      {"shape": shape, "tile": N, "tiles": [1, 1], "ranks": [RANKS], "search": [search],
                                       "resolver": [resolver], "steps": steps, "warmup": warmup}]}, table=table)
    return real, emulated


def run_check(measured_out: str, emulated_out: str, out: str, repeats: int = 5, series=SERIES, log=None,
              progress=None) -> pd.DataFrame:
    """Measure (resuming) and compare; writes `out` atomically and returns the comparison."""
    from .runner import sweep

    table = em.reference_table()
    specs = [_specs(s, repeats, measured_out, emulated_out, table) for s in series]
    done, total = 0, repeats * len(specs)
    for k in range(repeats):
        for real, emulated in specs:
            real = type(real)(**{**real.__dict__, "repeats": k + 1})
            emulated = type(emulated)(**{**emulated.__dict__, "repeats": k + 1})
            sweep(real, log=log)
            em.emulate(emulated, log=log)
            done += 1
            if progress:
                progress(done, total, f"{real.shapes[0]} {real.searches[0]} {real.resolvers[0]} repeat {k}")
    frame = compare(read_rows(measured_out), read_rows(emulated_out))
    atomic_write_text(out, frame.assign(**metadata()).to_csv(index=False))
    return frame


def compare(measured: pd.DataFrame, emulated: pd.DataFrame) -> pd.DataFrame:
    """A row per (shape, search, resolver, rank, phase): measured and emulated medians over repeats (s per
    step), their repeats' spread (max / min - 1), the repeats, and the error emulated / measured - 1."""
    m = ok_rows(measured).copy()
    m = m[m["rank"].notna()]
    m["t_step"] = m["t_step"] - m["t_comm"]              # the rank's step less its communication
    e = ok_rows(emulated)
    e = e[e["rank"] >= 0]
    rows = []
    key = ["shape", "search", "resolver", "rank"]
    for k, g in m.groupby(key):
        mine = e
        for c, v in zip(key, k):
            mine = mine[mine[c].astype(str) == str(v)]
        if not len(mine):
            continue
        for phase in PHASES:
            col = f"t_{phase}"
            a, b = g[col].astype(float), mine[col].astype(float)
            even, odd = a[g["repeat"].values % 2 == 0], a[g["repeat"].values % 2 == 1]
            rows.append(dict(zip(key, k), n=int(g["n"].iloc[0]), ranks=int(g["ranks"].iloc[0]), phase=phase,
                             steps=int(g["steps"].iloc[0]), warmup=int(g["warmup"].iloc[0]),
                             repeats_measured=len(a), repeats_emulated=len(b),
                             t_measured=float(np.median(a)), t_emulated=float(np.median(b)),
                             spread_measured=float(a.max() / a.min() - 1), spread_emulated=float(b.max() / b.min() - 1),
                             error=float(np.median(b) / np.median(a) - 1),
                             # the measurement against itself: its even repeats' median over its odd ones'
                             measured_self_error=float(np.median(even) / np.median(odd) - 1) if len(odd) else np.nan,
                             t_measured_q25=float(np.quantile(a, 0.25)), t_emulated_q25=float(np.quantile(b, 0.25)),
                             error_q25=float(np.quantile(b, 0.25) / np.quantile(a, 0.25) - 1),
                             # each side's least repeat (the estimator emulate.system_rows takes a rank's step by),
                             # and the real runs' even repeats' least against their odd ones'
                             t_measured_min=float(a.min()), t_emulated_min=float(b.min()),
                             error_min=float(b.min() / a.min() - 1),
                             measured_self_error_min=float(even.min() / odd.min() - 1) if len(odd) else np.nan,
                             # the work: candidate pairs and contacts per step of the real rank and the emulated
                             pairs_measured=float(g["pairs"].median()), pairs_emulated=float(mine["pairs"].median()),
                             contacts_measured=float(g["contacts"].median()),
                             contacts_emulated=float(mine["contacts"].median())))
    return pd.DataFrame(rows)


def selected(shape=None, searches=None, resolvers=None) -> list[tuple]:
    """The SERIES left by a shape, searches and resolvers (None: any); InputError when none is left."""
    from ..validate import InputError

    series = [s for s in SERIES if (shape is None or s[0] == shape) and (searches is None or s[1] in searches)
              and (resolvers is None or s[2] in resolvers)]
    if not series:
        raise InputError("--check: no series left by --shape, --search, --resolver (series: "
                         f"{'; '.join(' '.join(s) for s in SERIES)})")
    return series


def check(series, repeats: int = 5, folder=None, log=None, progress=None) -> tuple[pd.DataFrame, str]:
    """`dembench emulate --check`: run_check over `series` into `folder` (default paths.results_dir()):
    emulate_check_measured.csv, emulated_check.csv and the comparison emulate_check.csv, each checked
    writable first; returns (the comparison, its path)."""
    from .. import paths
    from ..io.outputs import require_writable

    folder = folder or paths.results_dir()
    measured, emulated, out = (folder / "emulate_check_measured.csv", folder / "emulated_check.csv",
                               folder / "emulate_check.csv")
    for path in (measured, emulated, out):
        require_writable(str(path), "the check's CSVs")
    return run_check(str(measured), str(emulated), str(out), repeats, series, log=log, progress=progress), str(out)


def verdict(frame: pd.DataFrame, out: str) -> tuple[str, str, str | None]:
    """(the rank steps' table, the line counting those within BOUND, the failure to end on or None)."""
    steps = frame[frame["phase"] == "step"]
    table = steps[["shape", "search", "resolver", "rank", "t_measured", "t_emulated", "error"]].to_string(
        index=False, float_format=lambda v: f"{v:.4g}")
    bad = steps[steps["error"].abs() > BOUND]
    line = f"{len(steps) - len(bad)} of {len(steps)} rank steps within {BOUND:.0%} -> {out}"
    return table, line, (f"{len(bad)} rank steps off by more than {BOUND:.0%}" if len(bad) else None)

"""The sweep runner: (shape, CG, search, repeat) points -> timed runs on settled beds -> result rows.

Each point starts from the cached settled bed of its size, warms up (JIT compilation and the first
steps are never timed), then times `steps` steps. Searches are interleaved within a repeat so machine
drift hits all of them alike. Rows are appended to the CSV store atomically as each point finishes;
a rerun skips the points already stored (resume).
"""
from __future__ import annotations

import time

import pandas as pd

from ..config import scene_from_dict
from ..io.meta import metadata
from ..io.store import append_rows, read_rows
from ..simulation import Simulation
from .beds import settled_bed

COLUMNS = ["experiment", "shape", "search", "resolver", "n", "ranks", "cg", "repeat", "steps", "t_neighbor",
           "t_resolution", "t_force", "t_integrate", "t_comm", "t_step", "nsf", "pairs", "contacts",
           "version", "git", "host", "cpu", "timestamp",
           # beyond the contract: CPU time per step, wall contacts, the bed and time step measured on
           "cpu_step", "wall_contacts", "dt", "bed_coordination", "bed_packing_fraction", "search_builds"]
KEY = ["experiment", "shape", "search", "resolver", "n", "ranks", "cg", "repeat", "steps"]


AUTO_PARTICLE_STEPS = {"sphere": 1_000_000, "ellipsoid": 50_000, "poly-ellipsoid": 50_000}   # --steps auto


def auto_steps(shape: str, n: int) -> int:
    """Timed steps for a bed of n particles when none are given: >= 20 and >= AUTO_PARTICLE_STEPS[shape]
    particle-steps, so small beds are timed long enough for a steady median."""
    return max(20, -(-AUTO_PARTICLE_STEPS[shape] // max(n, 1)))


def paper_resolver(shape: str) -> str:
    """The resolver paper-style sweeps use by default: the paper's own (yan2010) for ellipsoids; for
    poly-ellipsoids, until their paper method exists, `support`."""
    return {"sphere": "analytic", "ellipsoid": "yan2010"}.get(shape, "support")


def measure(scene: dict, particles, search: str, resolver: str, steps: int, warmup: int) -> dict:
    """Time `steps` steps of the bed scene with this search and resolver, after `warmup` untimed steps."""
    sim = Simulation(scene_from_dict({**scene, "search": search, "resolver": resolver}), particles.copy())
    sim.run(warmup)
    sim.reset_timers()
    sim.run(steps)
    return sim.summary()


def sweep(shape: str, cgs, searches, steps: int | None = None, warmup: int = 20, repeats: int = 3, out=None,
          experiment: str = "adhoc", seed: int = 1, log=None, progress=None, resolver: str | None = None
          ) -> pd.DataFrame:
    """Run every (cg, repeat, search) point not already in `out`; returns the rows of this sweep.
    steps=None times auto_steps(cg) steps; resolver=None uses paper_resolver(shape).
    `progress(done, total, label)` is called after each point."""
    resolver = resolver or paper_resolver(shape)
    done = read_rows(out) if out is not None else pd.DataFrame()
    have = set()
    if len(done):
        have = set(map(tuple, done[KEY].astype(str).values.tolist()))
    points = [(cg, r, s) for cg in cgs for r in range(repeats) for s in searches]
    rows, count = [], 0
    for cg, repeat, search in points:
        key = dict(experiment=experiment, shape=shape, search=search, resolver=resolver, n=cg, ranks=1,
                   cg=cg, repeat=repeat, steps=steps or auto_steps(shape, cg))
        label = f"{shape} cg={cg} {search} {resolver} repeat {repeat}"
        count += 1
        if tuple(str(key[k]) for k in KEY) in have:
            if log:
                log(f"{label}: already measured, skipped")
            if progress:
                progress(count, len(points), label)
            continue
        scene, particles, info = settled_bed(shape, cg, seed, log=log)
        t0 = time.perf_counter()
        s = measure(scene, particles, search, resolver, key["steps"], warmup)
        denom = s["t_neighbor"] + s["t_resolution"]
        row = dict(key, t_neighbor=s["t_neighbor"], t_resolution=s["t_resolution"], t_force=s["t_force"],
                   t_integrate=s["t_integrate"], t_comm=0.0, t_step=s["t_step"],
                   nsf=s["t_neighbor"] / denom if denom > 0 else float("nan"), pairs=s["pairs"],
                   contacts=s["contacts"], **metadata(), cpu_step=s["cpu_step"],
                   wall_contacts=s["wall_contacts"], dt=scene["dt"], bed_coordination=info["coordination"],
                   bed_packing_fraction=info["packing_fraction"], search_builds=s["search_builds"])
        rows.append(row)
        if out is not None:
            append_rows(out, [row], COLUMNS)
        if log:
            log(f"{label}: {s['t_step'] * 1e6:.1f} us/step, NSF {row['nsf']:.3f} "
                f"({time.perf_counter() - t0:.1f} s)")
        if progress:
            progress(count, len(points), label)
    return pd.DataFrame(rows, columns=COLUMNS)


def summarize(rows: pd.DataFrame) -> pd.DataFrame:
    """Median over repeats per (shape, resolver, cg, search): phase times (s/step), NSF, pairs, contacts."""
    cols = ["t_neighbor", "t_resolution", "t_force", "t_integrate", "t_step", "nsf", "pairs", "contacts"]
    return rows.groupby(["shape", "resolver", "cg", "search"])[cols].median().reset_index()

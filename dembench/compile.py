"""Compile the numba kernels ahead of a run, in parallel processes, into numba's on-disk cache.

On a fresh checkout every kernel compiles on first use, ~2 min of LLVM for the contact resolvers alone,
and every process that needs a kernel before the cache holds it compiles its own copy: the test suite's
two workers, or the ranks of an `mpiexec` job, each pay the whole bill at once. `compile_kernels` steps a
few tiny scenes instead, split into GROUPS whose kernels hardly overlap, one process per group, so the
bill is paid once and split over the cores. A kernel already cached is loaded, not compiled (seconds).
"""
from __future__ import annotations

import subprocess
import sys
import time

_LATTICE = {"lo": [0.0, 0.0, 0.0], "hi": [0.012, 0.012, 0.012], "walls": True}


def _scene(shape: str, axes: list, resolver: str | None = None, search: str = "cells", members: int = 0) -> dict:
    gen = {"shape": shape, "count": 8, "axes": axes, "speed": 0.3, "spacing": 1.05}
    if members:
        gen["members"] = members
    scene = {"dt": 1e-8, "search": search, "box": _LATTICE, "generate": gen, "allow_unstable": True}
    if resolver:
        scene["resolver"] = resolver
    return scene


ELLIPSOID = [1e-3, 0.8e-3, 0.6e-3]
POLY = [1.2e-3, 0.7e-3, 0.9e-3, 0.6e-3, 0.8e-3, 0.5e-3]
# (name, scenes): the contact resolvers of non-spheres, one kernel that holds every resolver's branch, are
# the largest part; the searches, spheres and clumps the rest
GROUPS = {
    "bodies": [_scene("ellipsoid", ELLIPSOID, "support"), _scene("poly-ellipsoid", POLY, "yan2010")],
    "rest": [_scene("sphere", [1e-3], search=s) for s in ("cells", "brute", "tree", "verlet")]
            + [_scene("clump", ELLIPSOID, members=4)],
}


def compile_group(name: str):
    """Step each scene of GROUPS[name] once (this process's share of the kernels)."""
    from .simulation import Simulation

    for scene in GROUPS[name]:
        Simulation.from_dict(scene).run(2)


def compile_kernels(jobs: int | None = None, log=None) -> float:
    """Compile (or load) every kernel the engine steps with, the GROUPS in parallel processes (at most
    `jobs` at a time, default one per group); returns the wall seconds. Raises RuntimeError naming the
    group whose process failed."""
    log = log or (lambda m: None)
    names = list(GROUPS)
    jobs = max(1, min(jobs or len(names), len(names)))
    t0 = time.perf_counter()
    pending, running = list(names), []
    while pending or running:
        while pending and len(running) < jobs:
            name = pending.pop(0)
            cmd = [sys.executable, "-c", f"from dembench.compile import compile_group; compile_group({name!r})"]
            running.append((name, subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)))
        name, proc = running.pop(0)
        err = proc.communicate()[1]
        if proc.returncode:
            tail = err.decode(errors="replace").strip().splitlines()[-1:] or ["no message"]
            raise RuntimeError(f"compiling the {name!r} kernels failed (exit {proc.returncode}): {tail[0]}")
        log(f"  {name} kernels ready, {time.perf_counter() - t0:.0f} s")
    return time.perf_counter() - t0

"""Compile the numba kernels ahead of a run, in parallel processes, into numba's on-disk cache.

On a fresh checkout every kernel compiles on first use, ~1.5 min of LLVM for the contact resolvers alone,
and every process that needs a kernel before the cache holds it compiles its own copy: the test suite's
two workers, or the ranks of an `mpiexec` job, each pay the whole bill at once. `compile_kernels` pays it
once, split over the cores, in STAGES run one after the other: first the largest pair kernels, compiled
(not run) for the argument types the resolver kernel gives them, one process each; then tiny scenes
stepped in groups whose kernels hardly overlap, one process per group, which load those pair kernels from
the cache instead of compiling them again inside the one resolver kernel that calls them all. A kernel
already cached is loaded, not compiled (seconds).
"""
from __future__ import annotations

import subprocess
import sys
import time

_LATTICE = {"lo": [0.0, 0.0, 0.0], "hi": [0.012, 0.012, 0.012], "walls": True}


def _scene(shape: str, axes: list, resolver: str | None = None, search: str = "cells", members: int = 0,
           **keys) -> dict:
    gen = {"shape": shape, "count": 8, "axes": axes, "speed": 0.3, "spacing": 1.05, **keys}
    if members:
        gen["members"] = members
    scene = {"dt": 1e-8, "search": search, "box": _LATTICE, "generate": gen, "allow_unstable": True}
    if resolver:
        scene["resolver"] = resolver
    return scene


ELLIPSOID = [1e-3, 0.8e-3, 0.6e-3]
POLY = [1.2e-3, 0.7e-3, 0.9e-3, 0.6e-3, 0.8e-3, 0.5e-3]
# the stepped groups (name -> scenes): the contact resolvers of non-spheres, one kernel that holds every
# resolver's branch, are the largest part; the searches, spheres and clumps the rest
GROUPS = {
    "bodies": [_scene("ellipsoid", ELLIPSOID, "support"), _scene("poly-ellipsoid", POLY, "yan2010")],
    "rest": [_scene("sphere", [1e-3], search=s) for s in ("cells", "brute", "tree", "verlet")]
            + [_scene("clump", ELLIPSOID, members=4), _scene("superquadric", ELLIPSOID, "support", blockiness=[4, 4])],
}


def _pair_kernel_types():
    """name -> [(pair kernel, argument types)]: each large pair kernel with the types shapes/resolve.py's
    _resolve_bodies calls it with (rows of C arrays, a Workspace, Python scalars), ~25 s of LLVM each."""
    import numpy as np
    from numba import typeof

    from .shapes.ellipsoid import make_workspace
    from .shapes.octant_pairs import poly_octant_pair
    from .shapes.polyellipsoid import poly_support_pair
    from .shapes.resolvers import RESOLVERS
    from .shapes.yan2010 import yan2010_pair

    row, mat, axes6, ax3 = np.zeros((2, 3))[0], np.zeros((2, 3, 3))[0], np.zeros((2, 6))[0], np.zeros(3)
    ws, flag = make_workspace(), RESOLVERS["support"].few
    types = lambda *args: tuple(typeof(a) for a in args)             # noqa: E731
    return {
        "yan2010 pairs": [(yan2010_pair, types(row, mat, ax3, row, mat, ax3, 0.0, ws, False, np.int64(0))),
                          (poly_octant_pair, types(row, mat, axes6, row, mat, axes6, 0.0, ws, False))],
        "poly-ellipsoid support pairs": [(poly_support_pair, types(row, mat, axes6, row, mat, axes6, 0.0, ax3, ax3,
                                                                   ws, flag, flag))],
    }


PAIR_KERNELS = ("yan2010 pairs", "poly-ellipsoid support pairs")     # the keys of _pair_kernel_types


def compile_group(name: str):
    """This process's share of the kernels: the pair kernels of `name` compiled, or its GROUPS scenes stepped."""
    from .simulation import Simulation

    if name not in GROUPS:
        for kernel, types in _pair_kernel_types()[name]:
            kernel.compile(types)
        return
    for scene in GROUPS[name]:
        Simulation.from_dict(scene).run(2)
    for kernel, types in (pair for pairs in _pair_kernel_types().values() for pair in pairs):
        other = [str(sig) for sig in kernel.signatures if tuple(sig) != types]
        if other:                      # the resolver kernel asked for types the first stage did not compile
            raise RuntimeError(f"{kernel.__name__} compiled again for other types ({other[0][:120]}...): "
                               "update compile._pair_kernel_types")


def compile_kernels(jobs: int | None = None, log=None) -> float:
    """Compile (or load) every kernel the engine steps with: PAIR_KERNELS, then GROUPS, each stage's names in
    parallel processes (at most `jobs` at a time, default one per name); returns the wall seconds. Raises
    RuntimeError naming the group whose process failed."""
    log = log or (lambda m: None)
    t0 = time.perf_counter()
    for stage in (list(PAIR_KERNELS), list(GROUPS)):
        _run_stage(stage, max(1, min(jobs or len(stage), len(stage))), t0, log)
    return time.perf_counter() - t0


def _run_stage(names: list, jobs: int, t0: float, log):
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

"""The serial / 2-rank step-time ratio of `dembench check`, measured in one mpiexec job:
`mpiexec -n 2 -bind-to core python -m dembench.bench.parallel_ratio N STEPS ROUNDS` prints one JSON line
{"serial": s, "parallel": s} (the fastest round's wall seconds per step of each).

Rank 0 keeps a serial run of the scene and both ranks a 2-rank run of the same scene; the rounds alternate
(`STEPS` serial steps on rank 0 while rank 1 sleeps, then `STEPS` steps of the parallel run), so both see
the same machine state. The scene is a lattice gas of N ellipsoids (the beds' sizes, support resolver,
cells): no settled bed needed, and every step has contacts to resolve and particles crossing the blocks.
"""
from __future__ import annotations

import json
import math
import sys
import time


def gas_scene(n: int) -> dict:
    """N ellipsoids of the beds' sizes on a jittered lattice, 0.5 m/s random velocities, in a box."""
    from .beds import SHAPE_AXES

    axes = SHAPE_AXES["ellipsoid"]
    side = 1.02 * 2.0 * max(axes) * 1.1 * math.ceil(n ** (1.0 / 3.0)) * 1.05
    return {"dt": 1e-7, "seed": 2, "resolver": "support", "search": "cells",
            "material": {"restitution": 0.5, "friction": 0.5},
            "box": {"lo": [0.0, 0.0, 0.0], "hi": [side, side, side]},
            "generate": {"shape": "ellipsoid", "count": n, "axes": list(axes), "size_spread": 0.1, "speed": 0.5,
                         "spacing": 1.02}}


def measure(n: int, steps: int, rounds: int, comm) -> dict | None:
    """Best wall seconds per step of the serial run (rank 0) and the parallel one over `rounds` rounds;
    the dict on rank 0, None elsewhere."""
    from mpi4py import MPI

    from ..parallel import wait_for_all
    from ..parallel.simulation import ParallelSimulation
    from ..simulation import Simulation

    rank = comm.Get_rank()
    scene = gas_scene(n)
    serial = Simulation.from_dict(scene).run(steps) if rank == 0 else None
    wait_for_all(comm)
    parallel = ParallelSimulation.from_dict(scene, comm).run(steps)
    best = {"serial": math.inf, "parallel": math.inf}
    for _ in range(rounds):
        if rank == 0:
            t0 = time.perf_counter()
            serial.run(steps)
            best["serial"] = min(best["serial"], (time.perf_counter() - t0) / steps)
        wait_for_all(comm)
        comm.Barrier()
        t0 = time.perf_counter()
        parallel.run(steps)
        elapsed = comm.allreduce(time.perf_counter() - t0, op=MPI.MAX)
        best["parallel"] = min(best["parallel"], elapsed / steps)
    return best if rank == 0 else None


def main(argv: list[str]) -> int:
    """The mpiexec job (argv: N STEPS ROUNDS): rank 0 prints the best {"serial", "parallel"} s per step as one
    JSON line; exit status 2 unless on 2 ranks."""
    from ..parallel import world

    comm = world()
    if comm is None or comm.Get_size() != 2:
        print("parallel_ratio: run under mpiexec -n 2", file=sys.stderr)
        return 2
    n, steps, rounds = (int(a) for a in argv[:3])
    best = measure(n, steps, rounds, comm)
    if best is not None:
        print(json.dumps(best), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

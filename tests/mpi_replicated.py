"""Run under mpiexec by the tests: a replicated bed (bench/beds.replicated_bed) of as many copies as ranks on
its fixed block grid, stepped and then laid out again (the migration a displacement would trigger); rank 0
prints, as one JSON line, each rank's own bodies at the start and after, and the block boxes before and after."""
import json
import sys

from mpi4py import MPI

from dembench.bench.beds import replicated_bed
from dembench.config import scene_from_dict
from dembench.parallel.simulation import ParallelSimulation


def main(shape: str, cg: int, steps: int):
    comm = MPI.COMM_WORLD
    scene = particles = info = None
    if comm.Get_rank() == 0:
        scene, particles, info = replicated_bed(shape, cg, comm.Get_size())
    scene, info = comm.bcast((scene, info), root=0)
    sim = ParallelSimulation(scene_from_dict(scene), particles, comm, dims=info["grid"], blocks=info["blocks"])
    start, grid_start = comm.gather(sim.n_owned), (sim.grid.lo, sim.grid.hi)
    sim.run(steps)
    sim._relayout(*sim._migrate())
    after, grid_after = comm.gather(sim.n_owned), (sim.grid.lo, sim.grid.hi)
    if comm.Get_rank() == 0:
        print(json.dumps({"start": start, "after": after, "grid_start": grid_start, "grid_after": grid_after,
                          "box": info["blocks"]}), flush=True)


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]), int(sys.argv[3]))

"""Run under mpiexec by tests/test_emulate.py: a shipped settled bed on however many ranks; after the forces
at the start (the prime) rank 0 writes, for every rank, its rows' ids (own, then halo), its halo refresh
plan (to, from, rows sent, rows received) and its contacts (pairs of ids) to a JSON file."""
import json
import sys

from mpi4py import MPI

from dembench.bench.beds import settled_bed
from dembench.config import scene_from_dict
from dembench.parallel.simulation import ParallelSimulation


def main(shape: str, n: int, out: str):
    comm = MPI.COMM_WORLD
    scene, p, _ = settled_bed(shape, n) if comm.Get_rank() == 0 else (None, None, None)
    scene = comm.bcast(scene, root=0)
    sim = ParallelSimulation(scene_from_dict({**scene, "search": "cells"}), p, comm)
    sim.run(0)
    ids = sim.particles.id
    con = sim.contacts
    null = MPI.PROC_NULL
    mine = {"rank": comm.Get_rank(), "ids": ids.tolist(), "n_owned": int(sim.n_owned),
            "plan": [[None if to == null else int(to), None if frm == null else int(frm), int(len(rows)),
                      int(recv.shape[0])] for to, frm, rows, _, _, recv in sim._plan],
            "contacts": sorted([int(ids[i]), int(ids[j])] for i, j in zip(con.i[:con.count], con.j[:con.count]))}
    every = comm.gather(mine, root=0)
    if comm.Get_rank() == 0:
        with open(out, "w") as fh:
            json.dump(every, fh)


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]), sys.argv[3])

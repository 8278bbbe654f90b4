"""Run under mpiexec by the tests: a deposition scene for STEPS steps on however many ranks; rank 0 writes
the per-step system contact counts, final positions (sorted by id) and energies to an .npz."""
import sys

import numpy as np
from mpi4py import MPI

from dembench.parallel.simulation import ParallelSimulation
from dembench.simulation import Simulation

SCENE = {"dt": 2e-7, "seed": 5, "gravity": [0.0, 0.0, -9.81],
         "material": {"restitution": 0.5, "friction": 0.5},
         "box": {"lo": [0.0, 0.0, 0.0], "hi": [0.016, 0.016, 0.016]},
         "generate": {"shape": "sphere", "count": 300, "axes": [0.8e-3], "size_spread": 0.0, "speed": 0.5,
                      "spacing": 1.001}}


R = 0.8e-3
# a spinning sphere on another, both sliding on the floor at 2 m/s across the middle of the box (the
# boundary between 2 ranks' blocks, pinned there by two spheres resting at the box's ends)
SLIDE = {"dt": 4e-7, "seed": 1, "gravity": [0.0, 0.0, -981.0],      # 100 g keeps the pair pressed
         "material": {"restitution": 0.5, "friction": 0.5},
         "box": {"lo": [0.0, 0.0, 0.0], "hi": [0.02, 0.004, 0.006]},
         "particle": [{"axes": [R], "position": [R, 0.002, R]},
                      {"axes": [R], "position": [0.02 - R, 0.002, R]},
                      {"axes": [R], "position": [0.0094, 0.002, R - 7e-8], "velocity": [2.0, 0.0, 0.0]},
                      {"axes": [R], "position": [0.0094, 0.002, 3 * R - 1.8e-7], "velocity": [2.0, 0.0, 0.0],
                       "angular_velocity": [0.0, 300.0, 0.0]}]}


def main(out: str, steps: int, shape: str):
    comm = MPI.COMM_WORLD
    scene = dict(SCENE)
    if shape == "slide":
        scene = SLIDE
    elif shape != "sphere":           # faster, so the non-spheres (smaller than their spacing) collide
        scene["generate"] = {**SCENE["generate"], "shape": shape, "axes": [0.8e-3, 0.64e-3, 0.48e-3], "speed": 3.0}
        if shape == "clump":
            scene["generate"]["members"] = 4
    sim = (ParallelSimulation.from_dict(scene, comm) if comm.Get_size() > 1 else Simulation.from_dict(scene))
    counts = []
    for _ in range(steps):
        sim.run(1)
        counts.append(sim.contact_count() if comm.Get_size() > 1 else sim.contacts.count)
    e = sim.energy()
    s = sim.summary()                 # the system's figures on every rank count
    scale = sim.energy_scale()
    p = sim.gather()
    if comm.Get_rank() == 0:
        np.savez(out, counts=np.array(counts), x=p.x, v=p.v, w=p.w, id=p.id, total=e["total"],
                 kinetic=e["kinetic"], summary=np.array([s["pairs"], s["contacts"], s["wall_contacts"], s["n"]]),
                 energy_scale=scale)


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]), sys.argv[3] if len(sys.argv) > 3 else "sphere")

"""One rank of a P-rank link-block run, stepped alone on one core: its own rows, then its halo copies in
the order ParallelSimulation holds them (parallel/layout.py), the halo held where it is.

What the rank computes is what the MPI rank computes: the search over own + halo rows (pairs of two halo
rows never formed), resolution and forces of those pairs, forces and motion for own rows only, walls
for own rows; the kernels see the same arrays with the same n_owned. What it does not do is communicate:
the halo is not refreshed (a settled bed's halo bodies move far less than the halo skin over a timed
run: bench/emulate.py measures and bounds it), no reduction, no migration. Its `timers` are the rank's
compute phases, timed as every Simulation times them; its communication is counted and modelled apart
(model/comm.py).
"""
from __future__ import annotations

from ..particles import Particles
from ..simulation import Simulation, System


class EmulatedRank(Simulation):
    """Simulation over `own` then `halo` rows with forces on the own rows only; `system`: the whole run's
    bodies' System (the kinds choose the kernels, as on every MPI rank)."""

    def __init__(self, scene, own: Particles, halo: Particles, system: System):
        super().__init__(scene, Particles.concat([own, halo]), system=system)
        self.n_owned = own.n

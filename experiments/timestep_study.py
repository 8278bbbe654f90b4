"""Time step against accuracy and cost: energy error of an elastic, frictionless gas against dt / dt_crit,
and the wall time per simulated second, by shape and resolver (issue 10, part 4).

usage: python experiments/timestep_study.py [--fractions 0.05,...] [--out results/timestep.csv]
Scene: 200 bodies (1:0.8:0.6 ellipsoids, or 1:1:0.2 disks) of 1 mm in a box, 1 m/s random velocities,
E = 45 GPa, restitution 1, friction 0, no gravity, over the same simulated time (2 ms) at every step size;
dt_crit is dembench's critical step for the scene (physics/material.py). Fractions above 1 run with
allow_unstable: the rows record where the run stops and why (the engine's guards: overlap, energy
blow-up, non-finite state).
"""
from __future__ import annotations

import argparse
import time

from dembench.io.meta import metadata
from dembench.io.store import append_rows
from dembench.paths import study_csv
from dembench.progress import Progress
from dembench.simulation import InstabilityError, Simulation

QUARTZ = {"density": 2650.0, "youngs_modulus": 4.5e10, "poisson_ratio": 0.25, "restitution": 1.0,
          "friction": 0.0}
SHAPES = {"ellipsoid 1:0.8:0.6": [1e-3, 0.8e-3, 0.6e-3], "disk 1:1:0.2": [1e-3, 1e-3, 0.2e-3]}
SIM_TIME = 2e-3
COLUMNS = ["shape", "resolver", "dt_fraction", "dt", "dt_crit", "steps", "status", "reason",
           "relative_energy_change", "max_overlap", "contact_steps", "wall_per_sim_second", "t_step",
           "version", "git", "host", "cpu", "timestamp"]


def gas(axes, resolver, dt=1e-9, allow_unstable=False):
    return {"dt": dt, "gravity": [0, 0, 0], "seed": 3, "material": QUARTZ, "resolver": resolver,
            "allow_unstable": allow_unstable, "max_overlap": 0.2,
            "box": {"lo": [0, 0, 0], "hi": [0.016, 0.016, 0.016]},
            "generate": {"shape": "ellipsoid", "count": 200, "axes": axes, "size_spread": 0.1, "speed": 1.0,
                         "spacing": 1.2}}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fractions", default="0.03,0.1,0.2,0.3,0.5,0.7,1.0,1.5,2.5,4")
    ap.add_argument("--resolvers", default="support,yan2010")
    ap.add_argument("--out", default=str(study_csv("timestep")))
    a = ap.parse_args()
    resolvers, fractions = a.resolvers.split(","), [float(f) for f in a.fractions.split(",")]
    total = len(SHAPES) * len(resolvers) * len(fractions)
    with Progress(total, "timestep study", unit="runs", announce=True) as bar:
        k = 0
        for shape, axes in SHAPES.items():
            crit = Simulation.from_dict(gas(axes, "support")).critical.dt
            for resolver in resolvers:
                for frac in fractions:
                    dt = frac * crit
                    steps = max(int(round(SIM_TIME / dt)), 1)
                    sim = Simulation.from_dict(gas(axes, resolver, dt, allow_unstable=frac > 1.0))
                    sim.run(0)
                    e0 = sim.energy()["total"]
                    row = dict(shape=shape, resolver=resolver, dt_fraction=frac, dt=dt, dt_crit=crit, steps=steps)
                    t0 = time.perf_counter()
                    try:
                        sim.run(steps)
                        row.update(status="ok", reason="",
                                   relative_energy_change=(sim.energy()["total"] - e0) / e0)
                    except InstabilityError as exc:
                        row.update(status="unstable", reason=str(exc), relative_energy_change=float("nan"))
                    wall = time.perf_counter() - t0
                    done = max(sim.counters["steps"], 1)
                    row.update(max_overlap=sim.max_overlap, contact_steps=sim.counters["contacts"],
                               wall_per_sim_second=wall / (done * dt), t_step=sim.wall_time / done, **metadata())
                    append_rows(a.out, [row], COLUMNS)
                    (bar.stage if row["status"] == "unstable" and frac <= 1.0 else bar.note)(
                        f"{shape} {resolver} dt = {frac:g} dt_crit: {row['status']} "
                        f"dE/E {row['relative_energy_change']:+.2e}, {row['wall_per_sim_second']:.3g} s per "
                        f"simulated s {row['reason'][:80]}")
                    k += 1
                    bar.update(k)


if __name__ == "__main__":
    main()

"""Energy conservation of elastic, frictionless ellipsoid contacts, by resolver.

usage: python experiments/energy_drift.py [--out results/energy_drift.csv]
Two scenes: one oblique collision of two spinning ellipsoids 1:0.8:0.6 (energy after / before), and the
test suite's elastic gas of 200 ellipsoids in a box (relative drift over 20,000 steps).
"""
from __future__ import annotations

import argparse
import itertools

from dembench.io.meta import metadata
from dembench.io.store import append_rows
from dembench.paths import study_csv
from dembench.progress import Progress
from dembench.simulation import Simulation

QUARTZ = {"density": 2650.0, "youngs_modulus": 4.5e10, "poisson_ratio": 0.25, "restitution": 1.0,
          "friction": 0.0}
AXES = [1e-3, 0.8e-3, 0.6e-3]
COLUMNS = ["scene", "resolver", "steps", "contact_steps", "relative_energy_change", "version", "git", "host",
           "cpu", "timestamp"]


LAW = "first-touch"     # the Hertz radius law these resolvers were compared under (physics/forces.py)


def collision(resolver):
    return {"dt": 1e-7, "gravity": [0, 0, 0], "material": QUARTZ, "resolver": resolver, "hertz_radius": LAW,
            "particle": [{"axes": AXES, "position": [0, 0, 0], "velocity": [0.5, 0, 0],
                          "orientation": [0.9, 0.3, 0.2, 0.1], "angular_velocity": [30.0, -50.0, 20.0]},
                         {"axes": AXES, "position": [2.1e-3, 0.3e-3, 0], "velocity": [-0.5, 0, 0],
                          "orientation": [0.5, -0.5, 0.5, 0.5]}]}, 30000


def gas(resolver):
    return {"dt": 1e-7, "gravity": [0, 0, 0], "seed": 3, "material": QUARTZ, "resolver": resolver,
            "hertz_radius": LAW, "box": {"lo": [0, 0, 0], "hi": [0.016, 0.016, 0.016]},
            "generate": {"shape": "ellipsoid", "count": 200, "axes": AXES, "size_spread": 0.1, "speed": 1.0,
                         "spacing": 1.2}}, 20000


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=str(study_csv("energy_drift")))
    a = ap.parse_args()
    cases = list(itertools.product((("spinning pair collision", collision), ("elastic gas of 200", gas)),
                                   ("support", "yan2010")))
    with Progress(len(cases), "energy drift", unit="runs", announce=True) as bar:
        for k, ((name, make), resolver) in enumerate(cases, 1):
            scene, steps = make(resolver)
            sim = Simulation.from_dict(scene)
            sim.run(0)
            e0 = sim.energy()["total"]
            sim.run(steps)
            change = (sim.energy()["total"] - e0) / e0
            row = dict(scene=name, resolver=resolver, steps=steps,
                       contact_steps=sim.counters["contacts"] + sim.counters["wall_contacts"],
                       relative_energy_change=change, **metadata())
            append_rows(a.out, [row], COLUMNS)
            bar.note(f"{name}, {resolver}: relative energy change {change:+.3e} "
                     f"({row['contact_steps']} contact-steps)")
            bar.update(k)


if __name__ == "__main__":
    main()

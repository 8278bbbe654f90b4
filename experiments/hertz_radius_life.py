"""The Hertz radius over a contact's life (issue 21, item 8), under each law of the scene key hertz_radius
(physics/forces.py): how far the R* a contact's force uses drifts from the curvature under it as a body
rolls, what that does to its stiffness and approach, and whether the law keeps energy.

usage: python experiments/hertz_radius_life.py [--out results/hertz_radius_life.csv]
                                               [--energy-out results/hertz_radius_energy.csv]
Rolling (hertz_radius_life.csv): one body on a floor under gravity, friction 0.5, set rolling about a
horizontal axis; every 50 steps the floor contact's R* as the force used it (the history's) against its R*
at the current contact point (wall_contact at the body's pose: what the resolver finds there now), for an
ellipsoid 1.2 x 0.96 x 0.72 mm on each of its three axes, rolling about the other two, and a
poly-ellipsoid of the beds, under the first-touch and the tracked law. At the contact's load F Hertz's
stiffness is (6 F E*^2 R*)^(1/3) and its approach d_H = (3F / 4E* sqrt(R*))^(2/3), so against the local R*:
    stiffness_error = (R*_used / R*_local)^(1/3) - 1
    approach_error  = (depth - d_H) / rest depth,   d_H = elastic depth (R*_used / R*_local)^(1/3)
the rest depth being Hertz's under the body's weight at its first touch (first-touch: elastic depth =
depth; tracked: R*_used = R*_local and the approach is off by the offset; relative to the depth itself
the error would grow without bound where the roll unloads the contact).
Energy (hertz_radius_energy.csv): an elastic frictionless ellipsoid spinning about its long axis on a floor
under 200 g, every law: at 300 rad/s it rocks on its c pole, always touching; at 1500 rad/s it rocks far
enough to hop, R* changing by a third. The largest change of the total energy over the run, relative to
its kinetic energy at the start.
One row per sample or run; the summary on stdout.
"""
from __future__ import annotations

import argparse
import math

import numpy as np

from dembench.bench.beds import PAPER_MATERIAL, SHAPE_AXES
from dembench.config import HERTZ_RADIUS
from dembench.io.meta import metadata
from dembench.io.store import append_rows
from dembench.paths import study_csv
from dembench.quaternion import multiply
from dembench.shapes import wall_contact
from dembench.simulation import Simulation

COLUMNS = ["law", "shape", "rests_on", "rolls_about", "step", "time", "angle", "used_radius", "local_radius",
           "stiffness_error", "approach_error", "depth", "offset", "version", "git", "host", "cpu", "timestamp"]
ENERGY_COLUMNS = ["law", "shape", "spin", "gravity", "steps", "time", "samples", "in_contact", "radius_min",
                  "radius_max", "energy_change", "version", "git", "host", "cpu", "timestamp"]
ROLL_LAWS = ("first-touch", "tracked")
H = math.sqrt(0.5)
# orientation putting body axis k downwards (the contact on it) and the roll axis: (label, q, spin axis)
CASES = {"c": (1.0, 0.0, 0.0, 0.0), "b": (H, H, 0.0, 0.0), "a": (H, 0.0, H, 0.0)}


DOWN = {"a": 0, "b": 1, "c": 2}      # which ellipsoid semi-axis (a, b, c) each case puts downwards


def _scene(axes, q, spin_axis, spin: float, down: int, law: str = "tracked") -> dict:
    e = (list(axes) * 3)[:3] if len(axes) < 3 else [axes[0], axes[2], axes[4]] if len(axes) == 6 else list(axes)
    c = e[down] - 1e-8                          # resting on that semi-axis, touching the floor
    w = [spin if k == spin_axis else 0.0 for k in range(3)]
    return {"dt": 1.0, "steps": 0, "gravity": [0.0, 0.0, -9.81], "seed": 1, "resolver": "support",
            "material": dict(PAPER_MATERIAL, restitution=0.5), "allow_unstable": True, "hertz_radius": law,
            "box": {"lo": [-0.05, -0.05, 0.0], "hi": [0.05, 0.05, 0.05], "walls": ["z-"]},
            "particle": [{"axes": list(axes), "position": [0.0, 0.0, c], "orientation": list(q),
                          "angular_velocity": w}]}


def _simulation(scene: dict) -> Simulation:
    """The scene at 0.2 of its critical step."""
    scene["dt"] = 0.2 * Simulation.from_dict(scene).critical.dt
    scene["allow_unstable"] = False
    return Simulation.from_dict(scene)


def roll(shape: str, rests_on: str, spin_axis: int, law: str, steps: int = 100000, every: int = 50,
         spin: float = 300.0):
    """Rows of one roll under `law`: the body dropped onto the floor resting on `rests_on`, spun about
    world axis `spin_axis`, sampled every `every` steps while it touches the floor."""
    sim = _simulation(_scene(SHAPE_AXES[shape], CASES[rests_on], spin_axis, spin, DOWN[rests_on], law))
    weight = float(sim.particles.mass[0]) * 9.81
    rest = None
    rows = []
    q0 = sim.particles.q[0].copy()
    for k in range(steps // every):
        sim.run(every)
        con = sim.wall_contacts
        if con.count == 0:
            continue
        slot = int(con.j[0])
        used, offset = float(sim.history.wall_radius[0, slot]), float(sim.history.wall_offset[0, slot])
        p = sim.particles
        here = wall_contact(int(p.kind[0]), p.axes[0], multiply(p.q, p.shape_q)[0], p.x[0], [0.0, 0.0, 1.0], 0.0)
        depth = float(con.depth[0])
        if here is None or used <= 0.0 or here.radius <= 0.0 or depth + offset <= 0.0:
            continue
        local = here.radius
        if rest is None:
            rest = (3.0 * weight / (4.0 * sim.law.e_star * math.sqrt(local))) ** (2.0 / 3.0)
        hertz = (depth + offset) * (used / local) ** (1 / 3)
        dot = abs(float(np.dot(q0, sim.particles.q[0])))
        rows.append(dict(law=law, shape=shape, rests_on=rests_on, rolls_about="xyz"[spin_axis],
                         step=sim.step_count, time=sim.time, angle=2.0 * math.degrees(math.acos(min(dot, 1.0))),
                         used_radius=used, local_radius=local, stiffness_error=(used / local) ** (1 / 3) - 1.0,
                         approach_error=(depth - hertz) / rest,
                         depth=depth, offset=offset))
    return rows


def spin_energy(law: str, spin: float = 300.0, gravity: float = 2000.0, steps: int = 40000, every: int = 100,
                shape: str = "ellipsoid") -> dict:
    """The energy row of an elastic (restitution 1), frictionless body spun at `spin` rad/s about its long
    axis on a floor under `gravity` m/s^2, under `law`."""
    scene = _scene(SHAPE_AXES[shape], CASES["c"], 0, spin, DOWN["c"], law)
    scene["material"] = dict(PAPER_MATERIAL, restitution=1.0, friction=0.0)
    scene["gravity"] = [0.0, 0.0, -gravity]
    sim = _simulation(scene)
    sim.run(1)
    e0 = sim.energy()
    worst, touching, radii = 0.0, 0, []
    for _ in range(steps // every):
        sim.run(every)
        change = (sim.energy()["total"] - e0["total"]) / e0["kinetic"]
        worst = change if abs(change) > abs(worst) else worst
        if sim.wall_contacts.count:
            touching += 1
            radii.append(float(sim.wall_contacts.radius[0]))
    return dict(law=law, shape=shape, spin=spin, gravity=gravity, steps=sim.step_count, time=sim.time,
                samples=steps // every, in_contact=touching, radius_min=min(radii, default=float("nan")),
                radius_max=max(radii, default=float("nan")), energy_change=worst)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=str(study_csv("hertz_radius_life")))
    ap.add_argument("--energy-out", default=str(study_csv("hertz_radius_energy")))
    a = ap.parse_args()
    cases = [("ellipsoid", rest, axis) for rest in ("c", "b", "a") for axis in (0, 1)] + [("poly-ellipsoid", "c", 0)]
    for law in ROLL_LAWS:
        for shape, rest, axis in cases:
            rows = roll(shape, rest, axis, law)
            for r in rows:
                r.update(metadata())
            append_rows(a.out, rows, COLUMNS)
            what = f"{law}: {shape} on {rest}, rolling about {'xyz'[axis]}"
            if rows:
                err = np.array([r["stiffness_error"] for r in rows])
                app = np.array([r["approach_error"] for r in rows])
                print(f"{what}: {len(rows)} samples, rolled to {max(r['angle'] for r in rows):.0f} deg; stiffness "
                      f"error median {np.median(np.abs(err)):.2%}, worst {err[np.argmax(np.abs(err))]:+.2%}; "
                      f"approach error worst {app[np.argmax(np.abs(app))]:+.2%}")
            else:
                print(f"{what}: no floor contact sampled")
    for spin in (300.0, 1500.0):
        for law in HERTZ_RADIUS:
            row = spin_energy(law, spin)
            append_rows(a.energy_out, [dict(row, **metadata())], ENERGY_COLUMNS)
            print(f"{law}: elastic frictionless ellipsoid spun at {spin:.0f} rad/s under 200 g, in contact "
                  f"{row['in_contact']}/{row['samples']} samples, R* {1e3 * row['radius_min']:.3g}-"
                  f"{1e3 * row['radius_max']:.3g} mm: energy change {row['energy_change']:+.2e} of its kinetic")


if __name__ == "__main__":
    main()

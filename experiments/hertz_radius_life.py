"""The Hertz radius held over a contact's life against the local one (issue 21, item 8): how far the R*
frozen at first touch drifts from the curvature under the contact as a body rolls, and the normal
stiffness error that makes (Hertz: k ~ sqrt(R*), so the error is sqrt(R*_held / R*_local) - 1).

usage: python experiments/hertz_radius_life.py [--out results/hertz_radius_life.csv]
One body on a floor under gravity, friction 0.5, set rolling about a horizontal axis; every 50 steps the
floor contact's held R* (the tangential history's, which the force uses) and its R* at the current contact
point (wall_contact at the body's pose: what the resolver finds there now), for an ellipsoid 1.2 x 0.96 x 0.72 mm on each of its three
axes, rolling about the other two, and a poly-ellipsoid of the beds. One row per sample; the summary on stdout.
"""
from __future__ import annotations

import argparse
import math

import numpy as np

from dembench.bench.beds import PAPER_MATERIAL, SHAPE_AXES
from dembench.io.meta import metadata
from dembench.io.store import append_rows
from dembench.paths import study_csv
from dembench.quaternion import multiply
from dembench.shapes import wall_contact
from dembench.simulation import Simulation

COLUMNS = ["shape", "rests_on", "rolls_about", "step", "time", "angle", "held_radius", "local_radius",
           "stiffness_error", "depth", "version", "git", "host", "cpu", "timestamp"]
H = math.sqrt(0.5)
# orientation putting body axis k downwards (the contact on it) and the roll axis: (label, q, spin axis)
CASES = {"c": (1.0, 0.0, 0.0, 0.0), "b": (H, H, 0.0, 0.0), "a": (H, 0.0, H, 0.0)}


DOWN = {"a": 0, "b": 1, "c": 2}      # which ellipsoid semi-axis (a, b, c) each case puts downwards


def _scene(axes, q, spin_axis, spin: float, down: int) -> dict:
    e = (list(axes) * 3)[:3] if len(axes) < 3 else [axes[0], axes[2], axes[4]] if len(axes) == 6 else list(axes)
    c = e[down] - 1e-8                          # resting on that semi-axis, touching the floor
    w = [spin if k == spin_axis else 0.0 for k in range(3)]
    return {"dt": 1.0, "steps": 0, "gravity": [0.0, 0.0, -9.81], "seed": 1, "resolver": "support",
            "material": dict(PAPER_MATERIAL, restitution=0.5), "allow_unstable": True,
            "box": {"lo": [-0.05, -0.05, 0.0], "hi": [0.05, 0.05, 0.05], "walls": ["z-"]},
            "particle": [{"axes": list(axes), "position": [0.0, 0.0, c], "orientation": list(q),
                          "angular_velocity": w}]}


def roll(shape: str, rests_on: str, spin_axis: int, steps: int = 100000, every: int = 50, spin: float = 300.0):
    """Rows of one roll: the body dropped onto the floor resting on `rests_on`, spun about world axis
    `spin_axis`, sampled every `every` steps while it touches the floor."""
    axes = SHAPE_AXES[shape]
    scene = _scene(axes, CASES[rests_on], spin_axis, spin, DOWN[rests_on])
    probe = Simulation.from_dict(scene)
    scene["dt"] = 0.2 * probe.critical.dt
    scene["allow_unstable"] = False
    sim = Simulation.from_dict(scene)
    rows = []
    q0 = sim.particles.q[0].copy()
    for k in range(steps // every):
        sim.run(every)
        con = sim.wall_contacts
        if con.count == 0:
            continue
        held = float(sim.history.wall_radius[0, int(con.j[0])])
        p = sim.particles
        here = wall_contact(int(p.kind[0]), p.axes[0], multiply(p.q, p.shape_q)[0], p.x[0], [0.0, 0.0, 1.0], 0.0)
        if here is None:
            continue
        local = here.radius
        if held <= 0.0 or local <= 0.0:
            continue
        dot = abs(float(np.dot(q0, sim.particles.q[0])))
        rows.append(dict(shape=shape, rests_on=rests_on, rolls_about="xyz"[spin_axis], step=sim.step_count,
                         time=sim.time, angle=2.0 * math.degrees(math.acos(min(dot, 1.0))), held_radius=held,
                         local_radius=local, stiffness_error=math.sqrt(held / local) - 1.0,
                         depth=float(con.depth[0])))
    return rows


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=str(study_csv("hertz_radius_life")))
    a = ap.parse_args()
    cases = [("ellipsoid", rest, axis) for rest in ("c", "b", "a") for axis in (0, 1)] + [("poly-ellipsoid", "c", 0)]
    for shape, rest, axis in cases:
        rows = roll(shape, rest, axis)
        for r in rows:
            r.update(metadata())
        append_rows(a.out, rows, COLUMNS)
        if rows:
            err = np.array([r["stiffness_error"] for r in rows])
            print(f"{shape} on {rest}, rolling about {'xyz'[axis]}: {len(rows)} samples, rolled to "
                  f"{max(r['angle'] for r in rows):.0f} deg; stiffness error from the held R*: median "
                  f"{np.median(np.abs(err)):.1%}, worst {err[np.argmax(np.abs(err))]:+.1%}")
        else:
            print(f"{shape} on {rest}, rolling about {'xyz'[axis]}: no floor contact sampled")


if __name__ == "__main__":
    main()

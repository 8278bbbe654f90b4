"""Does an impact conserve energy as it should? Elastic, frictionless impacts of two bodies by resolver,
aspect ratio, grain size and speed (issue 10, part 3: the impact rows of the stability map).

usage: python experiments/impact_study.py [--seeds 4] [--out results/impact.csv]
(the touching poses: dembench/bench/reference_contact.py)
Scene: two equal bodies (1:0.8:0.6 ellipsoids, 1:1:0.1 disks, 1:0.1:0.1 needles; major semi-axis 1 mm or
10 um, quartz), 2% of the thickness c apart, approaching along their centre line at 1 m/s or 1 cm/s, in
two poses: `random` (random orientations, placed touching along a random common normal by the tests'
`touching_pose`, then moved apart) and `parallel` (the second body turned 0.01 rad from the first about
a random axis, the centre line along their shortest axes: disks face to face, needles side by side, the
near-degenerate contacts where the deepest point can hop). No gravity, restitution 1, friction 0,
dt = 0.2 dt_crit, stepped one step at a time until the bodies have separated for 20 steps.
Measured: the kinetic energy change over the impact (translation + rotation, relative; it must be ~0),
the largest overlap (relative to c), and, between consecutive steps in contact, the largest jump of the
contact point (relative to c), of the normal (rad) and of the Hertz radius R* the resolver gives for the
current geometry (ratio; the force holds the R* of the first touch, `radius_held` is its ratio to the
resolver's R* at the deepest overlap).
Outcome: `conserves` (|dE| <= 1e-3), `gains energy`, `loses energy`, `missed` (never in contact, or it
passed through: overlap past half of c), `stopped` (a guard ended the run; its reason in the row).
Failure modes named in `modes`: `point jumps` (the contact point moved more than 1% of c in one step,
where the bodies move ~1e-4 c), `normal jumps` (> 0.05 rad in one step), `curvature jumps` (R* changed
by more than 1.5x in one step).
"""
from __future__ import annotations

import argparse
import itertools
import math

import numpy as np

from dembench.bench.reference_contact import touching_pose
from dembench.io.meta import metadata
from dembench.io.store import append_rows
from dembench.paths import study_csv
from dembench.progress import Progress
from dembench.quaternion import to_matrix
from dembench.shapes import contact
from dembench.simulation import InstabilityError, Simulation

SHAPES = {"ellipsoid 1:0.8:0.6": (1.0, 0.8, 0.6), "disk 1:1:0.1": (1.0, 1.0, 0.1), "needle 1:0.1:0.1": (1.0, 0.1, 0.1)}
SIZES = (1e-3, 1e-5)
SPEEDS = (1.0, 0.01)
POSES = ("random", "parallel")
TILT = 0.01                 # rad, the parallel pose
VARIANTS = (("support", "support", False), ("yan2010", "yan2010", False), ("yan2010-f32", "yan2010-f32", False),
            ("yan2010+paper-thresholds", "yan2010", True))
QUARTZ = {"density": 2650.0, "youngs_modulus": 4.5e10, "poisson_ratio": 0.25, "restitution": 1.0, "friction": 0.0}
GAP = 0.02                  # initial gap, of c
APART_STEPS = 20
COLUMNS = ["resolver", "shape", "size", "speed", "pose", "seed", "outcome", "modes", "reason", "energy_change",
           "overlap_max", "point_jump", "normal_jump", "radius_jump", "radius_held", "contact_steps", "steps",
           "version", "git", "host", "cpu", "timestamp"]


def _quat(axis, angle):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    return np.concatenate([[math.cos(0.5 * angle)], math.sin(0.5 * angle) * axis])


def _qmul(a, b):
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return np.array([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])


def _support_height(q, ax, u):
    """h(u) = sqrt(u^T R diag(ax^2) R^T u) of an ellipsoid at the origin."""
    R = np.empty((3, 3))
    to_matrix(q, R)
    return float(np.sqrt(u @ R @ np.diag(np.square(ax)) @ R.T @ u))


def pose(kind, seed, ax):
    """(q1, q2, w, d, g): orientations, the unit centre line, the centre distance (GAP c apart along the
    normal) and how far the bodies travel along w before they touch (m)."""
    if kind == "random":
        q1, q2, w, t0, u = touching_pose(seed, ax, ax)
        g = GAP * ax[2] / abs(float(np.dot(u, w)))
        return q1, q2, w, t0 + g, g
    rng = np.random.default_rng(1000 + seed)
    q1 = rng.normal(size=4)
    q1 /= np.linalg.norm(q1)
    q2 = _qmul(q1, _quat(rng.normal(size=3), TILT))
    R = np.empty((3, 3))
    to_matrix(q1, R)
    w = R[:, 2].copy()
    return q1, q2, w, _support_height(q1, ax, w) + _support_height(q2, ax, w) + GAP * ax[2], GAP * ax[2]


def impact_scene(ratios, size, speed, kind, seed, resolver, paper):
    """(scene dict, the distance the bodies close along their centre line before touching, m)."""
    ax = [size * r for r in ratios]
    q1, q2, w, d, gap = pose(kind, seed, ax)
    centre = np.full(3, 4.0 * size)
    x1, x2 = centre - 0.5 * d * w, centre + 0.5 * d * w
    return {"dt": 1e-12, "gravity": [0, 0, 0], "resolver": resolver, "paper_thresholds": paper,
            "material": QUARTZ, "max_overlap": 0.5, "hertz_radius": "first-touch",     # radius_held measures it
            "particle": [{"axes": ax, "position": list(x1), "orientation": list(q1), "velocity": list(0.5 * speed * w)},
                         {"axes": ax, "position": list(x2), "orientation": list(q2), "velocity": list(-0.5 * speed * w)}]}, gap


def local_radius(sim, resolver, paper) -> float:
    """The resolver's Hertz radius R* (m) for the pair's current geometry (nan when apart)."""
    p = sim.particles
    got = contact(1, p.axes[0], p.q[0], p.x[0], 1, p.axes[1], p.q[1], p.x[1], method=resolver, paper_thresholds=paper)
    return got.radius if got is not None else math.nan


def impact_run(ratios, size, speed, kind, seed, resolver, paper) -> dict:
    data, gap = impact_scene(ratios, size, speed, kind, seed, resolver, paper)
    data["dt"] = 0.2 * Simulation.from_dict(data).critical.dt
    sim = Simulation.from_dict(data)
    c = size * ratios[2]
    e0 = sim.energy()["kinetic"]
    # generous cap: twice the time to close the gap plus 40 Hertz contact times at the needle side's R* = c
    m = float(sim.particles.mass[0])
    t_c = 2.868 * ((0.5 * m) ** 2 / (c * sim.law.e_star ** 2 * speed)) ** 0.2
    cap = int((2 * gap / speed + 40 * t_c) / data["dt"]) + 100
    row = dict(steps=0, reason="", modes="", overlap_max=0.0, point_jump=0.0, normal_jump=0.0, radius_jump=1.0,
               radius_held=math.nan, contact_steps=0)
    prev, apart = None, 0
    try:
        for k in range(cap):
            sim.run(1)
            con = sim.contacts
            if con.count:
                p, n, r = con.point[0].copy(), con.normal[0].copy(), local_radius(sim, resolver, paper)
                if float(con.depth[0]) / c > row["overlap_max"]:
                    row["overlap_max"] = float(con.depth[0]) / c
                    row["radius_held"] = float(con.radius[0]) / r
                if prev is not None:
                    row["point_jump"] = max(row["point_jump"], float(np.linalg.norm(p - prev[0])) / c)
                    row["normal_jump"] = max(row["normal_jump"],
                                             math.acos(min(1.0, max(-1.0, float(np.dot(n, prev[1]))))))
                    if r == r and prev[2] == prev[2]:
                        row["radius_jump"] = max(row["radius_jump"], max(r / prev[2], prev[2] / r))
                prev = (p, n, r)
                row["contact_steps"] += 1
                apart = 0
            else:
                prev = None
                if row["contact_steps"]:
                    apart += 1
                    if apart >= APART_STEPS:
                        break
        row["steps"] = k + 1
        de = sim.energy()["kinetic"] / e0 - 1.0
        row["energy_change"] = de
        if row["contact_steps"] == 0 or row["overlap_max"] > 0.5:
            row["outcome"] = "missed"
        else:
            row["outcome"] = "conserves" if abs(de) <= 1e-3 else "gains energy" if de > 0 else "loses energy"
    except InstabilityError as exc:
        row.update(outcome="stopped", reason=str(exc), energy_change=math.nan, steps=sim.step_count)
    modes = [name for name, bad in (("point jumps", row["point_jump"] > 1e-2), ("normal jumps", row["normal_jump"] > 0.05),
                                    ("curvature jumps", row["radius_jump"] > 1.5)) if bad]
    row["modes"] = ", ".join(modes)
    return row


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=4)
    ap.add_argument("--out", default=str(study_csv("impact")))
    a = ap.parse_args()
    cases = list(itertools.product(SHAPES.items(), SIZES, SPEEDS, [(k, s) for k in POSES for s in range(a.seeds)],
                                   VARIANTS))
    with Progress(len(cases), "impact study", unit="runs", announce=True) as bar:
        for k, ((shape, ratios), size, speed, (kind, seed), (label, resolver, paper)) in enumerate(cases, 1):
            row = impact_run(ratios, size, speed, kind, seed, resolver, paper)
            row.update(resolver=label, shape=shape, size=size, speed=speed, pose=kind, seed=seed)
            append_rows(a.out, [dict(row, **metadata())], COLUMNS)
            (bar.stage if row["outcome"] == "stopped" else bar.note)(
                f"{shape}, {size * 1e3:g} mm, {speed:g} m/s, {kind} {seed}, {label}: {row['outcome']} "
                f"dE {row['energy_change']:+.1e}, overlap {row['overlap_max']:.1e} c, jumps: point "
                f"{row['point_jump']:.1e} c, normal {row['normal_jump']:.1e}, R* x{row['radius_jump']:.2f}, held/local "
                f"{row['radius_held']:.2f} ({row['contact_steps']} steps in contact) {row['modes']} "
                f"{row['reason'][:60]}")
            bar.update(k)


if __name__ == "__main__":
    main()

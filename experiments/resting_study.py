"""Does a resting contact stay at rest? One body lying on another on the floor, by resolver, grain size
(the overlap scale), aspect ratio and distance from the world origin (issue 10, part 3: a row set of the
stability map).

usage: python experiments/resting_study.py [--out results/resting.csv]
Scene: two equal bodies (1:0.8:0.6 ellipsoids, 1:1:0.1 disks, 1:0.1:0.1 needles; major semi-axis 1 mm,
0.1 mm or 10 um), both lying flat (shortest axis vertical, aligned: by symmetry the true normal is
vertical, so a sideways drift is the resolver's), the top one on the bottom one, released
touching, gravity, restitution 0.5, friction 0.5, dt = 0.2 dt_crit, 40 contact periods of simulated time;
the scene at the origin (its box from (0, 0, 0)) or 10 cm from it along x and y (`offset`, m), which only
a resolver working in world coordinates can tell apart.
Outcome: `at rest` (the top body moved less than 1e-3 of its thickness sideways and its speed is below 1e-3
of sqrt(g c)), `explodes` (it was thrown up by more than 1% of its thickness at some time: a spurious
overlap), `slides` (it moved sideways: a spurious tangential force from a wrong normal), `falls through`
(it sank by more than half its thickness: the contact was missed), `contact lost` (resting, but no contact
at the last step: it is dropped and found again), `chatter` (still bouncing), `stopped` (a guard ended the
run: its reason is in the row). The equilibrium overlap and the largest rise (`thrown`) are relative to
the smallest semi-axis c.
"""
from __future__ import annotations

import argparse
import itertools
import math

import numpy as np

from dembench.io.meta import metadata
from dembench.io.store import append_rows
from dembench.paths import study_csv
from dembench.progress import Progress
from dembench.simulation import InstabilityError, Simulation

SHAPES = {"ellipsoid 1:0.8:0.6": (1.0, 0.8, 0.6), "disk 1:1:0.1": (1.0, 1.0, 0.1), "needle 1:0.1:0.1": (1.0, 0.1, 0.1)}
SIZES = (1e-3, 1e-4, 1e-5)
OFFSETS = (0.0, 0.1)
VARIANTS = (("support", "support", False), ("yan2010", "yan2010", False), ("yan2010-f32", "yan2010-f32", False),
            ("yan2010-f32-world", "yan2010-f32-world", False), ("yan2010+paper-thresholds", "yan2010", True))
CHUNKS = 40
COLUMNS = ["resolver", "shape", "size", "offset", "outcome", "reason", "overlap", "sideways", "sink", "thrown",
           "speed", "steps", "version", "git", "host", "cpu", "timestamp"]


def scene(ratios, size, resolver, paper, offset=0.0):
    a = [size * r for r in ratios]
    c = a[2]
    o = offset
    return {"dt": 1e-12, "gravity": [0, 0, -9.81], "resolver": resolver, "paper_thresholds": paper,
            "material": {"restitution": 0.5, "friction": 0.5},
            "box": {"lo": [o, o, 0], "hi": [o + 6 * size, o + 6 * size, 6 * size]},
            "particle": [{"axes": a, "position": [o + 3 * size, o + 3 * size, c], "orientation": [1, 0, 0, 0]},
                         {"axes": a, "position": [o + 3 * size, o + 3 * size, 3 * c], "orientation": [1, 0, 0, 0]}]}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(study_csv("resting")))
    a = ap.parse_args()
    cases = list(itertools.product(SHAPES.items(), SIZES, OFFSETS, VARIANTS))
    with Progress(len(cases), "resting study", unit="runs", announce=True) as bar:
        for k, ((shape, ratios), size, offset, (label, resolver, paper)) in enumerate(cases, 1):
            row = resting_run(ratios, size, resolver, paper, offset)
            row.update(resolver=label, shape=shape, size=size, offset=offset)
            append_rows(a.out, [dict(row, **metadata())], COLUMNS)
            (bar.stage if row["outcome"] == "stopped" else bar.note)(
                f"{shape}, {size * 1e3:g} mm, {offset:g} m off, {label}: {row['outcome']} (overlap "
                f"{row['overlap']:.2e} of c, thrown {row['thrown']:.1e} c, {row['steps']} steps) {row['reason'][:70]}")
            bar.update(k)


def resting_run(ratios, size, resolver, paper, offset):
    """One resting pair: the row's measured fields (outcome, overlap, sideways, sink, thrown, speed, steps,
    reason)."""
    data = scene(ratios, size, resolver, paper, offset)
    probe = Simulation.from_dict(data)
    p = probe.particles
    c = size * ratios[2]
    # Hertz: the contact's period sqrt(m* / k), k = 1.5 F / delta at the self-weight F = m g
    e_star, r_star = probe.law.e_star, 0.5 * size * ratios[0] ** 2 / ratios[2]
    f = float(p.mass[1]) * 9.81
    delta = (f / (4.0 / 3.0 * e_star * math.sqrt(r_star))) ** (2.0 / 3.0)
    period = 2 * math.pi * math.sqrt(0.5 * float(p.mass[1]) * delta / (1.5 * f))
    data["dt"] = 0.2 * probe.critical.dt
    steps = CHUNKS * (int(40 * period / data["dt"] / CHUNKS) + 1)
    sim = Simulation.from_dict(data)
    x0 = sim.particles.x[1].copy()
    row = dict(steps=steps, reason="")
    thrown = 0.0
    try:
        for _ in range(CHUNKS):
            sim.run(steps // CHUNKS)
            thrown = max(thrown, float(sim.particles.x[1, 2] - x0[2]) / c)
        x = sim.particles.x[1]
        side = float(np.hypot(*(x[:2] - x0[:2]))) / c
        sink = float(x0[2] - x[2]) / c
        speed = float(np.linalg.norm(sim.particles.v[1])) / math.sqrt(9.81 * c)
        con = sim.contacts
        overlap = float(con.depth[:con.count].max()) / c if con.count else 0.0
        outcome = ("explodes" if thrown > 1e-2 else "falls through" if sink > 0.5 else
                   "contact lost" if con.count == 0 else "slides" if side > 1e-3 else
                   "at rest" if speed < 1e-3 else "chatter")
        row.update(outcome=outcome, overlap=overlap, sideways=side, sink=sink, thrown=thrown, speed=speed)
    except InstabilityError as exc:
        row.update(outcome="stopped", reason=str(exc), overlap=math.nan, sideways=math.nan, sink=math.nan,
                   thrown=thrown, speed=math.nan)
    return row


if __name__ == "__main__":
    main()

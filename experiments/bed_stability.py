"""Does a settled bed stay settled? The paper's explosion (§2.3: "a low-precision solver can lead to
numerical instability or spurious explosion of particles") looked for in a bed rather than a pair
(issue 10, part 3).

usage: python experiments/bed_stability.py [--n 500] [--steps 2000] [--out results/bed_stability.csv]
Scene: the settled bed of n ellipsoids (1.2 x 0.96 x 0.72 mm +- 1/6, quartz, restitution 0.5, friction
0.5, dt = 0.2 dt_crit; the beds of `dembench sweep`) as deposited, with its box from the origin, or the
same bed moved 10 cm along x and y (`offset`, m), run `steps` steps with each resolver. Recorded at the
start and the end: the median and 99th-percentile speed, the contact count and the largest overlap; and
the outcome: `settled` (median speed below 10x its start and at least 90% of the contacts kept),
`boils` (not settled, but below 1 cm/s), `explodes` (median speed above 1 cm/s: grains thrown out of the
bed), `stopped` (a guard ended the run; its reason in the row).
"""
from __future__ import annotations

import argparse
import copy

import numpy as np

from dembench.bench.beds import settled_bed
from dembench.config import scene_from_dict
from dembench.io.meta import metadata
from dembench.io.store import append_rows
from dembench.paths import study_csv
from dembench.progress import Progress
from dembench.simulation import InstabilityError, Simulation

RESOLVERS = ("support", "yan2010", "yan2010-f32", "yan2010-f32-world")
OFFSETS = (0.0, 0.1)
COLUMNS = ["shape", "n", "offset", "resolver", "steps", "outcome", "reason", "speed_median_start", "speed_median",
           "speed_p99", "contacts_start", "contacts", "overlap_max_start", "overlap_max", "version", "git", "host",
           "cpu", "timestamp"]


def moved(scene: dict, particles, offset: float):
    """The bed's scene and particles moved by `offset` (m) along x and y."""
    scene = copy.deepcopy(scene)
    box = scene["box"]
    box["lo"] = [box["lo"][0] + offset, box["lo"][1] + offset, box["lo"][2]]
    box["hi"] = [box["hi"][0] + offset, box["hi"][1] + offset, box["hi"][2]]
    p = particles.copy()
    p.x[:, :2] += offset
    return scene, p


def state(sim: Simulation):
    """(median speed m/s, 99th-percentile speed m/s, contacts, largest overlap m)."""
    v = np.linalg.norm(sim.particles.v[:sim.n_owned], axis=1)
    c = sim.contacts
    return (float(np.median(v)), float(np.quantile(v, 0.99)), int(c.count),
            float(c.depth[:c.count].max()) if c.count else 0.0)


def bed_run(scene: dict, particles, resolver: str, steps: int) -> dict:
    sim = Simulation(scene_from_dict(dict(scene, resolver=resolver)), particles.copy())
    sim.run(0)
    v0, _, c0, d0 = state(sim)
    row = dict(steps=steps, reason="", speed_median_start=v0, contacts_start=c0, overlap_max_start=d0)
    try:
        sim.run(steps)
    except InstabilityError as exc:
        row.update(outcome="stopped", reason=str(exc))
    v, v99, c, d = state(sim)
    row.update(speed_median=v, speed_p99=v99, contacts=c, overlap_max=d)
    if row.get("outcome") != "stopped":
        row["outcome"] = ("settled" if v < 10 * v0 and c >= 0.9 * c0 else "explodes" if v > 1e-2 else "boils")
    return row


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=500)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--shape", default="ellipsoid")
    ap.add_argument("--out", default=str(study_csv("bed_stability")))
    a = ap.parse_args()
    base_scene, base, _ = settled_bed(a.shape, a.n, log=print)
    total = len(OFFSETS) * len(RESOLVERS)
    with Progress(total, "bed stability", unit="runs", announce=True) as bar:
        k = 0
        for offset in OFFSETS:
            scene, particles = moved(base_scene, base, offset)
            for resolver in RESOLVERS:
                row = bed_run(scene, particles, resolver, a.steps)
                row.update(shape=a.shape, n=a.n, offset=offset, resolver=resolver)
                append_rows(a.out, [dict(row, **metadata())], COLUMNS)
                (bar.stage if row["outcome"] == "stopped" else bar.note)(
                    f"{a.shape} bed of {a.n}, {offset:g} m off, {resolver}: {row['outcome']} (median speed "
                    f"{row['speed_median_start']:.2e} -> {row['speed_median']:.2e} m/s, contacts "
                    f"{row['contacts_start']} -> {row['contacts']}, largest overlap {row['overlap_max_start']:.2e} "
                    f"-> {row['overlap_max']:.2e} m) {row['reason'][:80]}")
                k += 1
                bar.update(k)


if __name__ == "__main__":
    main()

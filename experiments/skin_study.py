"""Verlet skin and rebuild rule against cost and missed contacts, on a flowing sphere scene (issue 10,
part 4).

usage: python experiments/skin_study.py [--n 3000] [--steps 2000] [--out results/skin.csv]
Scene: n spheres (r = 1 mm +- 20%) on a lattice with 5 m/s random velocities (a rapid granular flow) in
a box (they collide, pile up and flow), dt = 0.2 dt_crit. For each skin (a fraction of the largest
radius) and rule — dembench's displacement rule (rebuild when the two largest displacements sum past the
skin) or a fixed interval (rebuild every N steps, which some codes offer) — the run's search cost per step
and list builds, and at every step the contacts the list missed: pairs overlapping now (cells at the same
positions) that the list did not return. The displacement rule must miss none; `cells` alone is the
no-list reference.
"""
from __future__ import annotations

import argparse

from dembench.io.meta import metadata
from dembench.io.store import append_rows
from dembench.paths import study_csv
from dembench.progress import Progress
from dembench.search import STRATEGIES
from dembench.search.verlet import VerletList
from dembench.simulation import InstabilityError, Simulation

COLUMNS = ["search", "rule", "skin_fraction", "n", "steps", "status", "reason", "t_neighbor", "t_step", "builds",
           "missed", "missed_steps", "contacts", "version", "git", "host", "cpu", "timestamp"]


def scene(n: int, search: str, skin: float | None) -> dict:
    side = 2.4e-3 * 1.25 * round(n ** (1 / 3) + 0.5)
    return {"dt": 1e-9, "gravity": [0, 0, -9.81], "seed": 4, "search": search, "skin": skin,
            "material": {"restitution": 0.5, "friction": 0.5},
            "box": {"lo": [0, 0, 0], "hi": [side, side, 2 * side]},
            "generate": {"shape": "sphere", "count": n, "axes": [1e-3], "size_spread": 0.2, "speed": 5.0,
                         "spacing": 1.2, "lo": [0, 0, 0.5 * side], "hi": [side, side, 2 * side]}}


def run(n, steps, search, rule, frac):
    r_max = 1.2e-3
    data = scene(n, search, frac * r_max if frac else None)
    data = {k: v for k, v in data.items() if v is not None}
    probe = Simulation.from_dict(data)
    data["dt"] = 0.2 * probe.critical.dt
    sim = Simulation.from_dict(data)
    if rule != "displacement" and search == "verlet":
        sim.search = VerletList(skin=frac * r_max, every=int(rule.split()[1]))
    exact = STRATEGIES["cells"]()
    sim.run(0)
    missed = missed_steps = 0
    status, reason = "ok", ""
    try:
        for _ in range(steps):
            sim.run(1)
            p = sim.particles
            lost = exact.pairs(p.x, p.r_bound).shape[0] - sim.contacts.count
            missed += lost
            missed_steps += lost > 0
    except InstabilityError as exc:        # a missed contact found too late: the overlap guard stops it
        status, reason = "unstable", str(exc)
    s = sim.summary()
    return dict(search=search, rule=rule if search == "verlet" else "-", skin_fraction=frac, n=n,
                steps=s["steps"], status=status, reason=reason,
                t_neighbor=s["t_neighbor"], t_step=s["t_step"], builds=sim.counters["search_builds"],
                missed=missed, missed_steps=missed_steps, contacts=s["contacts"])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=3000)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--skins", default="0.05,0.1,0.2,0.4,0.8")
    ap.add_argument("--rules", default="displacement,every 5,every 20,every 100")
    ap.add_argument("--out", default=str(study_csv("skin")))
    a = ap.parse_args()
    configs = [("cells", "-", 0.0)] + [("verlet", rule, float(f)) for rule in a.rules.split(",")
                                       for f in a.skins.split(",")]
    with Progress(len(configs), "skin study", unit="runs", announce=True) as bar:
        for k, (search, rule, frac) in enumerate(configs, 1):
            row = dict(run(a.n, a.steps, search, rule, frac), **metadata())
            append_rows(a.out, [row], COLUMNS)
            (bar.stage if row["status"] == "unstable" else bar.note)(
                f"{search} {rule} skin {frac:g} r: {row['status']} after {row['steps']} steps, neighbor "
                f"{row['t_neighbor'] * 1e6:.1f} us, step {row['t_step'] * 1e6:.1f} us, {row['builds']} builds, "
                f"missed {row['missed']} contact-steps on {row['missed_steps']} steps {row['reason'][:70]}")
            bar.update(k)


if __name__ == "__main__":
    main()

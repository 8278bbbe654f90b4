"""A bed deposited under the paper code's contact thresholds, and the same bed without them: how many
contacts each keeps (issue 21, item 6: settle a bed with the thresholds on and count).

usage: python experiments/threshold_bed.py [--n 150] [--recheck 2000] [--out results/threshold_bed.csv]
Scene: the paper code's deposition (bench/beds.py protocol 2: lattice at the largest diameter, five sieves,
real modulus, contactDamp 0.55 on the Hertz tangent stiffness, 10 g, until the translational kinetic
energy is 3 decades below its peak)
of n ellipsoids 1:0.8:0.6, resolved by `yan2010` (the paper's method) with and without `paper_thresholds`
(its absolute sextic tolerances and 1e-8 m overlap quantum, docs/scene.md). Each variant deposits in a
process of its own from the same lattice and seed; a run that has not met the rule in MAX_STEPS steps is
stored as such, with how far its energy fell. Rows: coordination (2 x contacts per body) and wall contacts
at the end, and under the other variant's resolver one step on from the same end state, packing fraction, candidate
pairs per body, steps, wall seconds. Beside them, a controlled static recheck (variant "recheck"): the
shipped protocol-2 bed of --recheck bodies (settled with `support`), one step on under `yan2010` without
and with the thresholds, from the same state.
"""
from __future__ import annotations

import argparse
import math
import time
from concurrent.futures import ProcessPoolExecutor

from dembench.bench import beds
from dembench.io.meta import metadata
from dembench.io.store import append_rows
from dembench.paths import study_csv

VARIANTS = (("yan2010", False), ("yan2010+paper-thresholds", True))
MAX_STEPS = 800_000
COLUMNS = ["variant", "n", "seed", "outcome", "decades", "steps", "seconds", "coordination", "wall_contacts",
           "coordination_other", "packing_fraction", "pairs_per_particle", "version", "git", "host", "cpu",
           "timestamp"]


def deposit(n: int, seed: int, thresholds: bool) -> dict:
    """One variant's deposition and its end state's counts, under both variants' resolvers."""
    from dembench.config import scene_from_dict
    from dembench.simulation import Simulation

    scene = dict(beds.bed_scene("ellipsoid", n, seed, protocol=beds.PAPER_CODE_PROTOCOL,
                                gravity_factor=beds.PAPER_CODE_GRAVITY), resolver="yan2010",
                 paper_thresholds=thresholds)
    sim = Simulation.from_dict(scene)
    memory, t0 = {}, time.perf_counter()
    try:
        steps = beds._fall(sim, print, f"{n} ellipsoids, thresholds {thresholds}", memory, max_steps=MAX_STEPS)
        outcome = "settled"
    except RuntimeError:
        steps, outcome = sim.step_count, "not settled"
    seconds = time.perf_counter() - t0
    ke = sim.energy()["translational"]
    stats = beds.bed_statistics(sim)
    other = Simulation(scene_from_dict(dict(scene, paper_thresholds=not thresholds)), sim.particles.copy())
    other.run(1)                              # contacts are counted by a step's search, not at the start
    return {"n": n, "seed": seed, "outcome": outcome, "decades": math.log10(memory["peak"] / ke) if ke > 0 else math.inf,
            "steps": steps, "seconds": seconds, "coordination": stats["coordination"],
            "wall_contacts": stats["wall_contacts"], "coordination_other": 2.0 * other.contacts.count / n,
            "packing_fraction": stats["packing_fraction"], "pairs_per_particle": stats["pairs_per_particle"]}


def recheck(n: int, seed: int) -> dict:
    """The shipped protocol-2 bed of n ellipsoids, one step on under yan2010 without and with the thresholds."""
    from dembench.config import scene_from_dict
    from dembench.simulation import Simulation

    scene, particles, info = beds.settled_bed("ellipsoid", n, seed, protocol=beds.PAPER_CODE_PROTOCOL)
    counts = {}
    for thresholds in (False, True):
        sim = Simulation(scene_from_dict(dict(scene, resolver="yan2010", paper_thresholds=thresholds)), particles.copy())
        sim.run(1)
        counts[thresholds] = 2.0 * sim.contacts.count / n
    return {"n": n, "seed": seed, "outcome": "static", "decades": float("nan"), "steps": 1, "seconds": 0.0,
            "coordination": counts[False], "wall_contacts": info["wall_contacts"], "coordination_other": counts[True],
            "packing_fraction": info["packing_fraction"], "pairs_per_particle": info["pairs_per_particle"]}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=150)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--recheck", type=int, default=2000, help="bodies of the shipped protocol-2 bed rechecked")
    ap.add_argument("--out", default=str(study_csv("threshold_bed")))
    a = ap.parse_args()
    with ProcessPoolExecutor(len(VARIANTS)) as pool:
        runs = {name: pool.submit(deposit, a.n, a.seed, paper) for name, paper in VARIANTS}
        rows = [dict(variant=name, **run.result(), **metadata()) for name, run in runs.items()]
    rows.append(dict(variant="recheck", **recheck(a.recheck, a.seed), **metadata()))
    append_rows(a.out, rows, COLUMNS, key=["variant", "n", "seed"])
    for r in rows[:-1]:
        print(f"{r['variant']}: {r['outcome']} in {r['steps']:,} steps ({r['seconds'] / 60:.1f} min), coordination "
              f"{r['coordination']:.2f} ({r['coordination_other']:.2f} under the other resolver), packing "
              f"{r['packing_fraction']:.3f}")
    r = rows[-1]
    print(f"recheck of the protocol-2 bed of {r['n']}: coordination {r['coordination']:.2f} under yan2010, "
          f"{r['coordination_other']:.2f} with the thresholds")
    print(f"rows in {a.out}")


if __name__ == "__main__":
    main()

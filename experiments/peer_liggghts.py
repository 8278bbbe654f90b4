"""dembench beside LIGGGHTS on the peer sphere scene, in one run, alternating, same initial state.

usage: python experiments/peer_liggghts.py [--n 30] [--reps 5] [--search cells,verlet]
                                          [--out results/peer_liggghts.csv]
Needs `liggghts` on PATH (apt-get install -y liggghts). Copies experiments/peers/liggghts to a temporary
folder, writes the n^3 scene with its gen_scene.py, then per repeat runs dembench (each search; verlet
with LIGGGHTS' skin, 0.5 mm) and LIGGGHTS (the folder's run_one.py), the order alternating between
repeats: 1 untimed set-up step, 1,000 timed steps each.
Writes one row per code and repeat (us per particle-step of the timed loop, contacts per particle as
LIGGGHTS' `compute contact/atom` summed counts them, i.e. 2 x particle-particle contacts / N, and
dembench's phase split in us per particle-step) and a cProfile of one extra dembench run per search
beside the CSV (not among the timed repeats).
"""
from __future__ import annotations

import argparse
import cProfile
import io
import json
import pstats
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from peer_scene import peer_scene  # noqa: E402

sys.path.insert(0, str(Path(__file__).parent / "peers" / "liggghts"))
from params import SKIN  # noqa: E402  (the peer's neighbor skin, m)

from dembench.io.meta import metadata  # noqa: E402
from dembench.io.atomic import atomic_write_text  # noqa: E402
from dembench.io.store import append_rows  # noqa: E402
from dembench.progress import Progress  # noqa: E402
from dembench.simulation import Simulation  # noqa: E402
from dembench.paths import study_csv

PEERS = Path(__file__).parent / "peers" / "liggghts"
COLUMNS = ["code", "n", "N", "repeat", "steps", "us_per_pstep", "contacts_per_particle", "wall_contacts",
           "neighbor_builds",
           "t_neighbor", "t_resolution", "t_force", "t_integrate", "version", "git", "host", "cpu", "timestamp"]


def run_dembench(txt: Path, n: int, search: str, steps: int = 1000, profile: Path | None = None) -> dict:
    scene = peer_scene(txt, n, search=search)
    if search == "verlet":
        scene["skin"] = SKIN
    sim = Simulation.from_dict(scene, name=f"peer_n{n}")
    sim.run(1)
    sim.reset_timers()
    prof = cProfile.Profile() if profile else None
    t0 = time.perf_counter()
    if prof:
        prof.enable()
    sim.run(steps)
    if prof:
        prof.disable()
    wall = time.perf_counter() - t0
    N = sim.particles.n
    if prof:
        s = io.StringIO()
        pstats.Stats(prof, stream=s).sort_stats("tottime").print_stats(15)
        atomic_write_text(profile, s.getvalue())
    per = {f"t_{k}": v / steps / N * 1e6 for k, v in sim.timers.items()}
    return dict(code=f"dembench {search}", N=N, steps=steps, us_per_pstep=wall / steps / N * 1e6,
                contacts_per_particle=2.0 * sim.contacts.count / N, wall_contacts=sim.wall_contacts.count,
                neighbor_builds=sim.counters["search_builds"], **per)


def run_liggghts(folder: Path, n: int, rep: int) -> dict:
    res = folder / "results" / "results.jsonl"
    before = res.read_text().count("\n") if res.exists() else 0
    subprocess.run([sys.executable, "run_one.py", "liggghts", str(n), str(rep)], cwd=folder, check=True,
                   stdout=subprocess.DEVNULL)
    line = res.read_text().splitlines()[before]
    d = json.loads(line)
    return dict(code=d["version"], N=d["N"], steps=1000, us_per_pstep=d["us_per_pstep"],
                contacts_per_particle=d.get("contacts_per_particle"), neighbor_builds=d.get("neighbor_builds"))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=30)
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--search", default="cells,verlet")
    ap.add_argument("--out", default=str(study_csv("peer_liggghts")))
    a = ap.parse_args()
    searches = a.search.split(",")
    folder = Path(tempfile.mkdtemp(prefix="peer_")) / "liggghts"
    shutil.copytree(PEERS, folder)
    subprocess.run([sys.executable, "gen_scene.py", str(a.n)], cwd=folder, check=True, stdout=subprocess.DEVNULL)
    txt = folder / "scenes" / f"scene_n{a.n}.txt"
    out = Path(a.out)
    total = len(searches) + a.reps * (len(searches) + 1)
    with Progress(total, "peer liggghts", unit="runs", announce=True) as bar:
        bar.note(f"{len(searches)} profiled runs, then {a.reps} repeats")
        k = 0
        for code in searches:              # profiles first, in runs of their own: cProfile slows what it watches
            run_dembench(txt, a.n, code, profile=out.with_name(f"{out.stem}_{code}_profile.txt"))
            k += 1
            bar.update(k)
        for rep in range(1, a.reps + 1):
            order = searches + ["liggghts"] if rep % 2 else ["liggghts"] + searches[::-1]
            for code in order:
                if code != "liggghts":
                    row = run_dembench(txt, a.n, code)
                else:
                    row = run_liggghts(folder, a.n, rep)
                row.update(n=a.n, repeat=rep, **metadata())
                append_rows(out, [row], COLUMNS)
                bar.note(f"rep {rep} {row['code']}: {row['us_per_pstep']:.4f} us/particle-step, "
                         f"{row['contacts_per_particle']:.3f} contacts/particle")
                k += 1
                bar.update(k)


if __name__ == "__main__":
    main()

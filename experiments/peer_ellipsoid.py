"""dembench on the peer ellipsoid scene (experiments/peers/liggghts/ellipsoid/), identical initial state.

usage: python experiments/peer_ellipsoid.py [--n 10,20] [--dt 6e-6,1e-5] [--reps 3] [--out results/peer_ellipsoid.csv]
The Debian LIGGGHTS has no superquadrics, so LIGGGHTS cannot run beside dembench here; the peer folder's
README gives its figures measured on this machine type (0.62-0.73 us per particle-step). This script
times dembench's resolvers on the same state: 1 untimed step, then 1,000 timed steps, per (n, dt,
resolver, repeat), and records candidate pairs (bounding spheres overlapping) and real contacts.
"""
from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from peer_scene import peer_scene  # noqa: E402

from dembench.io.meta import metadata  # noqa: E402
from dembench.io.store import append_rows  # noqa: E402
from dembench.progress import Progress  # noqa: E402
from dembench.simulation import Simulation  # noqa: E402
from dembench.paths import study_csv

PEERS = Path(__file__).parent / "peers" / "liggghts"
COLUMNS = ["code", "resolver", "n", "N", "dt", "repeat", "steps", "us_per_pstep", "candidate_pairs_per_particle",
           "contacts_per_particle", "wall_contacts_per_particle", "t_neighbor", "t_resolution", "t_force",
           "t_integrate", "version", "git", "host", "cpu", "timestamp"]


def run(txt, n, dt, resolver, steps=1000):
    sim = Simulation.from_dict(peer_scene(txt, n, shape="ellipsoid", dt=dt, resolver=resolver))
    sim.run(1)
    sim.reset_timers()
    t0 = time.perf_counter()
    sim.run(steps)
    wall = time.perf_counter() - t0
    N = sim.particles.n
    s = sim.summary()
    return dict(code="dembench cells", resolver=resolver, N=N, dt=dt, steps=steps,
                us_per_pstep=wall / steps / N * 1e6, candidate_pairs_per_particle=s["pairs"] / N,
                contacts_per_particle=s["contacts"] / N, wall_contacts_per_particle=s["wall_contacts"] / N,
                **{f"t_{k}": v / steps / N * 1e6 for k, v in sim.timers.items()})


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", default="10,20")
    ap.add_argument("--dt", default="6e-6,1e-5")
    ap.add_argument("--resolvers", default="support,yan2010")
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--out", default=str(study_csv("peer_ellipsoid")))
    a = ap.parse_args()
    folder = Path(tempfile.mkdtemp(prefix="peer_")) / "liggghts"
    shutil.copytree(PEERS, folder)
    ns, dts, resolvers = [int(v) for v in a.n.split(",")], [float(v) for v in a.dt.split(",")], a.resolvers.split(",")
    total = len(ns) * a.reps * len(dts) * len(resolvers)
    with Progress(total, "peer ellipsoid", unit="runs", announce=True) as bar:
        k = 0
        for n in ns:
            subprocess.run([sys.executable, "gen_scene.py", str(n)], cwd=folder, check=True, stdout=subprocess.DEVNULL)
            txt = folder / "scenes" / f"scene_n{n}.txt"
            for rep in range(1, a.reps + 1):
                for dt in dts:
                    for resolver in resolvers:
                        row = run(txt, n, dt, resolver)
                        row.update(n=n, repeat=rep, **metadata())
                        append_rows(a.out, [row], COLUMNS)
                        bar.note(f"n={n} dt={dt:g} {resolver} rep {rep}: {row['us_per_pstep']:.3f} us/particle-step, "
                                 f"{row['candidate_pairs_per_particle']:.2f} candidate pairs and "
                                 f"{row['contacts_per_particle']:.3f} contacts per particle")
                        k += 1
                        bar.update(k)


if __name__ == "__main__":
    main()

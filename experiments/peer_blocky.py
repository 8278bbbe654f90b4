"""dembench beside LIGGGHTS with superquadrics on the peer's blocky-grain scene, identical initial state, one
sitting, interleaved (issue 34, item 2).

usage: python experiments/peer_blocky.py --liggghts BINARY [--n 10] [--blockiness 4] [--dt 6e-6] [--reps 3]
                                         [--out results/peer_blocky.csv]
BINARY: a LIGGGHTS-PUBLIC built with superquadrics (experiments/peers/liggghts/build_sq.sh; it needs the
Debian package libboost-dev besides what the script installs). The scene is the peer ellipsoid scene
(experiments/peers/liggghts/ellipsoid/: n^3 grains of semi-axes 1.0/0.8/0.6 mm on the sphere scene's
lattice, its velocities, the peer's orientations, density 2500, E = 5e7 Pa, six walls, gravity) with
`blockiness N N` in place of 2 2 and the semi-axes scaled by 0.9 (0.9/0.72/0.54 mm: at blockiness 4 the
grain reaches 1.0035 mm from its centre, as far as the ellipsoid's 1.0 mm, so the lattice's 0.05 mm gaps stay
open whatever the orientation; unscaled, its corners would overlap at the start). Per repeat: LIGGGHTS (`run 1` untimed, then its `run 1000` loop time),
then dembench (`support`, cells: 1 untimed step, then 1,000 timed); µs per particle-step, and the contacts
each found (LIGGGHTS: pairs through its narrow phase, at the end; dembench: at the end), with dembench's
candidate pairs per particle and phase times (µs per particle-step).
LIGGGHTS sets R* to the bounding spheres' (its curvatureLimitFactor is 0 in the peer input); dembench uses
the surfaces' curvature capped at 10x that (shapes/convex.py): the same bodies, the same contacts, a
different stiffness where faces meet.
"""
from __future__ import annotations

import argparse
import os
import re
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
from dembench.paths import study_csv  # noqa: E402
from dembench.simulation import Simulation  # noqa: E402

PEERS = Path(__file__).parent / "peers" / "liggghts"
AXES = (0.9e-3, 0.72e-3, 0.54e-3)
COLUMNS = ["code", "resolver", "n", "N", "blockiness", "dt", "repeat", "steps", "us_per_pstep", "contacts_per_particle",
           "candidate_pairs_per_particle", "t_neighbor", "t_resolution", "t_force", "t_integrate", "version", "git",
           "host", "cpu", "timestamp"]
ENV = dict(os.environ, OMP_NUM_THREADS="1", OMPI_MCA_plm="isolated", OMPI_ALLOW_RUN_AS_ROOT="1",
           OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMPI_MCA_btl_vader_single_copy_mechanism="none")


def prepare(folder: Path, n: int, blockiness: float) -> Path:
    """Write the scene's files into the copied peer folder: the lattice (gen_scene.py) and the grains
    (ellipsoid/gen_sq_include.py) with `blockiness N N`. Returns the lattice's text file."""
    subprocess.run([sys.executable, "gen_scene.py", str(n)], cwd=folder, check=True, stdout=subprocess.DEVNULL)
    ell = folder / "ellipsoid"
    shutil.copytree(folder / "scenes", ell / "scenes", dirs_exist_ok=True)
    subprocess.run([sys.executable, "gen_sq_include.py", str(n)], cwd=ell, check=True, stdout=subprocess.DEVNULL)
    inc = ell / f"sq_atoms_n{n}.in"
    text = inc.read_text()
    old = "shape 0.001 0.0008 0.0006 blockiness 2 2 "
    if old not in text:
        raise RuntimeError(f"{inc}: no '{old}' to replace")
    inc.write_text(text.replace(old, "shape " + " ".join(f"{a:g}" for a in AXES)
                                + f" blockiness {blockiness:g} {blockiness:g} "))
    return folder / "scenes" / f"scene_n{n}.txt"


def liggghts(binary: str, folder: Path, n: int, dt: float) -> dict:
    """One LIGGGHTS run of the scene: its timed loop's µs per particle-step and its true contacts."""
    log = folder / "ellipsoid" / f"blocky_n{n}.log"
    cmd = [binary, "-in", "in.liggghts_sq", "-var", "n", str(n), "-var", "dt", f"{dt:g}", "-log", str(log),
           "-echo", "none", "-screen", "none"]
    p = subprocess.run(cmd, cwd=folder / "ellipsoid", env=ENV, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                       text=True)
    txt = log.read_text() if log.exists() else p.stdout
    timed = txt.split("TIMED_RUN_BEGIN")[-1]
    m = re.search(r"Loop time of ([0-9.eE+-]+) on 1 procs for 1000 steps with (\d+) atoms", timed)
    if p.returncode or not m:
        raise RuntimeError(f"LIGGGHTS failed (exit {p.returncode}): {txt[-400:]}")
    N = n ** 3
    c = re.search(r"TRUE_CONTACTS ([0-9.eE+-]+)", txt)
    v = re.search(r"LIGGGHTS \(Version ([^,]+)", txt)
    return dict(code=f"LIGGGHTS {v.group(1) if v else '?'} superquadric", resolver="-", N=N, steps=1000,
                us_per_pstep=float(m.group(1)) / N / 1000 * 1e6,
                contacts_per_particle=float(c.group(1)) / N if c else float("nan"))


def dembench(txt: Path, n: int, dt: float, blockiness: float, steps: int = 1000) -> dict:
    """One dembench run of the same state (support, cells): 1 untimed step, `steps` timed."""
    sim = Simulation.from_dict(peer_scene(txt, n, shape="superquadric", dt=dt, resolver="support",
                                          blockiness=blockiness, axes=AXES))
    sim.run(1)
    sim.reset_timers()
    t0 = time.perf_counter()
    sim.run(steps)
    wall = time.perf_counter() - t0
    N, s = sim.particles.n, sim.summary()
    return dict(code="dembench cells", resolver="support", N=N, steps=steps, us_per_pstep=wall / steps / N * 1e6,
                contacts_per_particle=s["contacts"] / N, candidate_pairs_per_particle=s["pairs"] / N,
                **{f"t_{k}": v / steps / N * 1e6 for k, v in sim.timers.items()})


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--liggghts", required=True, help="a LIGGGHTS-PUBLIC binary built with superquadrics")
    ap.add_argument("--n", type=int, default=10)
    ap.add_argument("--blockiness", type=float, default=4.0)
    ap.add_argument("--dt", type=float, default=6e-6)
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--out", default=str(study_csv("peer_blocky")))
    a = ap.parse_args()
    folder = Path(tempfile.mkdtemp(prefix="peer_")) / "liggghts"
    shutil.copytree(PEERS, folder)
    txt = prepare(folder, a.n, a.blockiness)
    dembench(txt, a.n, a.dt, a.blockiness, steps=2)                 # JIT outside the timed runs
    for rep in range(1, a.reps + 1):
        for run in (lambda: liggghts(a.liggghts, folder, a.n, a.dt), lambda: dembench(txt, a.n, a.dt, a.blockiness)):
            row = run()
            row.update(n=a.n, blockiness=a.blockiness, dt=a.dt, repeat=rep, **metadata())
            append_rows(a.out, [row], COLUMNS)
            print(f"rep {rep} {row['code']}: {row['us_per_pstep']:.3f} us per particle-step, "
                  f"{row['contacts_per_particle']:.3f} contacts per particle", flush=True)


if __name__ == "__main__":
    main()

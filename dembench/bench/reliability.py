"""Hostile inputs and faults, tried as a user would: each case runs `dembench ...` (or `mpiexec -n k
dembench ...`) in a process of its own on files made for it, and its outcome is judged:

    clear     a non-zero exit with one line on stderr that holds the expected words, no traceback, no death
              by a signal, within the time limit, every file the case touched unchanged
    unclear   refused, but not in one clear line (several lines, or without the expected words)
    accepted  exit status 0 on an input that must be refused (a silent wrong answer)
    crash     a traceback or a death by a signal
    hang      still running at the time limit (killed)
    lost      a file the case was given changed (bytes or permissions), or a file appeared beside them

`python experiments/reliability.py` runs them all into results/reliability.csv; tests/test_reliability.py
asserts every case is clear.
"""
from __future__ import annotations

import hashlib
import os
import shutil
import signal
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

BOX = """[box]
lo = [0.0, 0.0, 0.0]
hi = [0.01, 0.01, 0.01]
"""
THREE = """dt = 1e-7
steps = 20
gravity = [0.0, 0.0, -9.81]
[box]
lo = [0.0, 0.0, 0.0]
hi = [0.01, 0.01, 0.01]
walls = WALLS
[[particle]]
axes = [1e-3]
position = [0.002, 0.005, 0.0011]
[[particle]]
axes = [1e-3]
position = [0.005, 0.005, 0.0011]
[[particle]]
axes = [1e-3]
position = [0.008, 0.005, 0.0011]
"""


def scene(body: str, box: bool = True) -> str:
    """A small valid scene's header (dt, steps, the box) and `body`."""
    return "dt = 1e-7\nsteps = 10\n" + (BOX if box else "") + body


SPHERE_AT = "[[particle]]\naxes = [1e-3]\nposition = [{}, {}, {}]\n"


@dataclass(frozen=True)
class Case:
    name: str
    args: tuple[str, ...]          # after `dembench`; "{d}" is the case's folder, "{fx}" the shared fixtures'
    expect: str                    # words the one line on stderr must hold (case-insensitive)
    files: dict = field(default_factory=dict)     # name -> str or bytes, written into the case's folder
    ranks: int = 0                 # > 0: under mpiexec -n ranks
    code: int | None = None        # the exit status required (None: any non-zero)
    limit: float = 90.0            # s
    read_only: tuple[str, ...] = ()


def _cases() -> list[Case]:
    c = []
    add = c.append
    # ---- run: the scene file itself
    add(Case("run: no such file", ("run", "{d}/missing.toml"), "missing.toml"))
    add(Case("run: a directory", ("run", "{d}"), "directory"))
    add(Case("run: a binary file", ("run", "{d}/s.toml"), "not a text file", {"s.toml": bytes(range(256)) * 8}))
    add(Case("run: /dev/zero", ("run", "/dev/zero"), "larger than"))
    add(Case("run: latin-1 bytes", ("run", "{d}/s.toml"), "utf-8", {"s.toml": "dt = 1e-7 # caf\xe9\n".encode("latin-1")}))
    add(Case("run: UTF-16 with a bad field", ("run", "{d}/s.toml"), "dt = -1",
             {"s.toml": scene(SPHERE_AT.format(0.005, 0.005, 0.005)).replace("dt = 1e-7", "dt = -1").encode("utf-16")}))
    add(Case("run: not TOML", ("run", "{d}/s.toml"), "not valid toml", {"s.toml": "dt = = 1\n[[["}))
    add(Case("run: a typo'd table", ("run", "{d}/s.toml"), "generat: unknown key",
             {"s.toml": scene("[generat]\nshape = \"sphere\"\ncount = 10\naxes = [1e-3]\n")}))
    add(Case("run: dt a string", ("run", "{d}/s.toml"), "dt = 'fast'",
             {"s.toml": scene(SPHERE_AT.format(0.005, 0.005, 0.005)).replace("dt = 1e-7", 'dt = "fast"')}))
    add(Case("run: dt above critical", ("run", "{d}/s.toml"), "critical time step",
             {"s.toml": scene(SPHERE_AT.format(0.005, 0.005, 0.005)).replace("dt = 1e-7", "dt = 1e-3")}))
    add(Case("run: Poisson ratio 0.7", ("run", "{d}/s.toml"), "poisson_ratio",
             {"s.toml": scene(SPHERE_AT.format(0.005, 0.005, 0.005) + "[material]\npoisson_ratio = 0.7\n")}))
    add(Case("run: a particle outside the box", ("run", "{d}/s.toml"), "outside the box",
             {"s.toml": scene(SPHERE_AT.format(0.05, 0.005, 0.005))}))
    add(Case("run: generated region outside the box", ("run", "{d}/s.toml"), "generate.lo",
             {"s.toml": scene('[generate]\nshape = "sphere"\ncount = 5\naxes = [1e-3]\nlo = [-0.01, 0.0, 0.0]\n'
                              'hi = [0.01, 0.01, 0.01]\n')}))
    add(Case("run: a body on a box corner", ("run", "{d}/s.toml"), "placed overlapping",
             {"s.toml": scene(SPHERE_AT.format(0.0, 0.0, 0.0))}, code=3))
    add(Case("run: bodies placed overlapping", ("run", "{d}/s.toml"), "placed overlapping",
             {"s.toml": scene(SPHERE_AT.format(0.005, 0.005, 0.005) + SPHERE_AT.format(0.0055, 0.005, 0.005))}, code=3))
    add(Case("run: more bodies than lattice sites", ("run", "{d}/s.toml"), "lattice sites",
             {"s.toml": scene('[generate]\nshape = "sphere"\ncount = 5000\naxes = [1e-3]\n')}))
    add(Case("run: a count beyond memory", ("run", "{d}/s.toml"), "gib",
             {"s.toml": scene('[generate]\nshape = "sphere"\ncount = 1000000000000\naxes = [1e-9]\n')}))
    add(Case("run: bodies that cross in one step", ("run", "{d}/s.toml"), "in one step",
             {"s.toml": "dt = 1e-6\nsteps = 50\ngravity = [0.0, 0.0, 0.0]\nallow_unstable = true\n"
                        + SPHERE_AT.format(0.0, 0.0, 0.0) + "velocity = [3000.0, 0.0, 0.0]\n"
                        + SPHERE_AT.format(0.003, 0.0, 0.0)}, code=3))
    add(Case("run: unknown resolver", ("run", "{d}/s.toml"), "resolver = 'newton'",
             {"s.toml": 'resolver = "newton"\n' + scene(SPHERE_AT.format(0.005, 0.005, 0.005))}))
    add(Case("run: --search unknown", ("run", "{fx}/three.toml", "--search", "quantum"), "--search"))
    add(Case("run: --steps negative", ("run", "{fx}/three.toml", "--steps", "-5"), "--steps"))
    add(Case("run: --output under a file", ("run", "{fx}/three.toml", "--output", "{d}/f.txt/run.h5"),
             "cannot be written", {"f.txt": "a file, not a folder\n"}))
    add(Case("run: --output a read-only file", ("run", "{fx}/three.toml", "--output", "{d}/run.h5"),
             "cannot be written", {"run.h5": b"keep me"}, read_only=("run.h5",)))
    # ---- run --restart
    add(Case("restart: not HDF5", ("run", "{fx}/three.toml", "--restart", "{d}/x.h5"), "not an hdf5 file",
             {"x.h5": b"\x00garbage" * 64}))
    add(Case("restart: a particle file, no state", ("run", "{fx}/three.toml", "--restart", "{fx}/bed.h5"),
             "without a run state"))
    add(Case("restart: a dataset missing", ("run", "{fx}/three.toml", "--restart", "{fx}/missing.h5"),
             "no dataset /particles/x"))
    add(Case("restart: another scene, fewer bodies", ("run", "{fx}/two.toml", "--restart", "{fx}/three.h5"),
             "body count differs"))
    add(Case("restart: another scene, more walls", ("run", "{fx}/three-walls.toml", "--restart", "{fx}/three.h5"),
             "walls differs"))
    add(Case("restart: another material", ("run", "{fx}/three-soft.toml", "--restart", "{fx}/three.h5"),
             "material differs"))
    add(Case("restart: a flipped bit", ("run", "{fx}/three.toml", "--restart", "{fx}/flipped.h5"), "checksum"))
    add(Case("restart: no such file", ("run", "{fx}/three.toml", "--restart", "{d}/none.h5"), "none.h5"))
    # ---- under MPI
    add(Case("mpi 2: dt above critical", ("run", "{d}/s.toml"), "critical time step",
             {"s.toml": scene(SPHERE_AT.format(0.002, 0.005, 0.005) + SPHERE_AT.format(0.008, 0.005, 0.005))
              .replace("dt = 1e-7", "dt = 1e-3")}, ranks=2))
    add(Case("mpi 3: bodies placed overlapping", ("run", "{d}/s.toml"), "placed overlapping",
             {"s.toml": scene(SPHERE_AT.format(0.002, 0.005, 0.005) + SPHERE_AT.format(0.0022, 0.005, 0.005)
                              + SPHERE_AT.format(0.008, 0.005, 0.005))}, ranks=3, code=3))
    add(Case("mpi 2: a resolver that cannot resolve the bodies", ("run", "{d}/s.toml"), "cannot resolve",
             {"s.toml": 'resolver = "analytic"\n' + scene("[[particle]]\naxes = [1e-3, 5e-4, 5e-4]\n"
                                                          "position = [0.002, 0.005, 0.005]\n"
                                                          + SPHERE_AT.format(0.008, 0.005, 0.005))}, ranks=2))
    add(Case("mpi 2: not TOML", ("run", "{d}/s.toml"), "not valid toml", {"s.toml": "[[["}, ranks=2))
    add(Case("mpi 2: bodies that cross in one step", ("run", "{d}/s.toml"), "in one step",
             {"s.toml": "dt = 1e-6\nsteps = 50\ngravity = [0.0, 0.0, 0.0]\nallow_unstable = true\n"
                        + SPHERE_AT.format(0.0, 0.0, 0.0) + "velocity = [3000.0, 0.0, 0.0]\n"
                        + SPHERE_AT.format(0.006, 0.0, 0.0)}, ranks=2, code=3))
    add(Case("mpi 2: restart from another scene", ("run", "{fx}/two.toml", "--restart", "{fx}/three.h5"),
             "body count differs", ranks=2))
    # ---- sweep
    add(Case("sweep: --cg 50,,150", ("sweep", "--cg", "50,,150", "--out", "{d}/x.csv"), "empty item"))
    add(Case("sweep: --cg 1e12", ("sweep", "--cg", "1e12", "--out", "{d}/x.csv"), "integers"))
    add(Case("sweep: --cg beyond memory", ("sweep", "--cg", "1000000000000", "--out", "{d}/x.csv"), "gib"))
    add(Case("sweep: --shape cube", ("sweep", "--shape", "cube", "--out", "{d}/x.csv"), "allowed"))
    add(Case("sweep: --search quantum", ("sweep", "--search", "quantum", "--out", "{d}/x.csv"), "allowed"))
    add(Case("sweep: --ranks 0", ("sweep", "--ranks", "0", "--out", "{d}/x.csv"), "ranks"))
    add(Case("sweep: --timeout 0", ("sweep", "--timeout", "0", "--out", "{d}/x.csv"), "--timeout"))
    add(Case("sweep: --out not .csv", ("sweep", "--out", "{d}/x.txt"), ".csv"))
    add(Case("sweep: --out a read-only CSV", ("sweep", "--cg", "50", "--out", "{d}/x.csv"), "cannot be written",
             {"x.csv": "experiment,shape\n"}, read_only=("x.csv",)))
    add(Case("sweep: --out under a file", ("sweep", "--cg", "50", "--out", "{d}/f.txt/x.csv"), "cannot be written",
             {"f.txt": "a file\n"}))
    add(Case("sweep: a binary spec", ("sweep", "--spec", "{d}/s.toml"), "not a text file",
             {"s.toml": bytes(range(256)) * 4}))
    add(Case("sweep: a spec of wrong types", ("sweep", "--spec", "{d}/s.toml"), "cg = 'many'",
             {"s.toml": 'shapes = ["sphere"]\ncg = "many"\nout = "x.csv"\n'}))
    add(Case("sweep: a spec with an unknown key", ("sweep", "--spec", "{d}/s.toml"), "unknown key",
             {"s.toml": 'shapes = ["sphere"]\ncg = [50]\nrepeat = 3\nout = "x.csv"\n'}))
    # ---- table, figures
    add(Case("table: not a CSV", ("table", "1", "--from", "{d}/x.csv", "--out", "{d}/t"), "x.csv",
             {"x.csv": "a,b\n1,2,3,4\n\x00\x01\n"}))
    add(Case("table: a CSV that is not a sweep's", ("table", "1", "--from", "{d}/x.csv", "--out", "{d}/t"),
             "not sweep rows", {"x.csv": "a,b\n1,2\n"}))
    add(Case("table: non-numeric timings", ("table", "1", "--from", "{d}/x.csv", "--out", "{d}/t"), "non-number",
             {"x.csv": "{bad_timings}"}))
    add(Case("table: a binary file", ("table", "1", "--from", "{d}/x.csv", "--out", "{d}/t"), "x.csv",
             {"x.csv": bytes(range(256)) * 4}))
    add(Case("table: number 9", ("table", "9"), "number"))
    add(Case("figures: a garbage paper_serial.csv", ("figures", "--from", "{d}", "--out", "{d}/fig"),
             "paper_serial.csv", {"paper_serial.csv": "a,b\n1,2\n"}))
    add(Case("figures: --from missing", ("figures", "--from", "{d}/none"), "--from"))
    add(Case("figures: --out under a file", ("figures", "--from", "{fx}/results", "--out", "{d}/f.txt/fig"),
             "cannot be written", {"f.txt": "a file\n"}))
    # ---- render, advise, model
    add(Case("render: not HDF5", ("render", "{d}/x.h5", "-o", "{d}/x.png"), "not an hdf5 file",
             {"x.h5": b"\x89PNG not really"}))
    add(Case("render: a dataset missing", ("render", "{fx}/missing.h5", "-o", "{d}/x.png"), "no dataset"))
    add(Case("render: -o under a file", ("render", "{fx}/bed.h5", "-o", "{d}/f.txt/x.png"), "cannot be written",
             {"f.txt": "a file\n"}))
    add(Case("advise: a bad tolerance", ("advise", "{fx}/three.toml", "--tolerance", "force=abc", "--from",
                                         "{fx}/results"), "not a number"))
    add(Case("advise: an unknown tolerance", ("advise", "{fx}/three.toml", "--tolerance", "speed=1", "--from",
                                              "{fx}/results"), "allowed names"))
    add(Case("advise: a binary scene", ("advise", "{d}/s.toml", "--from", "{fx}/results"), "not a text file",
             {"s.toml": bytes(range(256))}))
    add(Case("advise: a table that is not CSV", ("advise", "{fx}/three.toml", "--from", "{d}"), "impact.csv",
             {"impact.csv": bytes(range(256)) * 4}))
    add(Case("model: no measured tables", ("model", "--spec", "{fx}/model.toml", "--from", "{d}", "--out",
                                           "{d}/m.csv", "--validation", "{d}/v.csv"), "paper_serial.csv"))
    add(Case("model: a spec that is not there", ("model", "--spec", "{d}/none.toml", "--from", "{d}"), "none.toml"))
    add(Case("model: a binary spec", ("model", "--spec", "{d}/s.toml", "--from", "{d}"), "not a text file",
             {"s.toml": bytes(range(256))}))
    return c


CASES = _cases()


def _bad_timings() -> str:
    cols = ["experiment", "shape", "search", "resolver", "n", "ranks", "cg", "repeat", "steps", "t_neighbor",
            "t_resolution", "t_force", "t_integrate", "t_comm", "t_step", "nsf", "pairs", "contacts", "status"]
    row = ["x", "sphere", "cells", "analytic", "50", "1", "50", "0", "20", "fast", "1e-5", "1e-5", "1e-5", "0",
           "slow", "0.5", "10", "10", "ok"]
    return ",".join(cols) + "\n" + ",".join(row) + "\n"


def prepare_fixtures(root: Path):
    """The files several cases share, in `root`: scenes of three spheres (and variants), a snapshot of a
    run of it, a particle file without state, one missing a dataset, one with a flipped bit."""
    import h5py

    from ..config import scene_from_toml
    from ..io.hdf5 import write_particles
    from ..io.snapshot import write_snapshot
    from ..scene import build_particles
    from ..simulation import Simulation

    root.mkdir(parents=True, exist_ok=True)
    (root / "three.toml").write_text(THREE.replace("WALLS", '["z-"]'))
    (root / "three-walls.toml").write_text(THREE.replace("WALLS", "true"))
    (root / "three-soft.toml").write_text(THREE.replace("WALLS", '["z-"]') + "[material]\nyoungs_modulus = 1e7\n")
    (root / "two.toml").write_text(THREE.replace("WALLS", '["z-"]').rsplit("[[particle]]", 1)[0])
    sc = scene_from_toml(root / "three.toml")
    sim = Simulation(sc, build_particles(sc)).run(20)
    write_snapshot(root / "three.h5", sim, {"scene": sc.name})
    write_particles(root / "bed.h5", sim.gather(), {"scene": sc.name})
    shutil.copy(root / "three.h5", root / "missing.h5")
    with h5py.File(root / "missing.h5", "a") as h:
        del h["particles/x"]
    shutil.copy(root / "three.h5", root / "flipped.h5")
    with h5py.File(root / "three.h5", "r") as h:
        d = h["state/f"]
        offset, size = d.id.get_offset(), d.id.get_storage_size()
    data = bytearray((root / "flipped.h5").read_bytes())
    data[offset + size // 2] ^= 0x10                    # one bit in the middle of the forces
    (root / "flipped.h5").write_bytes(bytes(data))
    (root / "results").mkdir(exist_ok=True)
    (root / "model.toml").write_text('ranks_per_node = 16\nnodes = [1]\nseries = [["sphere", "analytic"]]\n'
                                     'searches = ["cells"]\nn = [2500]\nmeasured_n = 20000\nmeasured_ranks = [1]\n')


def _fingerprint(folder: Path) -> dict:
    out = {}
    for p in sorted(folder.rglob("*")):
        if p.is_file():
            out[str(p.relative_to(folder))] = (hashlib.sha256(p.read_bytes()).hexdigest(), p.stat().st_mode)
    return out


def command(case: Case, folder: Path, fixtures: Path) -> list[str]:
    bindir = Path(sys.executable).parent
    args = [a.replace("{d}", str(folder)).replace("{fx}", str(fixtures)) for a in case.args]
    cmd = [str(bindir / "dembench"), *args]
    if case.ranks:
        from ..parallel import launcher

        cmd = launcher(case.ranks, bind=False) + cmd
    return cmd


def try_case(case: Case, folder: Path, fixtures: Path) -> dict:
    """Run one case in `folder` (made afresh); returns its row: outcome, exit status, seconds, stderr."""
    if folder.exists():
        shutil.rmtree(folder)
    folder.mkdir(parents=True)
    for name, content in case.files.items():
        content = _bad_timings() if content == "{bad_timings}" else content
        (folder / name).write_bytes(content if isinstance(content, bytes) else content.encode())
    for name in case.read_only:
        os.chmod(folder / name, 0o444)
    before = _fingerprint(folder)
    t0 = time.perf_counter()
    proc = subprocess.Popen(command(case, folder, fixtures), cwd=folder, stdin=subprocess.DEVNULL,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, errors="replace",
                            start_new_session=True, env=dict(os.environ, CI="true"))
    try:
        out, err = proc.communicate(timeout=case.limit)
        hung = False
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        out, err = proc.communicate()
        hung = True
    seconds = time.perf_counter() - t0
    lines = [ln for ln in err.splitlines() if ln.strip()]
    after = _fingerprint(folder)
    rc = proc.returncode
    if hung:
        outcome = "hang"
    elif "Traceback" in err or rc < 0 or rc >= 128:
        outcome = "crash"
    elif before != after:
        outcome = "lost"
    elif rc == 0:
        outcome = "accepted"
    elif (len(lines) != 1 or case.expect.lower() not in lines[0].lower()
          or (case.code is not None and rc != case.code)):
        outcome = "unclear"
    else:
        outcome = "clear"
    return {"case": case.name, "command": " ".join(["dembench", *case.args]) if not case.ranks else
            " ".join(["mpiexec", "-n", str(case.ranks), "dembench", *case.args]), "outcome": outcome,
            "exit": rc, "seconds": round(seconds, 2), "stderr": " | ".join(lines)[-600:],
            "changed": sorted(set(before.items()) ^ set(after.items()))[:3] if before != after else ""}


def try_all(work: Path, cases=None, workers: int = 2, log=None) -> list[dict]:
    """Every case (default CASES), `workers` at a time, in folders under `work`; rows in the cases' order."""
    fixtures = work / "fixtures"
    prepare_fixtures(fixtures)
    cases = list(CASES if cases is None else cases)

    def one(k):
        row = try_case(cases[k], work / f"case{k:03d}", fixtures)
        if log:
            log(f"{row['outcome']:8s} {row['seconds']:6.1f} s  {row['case']}")
        return row

    with ThreadPoolExecutor(max_workers=workers) as pool:
        return list(pool.map(one, range(len(cases))))


def counts(rows: list[dict]) -> dict:
    outcomes = ("clear", "unclear", "accepted", "crash", "hang", "lost")
    got = [r["outcome"] for r in rows]
    return {"tried": len(rows), **{o: got.count(o) for o in outcomes}}


__all__ = ["CASES", "Case", "counts", "prepare_fixtures", "try_all", "try_case"]

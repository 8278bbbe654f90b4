"""Last-level cache misses per particle-step against CG, simulated by valgrind's cachegrind (issue 31, item 4b):
is there a CG where a rank's working set leaves the cache and the cost per particle jumps, and does it sit
where the measured cost per particle bends (paper_serial.csv)? F8's mechanism, by the paper's sequel.

usage: python experiments/cache_study.py [--out results/cache_study.csv] [--cg 50,150,...] [--shape ellipsoid]
Needs valgrind (Debian package `valgrind`). Not in CI: tens of minutes.

The hardware counters are not exposed on these VMs (`perf stat`: cycles not supported); cachegrind simulates
the caches deterministically (the same counts whatever else runs), with a first-level data cache and one
last level (LL), which this study sets to
- `here`: this machine's L3 share per core (the L3 /sys reports, over the cores that share it), 16-way;
- `paper`: the paper's nodes' share, Intel Xeon E5-2670 (Sandy Bridge EP, 2 sockets x 8 cores, 20 MB L3
  per socket, 20-way, 64 B lines): 20 MB / 8 = 2.5 MB per core, 20-way;
L1d 32 KB 8-way in both (the E5-2670's; cachegrind's L1 model).
A point is one rank's step: the settled bed of CG bodies (one rank), or for CG 62,500 the busiest rank of
10^6 ellipsoids on one node (16 ranks: bench/emulate.py's rank, its halo held still). Each point runs twice
under cachegrind, with `steps` and 3 x `steps` timed steps after the same warm-up (JIT from the cache and
one step); the difference of the two runs' counts over the 2 x steps extra steps and the rank's bodies is
per particle-step: instructions, data references, D1 and LL misses (reads and writes).
"""
from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

from dembench.io.meta import metadata
from dembench.io.store import append_rows

ROOT = Path(__file__).resolve().parents[1]
CGS = (50, 150, 500, 2000, 5000, 20000, 62500)
PAPER_LL = (20 * 2 ** 20 // 8, 20, 64)      # bytes, ways, line: the E5-2670's L3 share of one core
L1D = (32 * 1024, 8, 64)
EVENTS = ("Ir", "Dr", "Dw", "D1mr", "D1mw", "DLmr", "DLmw")
COLUMNS = ["shape", "search", "resolver", "cg", "rows", "cache", "ll_bytes", "ll_ways", "steps"] + \
          [f"{e}_per_particle_step" for e in EVENTS] + ["ll_misses_per_particle_step"]

CHILD = r"""
import json, sys
from dembench.bench.beds import settled_bed
from dembench.config import scene_from_dict
from dembench.simulation import Simulation, System
shape, cg, search, resolver, steps = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4], int(sys.argv[5])
if cg == 62500:
    from dembench.bench.emulate import EmulatedPoint, point_geometry
    from dembench.parallel.emulated import EmulatedRank
    from dembench.parallel.layout import Layout
    p = EmulatedPoint(shape, 5000, (20, 10), search, resolver, 16, "least-halo")
    mosaic, scene, skin, width, blocks, dims = point_geometry(p)
    layout = Layout.of(mosaic.positions(), width, 16, dims)
    own, halo = layout.counts()
    r = int((own + halo).argmax())
    sim = EmulatedRank(scene, mosaic.particles(layout.own(r)), mosaic.particles(layout.halo(r)), System.of(mosaic.tile))
else:
    scene, bed, _ = settled_bed(shape, cg)
    sim = Simulation(scene_from_dict({**scene, "search": search, "resolver": resolver}), bed)
sim.run(1)
sim.run(steps)
print("ROWS", sim.particles.n, sim.n_owned)
"""


def ll_here() -> tuple[int, int, int]:
    """This machine's last-level cache share per core (bytes, 16 ways, its line): the L3 size over the CPUs
    sharing it, rounded down to a power of two sets (cachegrind needs one)."""
    base = Path("/sys/devices/system/cpu/cpu0/cache")
    for index in sorted(base.glob("index*"), reverse=True):
        level = int((index / "level").read_text())
        if level < 3:
            continue
        size = (index / "size").read_text().strip()
        value = int(size[:-1]) * {"K": 1024, "M": 2 ** 20}[size[-1]]
        shared = (index / "shared_cpu_list").read_text().strip()
        cpus = sum(int(b) - int(a) + 1 if "-" in part else 1
                   for part in shared.split(",") for a, _, b in [part.partition("-")] if part)
        line = int((index / "coherency_line_size").read_text())
        ways = 16
        sets = value // cpus // (ways * line)
        sets = 2 ** (sets.bit_length() - 1)
        return sets * ways * line, ways, line
    raise SystemExit("no L3 reported in /sys: give the LL size by hand")


def cachegrind(shape, cg, search, resolver, steps, ll, workdir) -> tuple[dict, int]:
    """({event: count} of the whole run, the rank's own rows) under cachegrind with the LL (bytes, ways, line)."""
    out = Path(workdir) / f"cg-{shape}-{cg}-{search}-{steps}-{ll[0]}.out"
    cmd = ["valgrind", "--tool=cachegrind", "--cache-sim=yes", f"--I1=32768,8,64", f"--D1={L1D[0]},{L1D[1]},{L1D[2]}",
           f"--LL={ll[0]},{ll[1]},{ll[2]}", f"--cachegrind-out-file={out}", sys.executable, "-c", CHILD,
           shape, str(cg), search, resolver, str(steps)]
    env = {**os.environ, "NUMBA_NUM_THREADS": "1", "PYTHONHASHSEED": "0"}
    proc = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True)
    if proc.returncode != 0:
        raise SystemExit(f"cachegrind failed ({shape} {cg} {search}): {proc.stderr[-1500:]}")
    rows = re.search(r"ROWS (\d+) (\d+)", proc.stdout)
    text = out.read_text()
    events = re.search(r"^events: (.*)$", text, re.M).group(1).split()
    summary = [int(v) for v in re.search(r"^summary: (.*)$", text, re.M).group(1).split()]
    out.unlink()
    return dict(zip(events, summary)), int(rows.group(2))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="results/cache_study.csv")
    ap.add_argument("--shape", default="ellipsoid")
    ap.add_argument("--resolver", default="yan2010")
    ap.add_argument("--cg", default=",".join(map(str, CGS)))
    ap.add_argument("--search", default="brute,cells")
    a = ap.parse_args()
    caches = {"here": ll_here(), "paper": PAPER_LL}
    meta = metadata()
    with tempfile.TemporaryDirectory() as work:
        for cg in map(int, a.cg.split(",")):
            steps = 1 if cg >= 20000 else 2 if cg >= 2000 else 5
            for search in a.search.split(","):
                for name, ll in caches.items():
                    short, n = cachegrind(a.shape, cg, search, a.resolver, steps, ll, work)
                    long, _ = cachegrind(a.shape, cg, search, a.resolver, 3 * steps, ll, work)
                    per = {f"{e}_per_particle_step": (long.get(e, 0) - short.get(e, 0)) / (2 * steps * n)
                           for e in EVENTS}
                    row = dict(shape=a.shape, search=search, resolver=a.resolver, cg=cg, rows=n, cache=name,
                               ll_bytes=ll[0], ll_ways=ll[1], steps=2 * steps, **per,
                               ll_misses_per_particle_step=per["DLmr_per_particle_step"] + per["DLmw_per_particle_step"],
                               **meta)
                    append_rows(a.out, [row], COLUMNS + list(meta), key=["shape", "search", "resolver", "cg", "cache"])
                    print(json.dumps({k: row[k] for k in ("cg", "search", "cache", "Ir_per_particle_step",
                                                          "ll_misses_per_particle_step")}), flush=True)


if __name__ == "__main__":
    main()

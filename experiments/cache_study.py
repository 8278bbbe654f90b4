"""Last-level cache misses per particle-step against CG, simulated by valgrind (issue 31, item 4b): is there a
CG where a rank's working set leaves the cache and its misses jump, and does it sit where the measured cost
per particle bends? F8's mechanism, by the paper's sequel.

usage: python experiments/cache_study.py [--out results/cache_study.csv] [--cg 50,150,...] [--search brute,cells]
Needs valgrind and a C compiler (Debian packages `valgrind`, `gcc`). Not in CI: about half an hour.

The hardware counters are not exposed on these VMs (`perf stat`: cycles not supported). Valgrind simulates a
first-level data cache and one last level (LL) deterministically (the same counts whatever else the machine
runs). Its cachegrind (3.19 here) counts a whole process, JIT compilation included; its callgrind tool counts
only between client requests, so a point runs under callgrind (--cache-sim=yes) uninstrumented through its
start and first step, is instrumented for one step (its caches warm, nothing counted), then counted over its
timed steps: a small C library (compiled here from valgrind's callgrind.h) makes the requests from Python.
The LL is set to
- `here`: this machine's L3 share per core (the L3 /sys reports, over the CPUs sharing it), 16-way, rounded
  down to a power-of-two number of sets (valgrind needs one);
- `paper`: the paper's nodes' share, Intel Xeon E5-2670 (Sandy Bridge EP, 2 sockets x 8 cores, 20 MB L3 per
  socket, 20-way, 64 B lines): 20 MB / 8 = 2.5 MB a core, 20-way;
L1d 32 KB 8-way, L1i 32 KB 8-way (the E5-2670's). Kernels are compiled for one CPU (NUMBA_CPU_NAME=haswell,
AVX2: valgrind 3.19 decodes no AVX-512) into a cache of their own, natively, before valgrind loads them.
A point is one rank's step: the settled bed of CG bodies (one rank), or for CG 62,500 the rank with the most
own + halo rows of 10^6 ellipsoids on one node (16 ranks: bench/emulate.py's rank, its halo held still).
Per particle-step = counts over the timed steps / (steps x the rank's own bodies): instructions (Ir), data
reads and writes (Dr, Dw), first-level and last-level data misses (D1mr, D1mw, DLmr, DLmw).
"""
from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from dembench.io.meta import metadata
from dembench.io.store import append_rows

ROOT = Path(__file__).resolve().parents[1]
CGS = (50, 150, 500, 2000, 5000, 20000, 62500)
PAPER_LL = (20 * 2 ** 20 // 8, 20, 64)      # bytes, ways, line: the E5-2670's L3 share of one core
L1 = (32 * 1024, 8, 64)
EVENTS = ("Ir", "Dr", "Dw", "D1mr", "D1mw", "DLmr", "DLmw")
KEY = ["shape", "search", "resolver", "cg", "cache"]
COLUMNS = KEY + ["rows", "halo", "ll_bytes", "ll_ways", "steps", "counted"] + \
          [f"{e}_per_particle_step" for e in EVENTS] + ["ll_misses_per_particle_step"]
NUMBA_TARGET = {"NUMBA_CPU_NAME": "haswell", "NUMBA_CPU_FEATURES": "", "NUMBA_NUM_THREADS": "1",
                "PYTHONHASHSEED": "0"}

HELPER = r"""
#include <valgrind/callgrind.h>
void instrument(void) { CALLGRIND_START_INSTRUMENTATION; }
void toggle_collect(void) { CALLGRIND_TOGGLE_COLLECT; }
"""

CHILD = r"""
import ctypes, sys
from dembench.simulation import Simulation, System
shape, cg, search, resolver, steps, helper = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4], int(sys.argv[5]), sys.argv[6]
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
    from dembench.bench.beds import settled_bed
    from dembench.config import scene_from_dict
    scene, bed, _ = settled_bed(shape, cg)
    sim = Simulation(scene_from_dict({**scene, "search": search, "resolver": resolver}), bed)
sim.run(1)                       # JIT from the cache, uninstrumented
lib = ctypes.CDLL(helper) if helper != "-" else None
if lib: lib.instrument()
sim.run(1)                       # the simulated caches warm; nothing counted
if lib: lib.toggle_collect()
sim.run(steps)
if lib: lib.toggle_collect()
print("ROWS", sim.n_owned, sim.particles.n - sim.n_owned, flush=True)
"""


def ll_here() -> tuple[int, int, int]:
    """This machine's last-level cache share per core (bytes, 16 ways, its line): the L3 size over the CPUs
    sharing it, rounded down to a power of two sets."""
    base = Path("/sys/devices/system/cpu/cpu0/cache")
    for index in sorted(base.glob("index*"), reverse=True):
        if int((index / "level").read_text()) < 3:
            continue
        size = (index / "size").read_text().strip()
        value = int(size[:-1]) * {"K": 1024, "M": 2 ** 20}[size[-1]]
        shared = (index / "shared_cpu_list").read_text().strip()
        cpus = sum(int(b) - int(a) + 1 if b else 1
                   for part in shared.split(",") if part for a, _, b in [part.partition("-")])
        line = int((index / "coherency_line_size").read_text())
        ways = 16
        sets = value // cpus // (ways * line)
        sets = 2 ** (sets.bit_length() - 1)
        return sets * ways * line, ways, line
    raise SystemExit("no L3 reported in /sys: give the LL size by hand")


def steps_for(cg: int) -> int:
    return 1 if cg >= 20000 else 2 if cg >= 2000 else 5


def child_env(numba_cache: str) -> dict:
    return {**os.environ, **NUMBA_TARGET, "NUMBA_CACHE_DIR": numba_cache}


def compile_kernels(shape, cgs, searches, resolver, numba_cache):
    """Run every point's child natively, once, so its kernels (compiled for NUMBA_TARGET) are cached before
    valgrind loads them."""
    for search in searches:
        for cg in sorted({min(cgs), *(c for c in cgs if c == 62500)}):
            proc = subprocess.run([sys.executable, "-c", CHILD, shape, str(cg), search, resolver, "1", "-"],
                                  cwd=ROOT, env=child_env(numba_cache), capture_output=True, text=True)
            if proc.returncode != 0:
                raise SystemExit(f"compiling {shape} {search} (CG {cg}) failed: {proc.stderr[-1500:]}")


def callgrind(shape, cg, search, resolver, steps, ll, helper, numba_cache, workdir) -> tuple[dict, int, int]:
    """({event: count over the timed steps}, own rows, halo rows) under callgrind with the LL (bytes, ways, line)."""
    out = Path(workdir) / f"cg-{shape}-{cg}-{search}-{ll[0]}.out"
    cmd = ["valgrind", "--tool=callgrind", "--cache-sim=yes", "--instr-atstart=no", "--collect-atstart=no",
           f"--I1={L1[0]},{L1[1]},{L1[2]}", f"--D1={L1[0]},{L1[1]},{L1[2]}", f"--LL={ll[0]},{ll[1]},{ll[2]}",
           f"--callgrind-out-file={out}", sys.executable, "-c", CHILD, shape, str(cg), search, resolver, str(steps),
           helper]
    proc = subprocess.run(cmd, cwd=ROOT, env=child_env(numba_cache), capture_output=True, text=True)
    rows = re.search(r"ROWS (\d+) (\d+)", proc.stdout)
    if proc.returncode != 0 or rows is None or not out.exists():
        raise SystemExit(f"callgrind failed ({shape} CG {cg} {search}): {proc.stderr[-1500:]}")
    text = out.read_text()
    events = re.search(r"^events: (.*)$", text, re.M).group(1).split()
    totals = re.search(r"^(?:totals|summary): (.*)$", text, re.M).group(1).split()
    out.unlink()
    return dict(zip(events, map(int, totals))), int(rows.group(1)), int(rows.group(2))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="results/cache_study.csv")
    ap.add_argument("--shape", default="ellipsoid")
    ap.add_argument("--resolver", default="yan2010")
    ap.add_argument("--cg", default=",".join(map(str, CGS)))
    ap.add_argument("--search", default="brute,cells")
    ap.add_argument("--jobs", type=int, default=2, help="valgrind processes at once (the counts do not depend on it)")
    a = ap.parse_args()
    cgs, searches = [int(c) for c in a.cg.split(",")], a.search.split(",")
    caches = {"here": ll_here(), "paper": PAPER_LL}
    meta = metadata()
    with tempfile.TemporaryDirectory() as work:
        helper = Path(work) / "libcallgrind_requests.so"
        (Path(work) / "requests.c").write_text(HELPER)
        subprocess.run(["gcc", "-shared", "-fPIC", "-O1", "-o", str(helper), str(Path(work) / "requests.c")], check=True)
        # kept between runs (numba checks each entry against its source): only the first run compiles
        numba_cache = str(Path(tempfile.gettempdir()) / "dembench-cache-study-numba")
        compile_kernels(a.shape, cgs, searches, a.resolver, numba_cache)
        jobs = [(cg, search, name, ll) for cg in cgs for search in searches for name, ll in caches.items()]
        # the shortest first: an interrupted study keeps every finished row (each is written as it ends)
        jobs.sort(key=lambda j: j[0] * (j[0] if j[1] == "brute" else 1))

        def one(job):
            cg, search, name, ll = job
            steps = steps_for(cg)
            counts, own, halo = callgrind(a.shape, cg, search, a.resolver, steps, ll, str(helper), numba_cache, work)
            per = {f"{e}_per_particle_step": counts.get(e, 0) / (steps * own) for e in EVENTS}
            row = dict(shape=a.shape, search=search, resolver=a.resolver, cg=cg, cache=name, rows=own, halo=halo,
                       ll_bytes=ll[0], ll_ways=ll[1], steps=steps, counted="callgrind cache simulation", **per,
                       ll_misses_per_particle_step=per["DLmr_per_particle_step"] + per["DLmw_per_particle_step"],
                       **meta)
            append_rows(a.out, [row], COLUMNS + list(meta), key=KEY)
            print(json.dumps({k: row[k] for k in ("cg", "search", "cache", "Ir_per_particle_step",
                                                  "ll_misses_per_particle_step")}), flush=True)

        with ThreadPoolExecutor(a.jobs) as pool:
            list(pool.map(one, jobs))


if __name__ == "__main__":
    main()

"""`dembench bench-search`: every neighbor search, and the libraries a user might pick instead, timed on
the same inputs in one process.

Inputs (centres (n,3) m, bounding radii (n,) m):
- `bed`: the settled sphere bed of n particles (the sweeps' beds, radii 1.0-1.4 mm); above the largest
  deposited size (BED_MAX) the settled bed of BED_MAX tiled side by side in x and y (a dense polydisperse
  bed with the deposited structure; seams where tiles meet);
- `cloud`: a random cloud, radii uniform in 1-3 mm (spread 3x), packing fraction 0.3 (overlaps allowed).
Every strategy's `pairs` and every peer's query filtered to the same contract (pairs within r_i + r_j,
i < j, sorted) are timed interleaved, single thread, JIT excluded (a warm-up call first), process CPU
time, min over repeats, each repeat looping calls for at least BUDGET s. `verlet` is timed on a moving
input (every particle drifting along its own random direction by MOTION x its radius per call, moved
outside the timer; the skin its default), reporting its build rate, and as `verlet-static` on the input
as it is (a settled bed: the list is only filtered). Peak resident memory growth of one call is measured in a fresh process per
strategy (peak reset through /proc/self/clear_refs).
"""
from __future__ import annotations

import json
import math
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from ..io.atomic import atomic_write_text
from ..io.meta import metadata
from ..io.store import append_rows, read_rows
from ..search import STRATEGIES, make_strategy, sort_pairs
from ..search.verlet import filter_pairs

COLUMNS = ["input", "n", "method", "seconds_per_call", "ns_per_particle", "pairs", "builds_per_call",
           "peak_mb", "repeats", "version", "git", "host", "cpu", "timestamp"]
KEY = ["input", "n", "method"]
BED_MAX = 5000
BRUTE_MAX = 20000           # brute beyond this would take minutes per call
BUDGET = 0.05
MOTION = 1e-3
PEERS = ("scipy", "freud", "vesin")


def bed_input(n: int, seed: int = 1, log=None):
    """Centres and radii of the settled sphere bed of n (n <= BED_MAX) or of tiled BED_MAX beds."""
    from .beds import settled_bed

    if n <= BED_MAX:
        _, p, _ = settled_bed("sphere", n, seed, log=log)
        return p.x.copy(), p.r_bound.copy()
    _, p, _ = settled_bed("sphere", BED_MAX, seed, log=log)
    lo, hi = p.x.min(axis=0) - p.r_bound.max(), p.x.max(axis=0) + p.r_bound.max()
    side = int(math.ceil(math.sqrt(n / p.n)))
    xs, rs = [], []
    for a in range(side):
        for b in range(side):
            xs.append(p.x + np.array([a * (hi[0] - lo[0]), b * (hi[1] - lo[1]), 0.0]))
            rs.append(p.r_bound)
    return np.concatenate(xs)[:n].copy(), np.concatenate(rs)[:n].copy()


def cloud_input(n: int, seed: int = 1):
    """The `cloud` input of n: centres (n,3) m uniform in a cube, radii (n,) m uniform in 1-3 mm, packing
    fraction 0.3."""
    rng = np.random.default_rng(seed)
    r = rng.uniform(1e-3, 3e-3, n)
    side = (4.0 / 3.0 * math.pi * float((r ** 3).sum()) / 0.3) ** (1.0 / 3.0)
    return rng.uniform(0.0, side, (n, 3)), r


def make_input(kind: str, n: int, log=None):
    """Centres (n,3) m and radii (n,) m of input `kind` (bed or cloud); ValueError for another."""
    if kind == "bed":
        return bed_input(n, log=log)
    if kind == "cloud":
        return cloud_input(n)
    raise ValueError(f"input = {kind!r}: allowed: bed, cloud")


def _contract(i, j, x, r):
    """Peer pairs (any order, either orientation) as the contract's sorted i < j pairs within r_i + r_j."""
    p = np.empty((len(i), 2), dtype=np.int64)
    p[:, 0] = np.minimum(i, j)
    p[:, 1] = np.maximum(i, j)
    return sort_pairs(filter_pairs(p, x, r), x.shape[0])


def peer_available(name: str) -> bool:
    """Whether the peer library `name` (scipy, freud, vesin) imports here."""
    try:
        __import__({"scipy": "scipy.spatial", "freud": "freud", "vesin": "vesin"}[name])
        return True
    except ImportError:
        return False


def peer_call(name: str, x, r):
    """A function () -> contract pairs by peer `name` on (x, r), single-threaded, set up outside the call."""
    cutoff = 2.0 * float(r.max())
    if name == "scipy":
        from scipy.spatial import cKDTree

        def call():
            p = cKDTree(x).query_pairs(cutoff, output_type="ndarray")
            return _contract(p[:, 0], p[:, 1], x, r)
    elif name == "freud":
        import freud

        freud.parallel.set_num_threads(1)
        lo, hi = x.min(axis=0), x.max(axis=0)
        box = freud.box.Box.cube(float((hi - lo).max()) + 4.0 * cutoff)      # no pair across the periodic seam
        centred = (x - 0.5 * (lo + hi)).astype(np.float32)

        def call():
            nl = freud.locality.AABBQuery(box, centred).query(
                centred, {"r_max": cutoff * (1 + 1e-6), "exclude_ii": True}).toNeighborList()
            i, j = nl.query_point_indices, nl.point_indices
            keep = i < j
            return _contract(i[keep], j[keep], x, r)
    elif name == "vesin":
        from vesin import NeighborList

        nlist = NeighborList(cutoff=cutoff, full_list=False, n_threads=1)
        box = np.zeros((3, 3))

        def call():
            i, j = nlist.compute(x, box, periodic=False, quantities="ij")
            return _contract(i, j, x, r)
    else:
        raise ValueError(f"peer = {name!r}: allowed: {', '.join(PEERS)}")
    return call


class _Drift:
    """Centres drifting MOTION x radius per call, each along its own random direction (for verlet)."""

    def __init__(self, x, r, seed=2):
        d = np.random.default_rng(seed).normal(size=x.shape)
        self.step = d / np.linalg.norm(d, axis=1)[:, None] * (MOTION * r)[:, None]
        self.x0, self.k = x, 0
        self.x = x.copy()

    def advance(self):
        self.k += 1
        np.multiply(self.step, self.k, out=self.x)
        self.x += self.x0


def method_call(method: str, x, r):
    """(call () -> pairs, advance () or None: moves the input between calls, untimed, strategy or None)
    for a strategy name, `verlet-static` or a peer name."""
    if method in PEERS:
        return peer_call(method, x, r), None, None
    if method == "verlet":
        s, drift = make_strategy(method), _Drift(x, r)
        return (lambda: s.pairs(drift.x, r)), drift.advance, s
    s = make_strategy("verlet" if method == "verlet-static" else method)
    return (lambda: s.pairs(x, r)), None, s


def time_points(kind: str, n: int, methods, repeats: int = 5, log=None) -> list[dict]:
    """One row per method on input (kind, n): CPU seconds per call, min over repeats, interleaved."""
    x, r = make_input(kind, n, log=log)
    calls = {}
    for m in methods:
        fn, advance, s = method_call(m, x, r)
        got = fn()                       # JIT, and the pair count
        calls[m] = (fn, advance, s, got.shape[0])
    best = dict.fromkeys(calls, math.inf)
    builds = {}
    for _ in range(repeats):
        for m, (fn, advance, s, _) in calls.items():
            b0, c0 = (s.builds, s.calls) if s is not None else (0, 0)
            count, t = 0, 0.0
            if advance is None:
                t0 = time.process_time()
                while t < BUDGET:
                    fn()
                    count += 1
                    t = time.process_time() - t0
            else:
                while t < BUDGET or count < 200:      # enough calls to include the rebuilds
                    advance()
                    t0 = time.process_time()
                    fn()
                    t += time.process_time() - t0
                    count += 1
            best[m] = min(best[m], t / count)
            if s is not None:
                builds[m] = (s.builds - b0) / max(s.calls - c0, 1)
    return [dict(input=kind, n=n, method=m, seconds_per_call=best[m], ns_per_particle=best[m] / n * 1e9,
                 pairs=calls[m][3], builds_per_call=builds.get(m, 1.0), peak_mb=float("nan"), repeats=repeats,
                 **metadata()) for m in calls]


_MEMORY_CHILD = r"""
import json, sys
import numpy as np
from dembench.bench.search_bench import method_call, make_input

def status(key):
    for line in open("/proc/self/status"):
        if line.startswith(key):
            return int(line.split()[1]) / 1024.0
kind, n, method = sys.argv[1], int(sys.argv[2]), sys.argv[3]
x, r = make_input(kind, n)
fn, _, _ = method_call(method, x[:2000].copy(), r[:2000].copy())
fn()                                                    # JIT on a small input
fn, _, _ = method_call(method, x, r)                   # verlet: its first call, a build (its worst)
before = status("VmRSS")
open("/proc/self/clear_refs", "w").write("5")           # reset the peak (VmHWM) to the current RSS
out = fn()
print(json.dumps({"peak_mb": status("VmHWM") - before, "pairs": int(out.shape[0])}))
"""


def peak_memory(kind: str, n: int, method: str) -> float:
    """Peak resident growth (MB) of one call of `method` on input (kind, n), in a fresh process."""
    res = subprocess.run([sys.executable, "-c", _MEMORY_CHILD, kind, str(n), method], capture_output=True,
                         text=True, check=True)
    return json.loads(res.stdout.strip().splitlines()[-1])["peak_mb"]


def default_methods(n: int) -> list[str]:
    """The methods timed by default at n: every strategy (brute only up to BRUTE_MAX), verlet-static and
    the peers that import."""
    ours = [m for m in STRATEGIES if m != "brute" or n <= BRUTE_MAX]
    return ours + ["verlet-static"] + [p for p in PEERS if peer_available(p)]


def bench(inputs, sizes, out=None, memory_at=None, repeats: int = 5, log=None, force: bool = False,
          progress=None) -> list[dict]:
    """Time every method on every (input, n) not already in `out`; memory_at: the sizes at which each
    method's peak memory is measured too. Rows are appended atomically as each point finishes.
    progress(k, label): after the k-th (input, n)."""
    done = read_rows(out) if out is not None and not force else None
    have = set()
    if done is not None and len(done):
        have = set(map(tuple, done[KEY].astype(str).values.tolist()))
    rows = []
    k = 0
    for kind in inputs:
        for n in sizes:
            k += 1
            if progress:
                progress(k - 1, f"bench-search {kind} n={n:,}")
            methods = [m for m in default_methods(n) if (kind, str(n), m) not in have]
            if not methods:
                if log:
                    log(f"{kind} n={n}: already measured, skipped")
                continue
            point = time_points(kind, n, methods, repeats=repeats, log=log)
            if memory_at and n in memory_at:
                for row in point:
                    row["peak_mb"] = peak_memory(kind, n, row["method"])
            if out is not None:
                append_rows(out, point, COLUMNS)
            rows += point
            if log:
                log(f"{kind} n={n}: " + ", ".join(f"{r['method']} {r['ns_per_particle']:.0f}" for r in point)
                    + " ns/particle")
    if progress:
        progress(k, "bench-search")
    return rows


def markdown(rows) -> str:
    """ns per particle per call, one row per (input, n), one column per method; peak MB where measured;
    the measured brute/cells crossover per input and each method's speed relative to `cells`."""
    import pandas as pd

    df = pd.DataFrame(rows)
    meta = df.iloc[0]
    lines = [f"Neighbor search, one call, single thread, CPU time, min over {int(df['repeats'].max())} repeats. "
             f"Measured on {meta['host']} / {meta['cpu']}; dembench {meta['version']} @ {meta['git']}. "
             "ns per particle (lower is faster); `verlet` on a drifting input (builds per call in brackets), "
             "`verlet-static` on the input as it is; peers filtered to the same contract.", ""]
    methods = [m for m in (*STRATEGIES, "verlet-static", *PEERS) if m in set(df["method"])]
    for kind, part in df.groupby("input", sort=False):
        lines += [f"**{kind}**", "", "| n | pairs/particle | " + " | ".join(methods) + " | cells vs scipy |",
                  "|---:|---:|" + "---:|" * len(methods) + "---:|"]
        for n, g in part.groupby("n"):
            by = g.set_index("method")
            cells = []
            for m in methods:
                if m not in by.index:
                    cells.append("–")
                    continue
                v = f"{by.loc[m, 'ns_per_particle']:,.0f}"
                if m == "verlet":
                    v += f" ({by.loc[m, 'builds_per_call']:.2f})"
                cells.append(v)
            ratio = (f"{by.loc['scipy', 'seconds_per_call'] / by.loc['cells', 'seconds_per_call']:.1f}x"
                     if "scipy" in by.index else "–")
            lines.append(f"| {n:,} | {by['pairs'].iloc[0] / n:.2f} | " + " | ".join(cells) + f" | {ratio} |")
        mem = part.dropna(subset=["peak_mb"])
        if len(mem):
            for n, g in mem.groupby("n"):
                lines += ["", f"Peak resident growth of one call at n = {n:,} (MB): " + ", ".join(
                    f"{m} {v:.0f}" for m, v in zip(g["method"], g["peak_mb"]))]
        both = part[part["method"].isin(["brute", "cells"])].pivot(index="n", columns="method",
                                                                    values="seconds_per_call").dropna()
        if len(both):
            faster = both.index[both["cells"] < both["brute"]]
            slower = both.index[both["cells"] >= both["brute"]]
            cross = (f"cells beats brute from n = {faster.min():,}" if len(faster) else "cells never beats brute")
            if len(faster) and len(slower) and slower.max() > faster.min():
                cross += f" (not yet at n = {slower.max():,})"
            lines += ["", f"Crossover: {cross}."]
        lines.append("")
    return "\n".join(lines)


def bench_table(inputs, sizes, memory_at=None, repeats: int = 5, out=None, force: bool = False, log=None,
                progress=None) -> str:
    """`dembench bench-search`: bench over inputs and sizes; with `out`, every row there (this run's and
    earlier ones) and its markdown table written beside it as .md; returns the table ("" when no row)."""
    rows = bench(inputs, sizes, out=out, memory_at=memory_at, repeats=repeats, log=log, force=force, progress=progress)
    if out is not None:
        rows = read_rows(out).to_dict("records")
        atomic_write_text(Path(out).with_suffix(".md"), markdown(rows))
    return markdown(rows) if rows else ""

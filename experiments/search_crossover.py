"""Neighbor estimate alone, brute vs cells, on the settled sphere beds: where does O(n) start to win?

usage: python experiments/search_crossover.py [--cg 50,75,100,150,300,500] [--out results/search_crossover.csv]
Times `STRATEGIES[name].pairs` on each bed's positions, interleaved, process CPU time, min over 7 repeats
of a batch of calls (the noise-robust method of ../shared/research/env.md), one row per (cg, search).
"""
from __future__ import annotations

import argparse
import time

from dembench.bench.beds import settled_bed
from dembench.io.meta import metadata
from dembench.io.store import append_rows
from dembench.search import STRATEGIES

COLUMNS = ["shape", "cg", "search", "seconds_per_call", "pairs", "repeats", "calls_per_repeat", "version", "git",
           "host", "cpu", "timestamp"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cg", default="50,75,100,150,300,500,2000,5000")
    ap.add_argument("--out", default="results/search_crossover.csv")
    a = ap.parse_args()
    for n in [int(v) for v in a.cg.split(",")]:
        _, p, _ = settled_bed("sphere", n, 1, log=print)
        calls = max(200_000 // n, 5)
        best = {k: float("inf") for k in STRATEGIES}
        for _ in range(7):
            for name, s in STRATEGIES.items():
                s.pairs(p.x, p.r_bound)
                t = time.process_time()
                for _ in range(calls):
                    s.pairs(p.x, p.r_bound)
                best[name] = min(best[name], (time.process_time() - t) / calls)
        pairs = STRATEGIES["cells"].pairs(p.x, p.r_bound).shape[0]
        rows = [dict(shape="sphere", cg=n, search=k, seconds_per_call=v, pairs=pairs, repeats=7,
                     calls_per_repeat=calls, **metadata()) for k, v in best.items()]
        append_rows(a.out, rows, COLUMNS)
        print(f"cg {n}: " + ", ".join(f"{k} {v * 1e6:.2f} us" for k, v in best.items())
              + f", brute/cells {best['brute'] / best['cells']:.3f}")


if __name__ == "__main__":
    main()

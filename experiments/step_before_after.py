"""The step's time before and after a change, in one sitting: for each shape and search, the settled bed timed
by this checkout's dembench and by another checkout's (a worktree of the commit before), one process per
repeat (pinned to one core, the median of five timed blocks), the two interleaved, so drift spreads over both alike. Rows into a CSV (one per process) and the
medians and their ratio printed.

    git worktree add /tmp/before <commit>
    python experiments/step_before_after.py --before /tmp/before --out results/step_before_after.csv

(issue 33: validation must stay outside the step's loops: after / before within 2% on the median of >= 7
interleaved repeats.)
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd

from dembench.io.atomic import atomic_write_text
from dembench.io.meta import metadata

ROOT = Path(__file__).resolve().parents[1]
# one timed point: the settled bed, its fast resolver; BLOCKS times (warm-up, then `steps` timed steps), the
# median block's t_step printed (s): one slow block (a page fault, a timer interrupt storm) does not move it
BLOCKS = 5
POINT = f"""
import json, statistics, sys
from dembench.bench.beds import settled_bed
from dembench.bench.runner import measure
from dembench.bench.spec import resolver_for
shape, n, search, steps = sys.argv[1], int(sys.argv[2]), sys.argv[3], int(sys.argv[4])
scene, p, _ = settled_bed(shape, n, 1)
t = [measure(scene, p, search, resolver_for(shape, "fast"), steps, 20)["t_step"] for _ in range({BLOCKS})]
print(json.dumps({{"t_step": statistics.median(t)}}))
"""
STEPS = {"sphere": 400, "ellipsoid": 100, "poly-ellipsoid": 60}


def one(code: Path, shape: str, n: int, search: str) -> float:
    env = dict(os.environ, PYTHONPATH=str(code), NUMBA_NUM_THREADS="1")
    pin = ["taskset", "-c", str(os.cpu_count() - 1)] if shutil.which("taskset") else []   # one core, always the same
    out = subprocess.run(pin + [sys.executable, "-c", POINT, shape, str(n), search, str(STEPS[shape])], env=env,
                         capture_output=True, text=True, check=True, cwd=code).stdout
    return json.loads(out.strip().splitlines()[-1])["t_step"]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--before", required=True, help="a checkout of the commit before (git worktree add)")
    ap.add_argument("--out", default="runs/step_before_after.csv")
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--n", type=int, default=2000)
    a = ap.parse_args(argv)
    before = Path(a.before).resolve()
    commit = lambda path: subprocess.run(["git", "-C", str(path), "rev-parse", "--short", "HEAD"],   # noqa: E731
                                         capture_output=True, text=True).stdout.strip()
    rows = []
    for repeat in range(a.repeats):
        for shape in ("sphere", "ellipsoid", "poly-ellipsoid"):
            for search in ("brute", "cells"):
                for which, code in (("before", before), ("after", ROOT)) if repeat % 2 == 0 else \
                        (("after", ROOT), ("before", before)):
                    t = one(code, shape, a.n, search)
                    rows.append({"shape": shape, "search": search, "n": a.n, "which": which, "code": commit(code),
                                 "repeat": repeat, "t_step": t})
                    print(f"{repeat} {shape:15s} {search:6s} {which:6s} {t * 1e3:.3f} ms", file=sys.stderr)
    frame = pd.DataFrame(rows).assign(**metadata())
    atomic_write_text(a.out, frame.to_csv(index=False))
    med = frame.groupby(["shape", "search", "which"])["t_step"].median().unstack()
    med["after / before"] = med["after"] / med["before"]
    print(med.to_string(float_format=lambda v: f"{v:.4g}"))
    return 0


if __name__ == "__main__":
    sys.exit(main())

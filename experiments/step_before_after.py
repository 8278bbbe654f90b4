"""The step's time before and after a change, in one sitting and one process: for each shape and search,
the settled bed stepped by this checkout's dembench and by another checkout's (a copy of its package loaded
as `dembench_before`), in alternating timed blocks of the same length on the same core, so that the
machine's drift (on a shared VM, the same point runs up to 2x slower from one minute to the next) falls
on both alike; each point twice, in two processes, once with each side's simulation built first (where
the arrays land moves a step by up to 7%, whichever code it is). One row per block into a CSV; printed per shape and search: each side's median step and the
median of the paired block ratios after / before with its bootstrap 95% interval.

    git worktree add /tmp/before <commit>
    python experiments/step_before_after.py --before /tmp/before --out results/step_before_after.csv

(issues 33 and 34: a change outside the step's loops must leave after / before within 2%, the median of
>= 7 interleaved repeats in one sitting.)
"""
from __future__ import annotations

import argparse
import importlib
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

from dembench.io.atomic import atomic_write_text
from dembench.io.meta import metadata
from dembench.report.intervals import paired_ratio_interval

ROOT = Path(__file__).resolve().parents[1]
# steps per block (about 0.05-0.25 s here: short blocks follow the drift closely, many of them narrow the
# interval of the paired ratio)
STEPS = {"sphere": 100, "ellipsoid": 25, "poly-ellipsoid": 15}
POINTS = [(shape, search) for shape in STEPS for search in ("brute", "cells")]


def package_copy(checkout: Path, into: Path) -> Path:
    """The checkout's dembench package copied as `dembench_before` under `into` (its shipped beds linked,
    not copied); returns `into` for sys.path."""
    target = into / "dembench_before"
    shutil.copytree(checkout / "dembench", target, ignore=shutil.ignore_patterns("__pycache__", "data"))
    os.symlink(checkout / "dembench" / "data", target / "data")
    return into


def simulation(package: str, shape: str, n: int, search: str):
    """A Simulation of the settled bed (seed 1, the shape's fast resolver) built by `package`'s own code."""
    beds = importlib.import_module(f"{package}.bench.beds")
    spec = importlib.import_module(f"{package}.bench.spec")
    config = importlib.import_module(f"{package}.config")
    engine = importlib.import_module(f"{package}.simulation")
    scene, particles, _ = beds.settled_bed(shape, n, 1)
    sc = config.scene_from_dict({**scene, "search": search, "resolver": spec.resolver_for(shape, "fast")})
    return engine.Simulation(sc, particles.copy())


def paired_blocks(shape: str, n: int, search: str, blocks: int, first: str, warmup: int = 20) -> list[dict]:
    """`blocks` timed blocks of each side, alternating (before first in even blocks), after a warm-up; the
    side `first` built first (where a simulation's arrays land moves its step by up to 7% here, so each point
    runs in two processes, one per order, and the ratio pools both)."""
    order = (first, "after" if first == "before" else "before")
    sims = {which: simulation("dembench_before" if which == "before" else "dembench", shape, n, search)
            for which in order}
    for sim in sims.values():
        sim.run(warmup)
    rows = []
    for block in range(blocks):
        for which in (("before", "after") if block % 2 == 0 else ("after", "before")):
            sim = sims[which]
            sim.reset_timers()
            sim.run(STEPS[shape])
            s = sim.summary()
            rows.append({"shape": shape, "search": search, "n": n, "which": which, "built_first": first,
                         "repeat": block,
                         "steps": STEPS[shape], "t_step": s["t_step"], "cpu_step": s.get("cpu_step")})
    return rows


def summary(frame: pd.DataFrame) -> pd.DataFrame:
    out = []
    for (shape, search), g in frame.groupby(["shape", "search"], sort=False):
        w = g.pivot(index=["built_first", "repeat"], columns="which", values="t_step")
        ratio, lo, hi = paired_ratio_interval(w["after"].to_numpy(), w["before"].to_numpy())
        by_order = {f: float((v["after"] / v["before"]).median()) for f, v in w.groupby(level=0)}
        out.append({"shape": shape, "search": search, "blocks": len(w), "before_ms": 1e3 * w["before"].median(),
                    "after_ms": 1e3 * w["after"].median(), "after/before": ratio, "lo": lo, "hi": hi,
                    "before built first": by_order.get("before", np.nan),
                    "after built first": by_order.get("after", np.nan),
                    "block spread": float(w["before"].max() / w["before"].min())})
    return pd.DataFrame(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--before", type=Path, help="a checkout of the commit before (git worktree add)")
    ap.add_argument("--out", default="runs/step_before_after.csv")
    ap.add_argument("--blocks", type=int, default=30, help="timed blocks per side, point and build order (>= 7)")
    ap.add_argument("--n", type=int, default=2000)
    ap.add_argument("--only", action="append", metavar="SHAPE:SEARCH", help="measure these points only (repeatable) "
                    "[default: every shape with brute and cells]")
    ap.add_argument("--point", nargs=2, metavar=("SHAPE", "SEARCH"), help=argparse.SUPPRESS)   # one child's work
    ap.add_argument("--copy", type=Path, help=argparse.SUPPRESS)
    ap.add_argument("--first", default="before", help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.point:                       # a child: one point, its rows as JSON on stdout
        sys.path.insert(0, str(a.copy))
        print(json.dumps(paired_blocks(a.point[0], a.n, a.point[1], a.blocks, a.first)))
        return 0
    if a.before is None:
        ap.error("--before is required")
    commit = lambda path: subprocess.run(["git", "-C", str(path), "rev-parse", "--short", "HEAD"],   # noqa: E731
                                         capture_output=True, text=True).stdout.strip()
    codes = {"before": commit(a.before), "after": commit(ROOT)}
    pin = ["taskset", "-c", str(os.cpu_count() - 1)] if shutil.which("taskset") else []   # one core, always the same
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        copy = package_copy(a.before.resolve(), Path(tmp))
        chosen = [tuple(o.split(":")) for o in a.only] if a.only else POINTS
        for shape, search in chosen:          # one process per point and order: nothing carried over
            got = []
            for first in ("before", "after"):
                out = subprocess.run(pin + [sys.executable, __file__, "--point", shape, search, "--copy", str(copy),
                                            "--blocks", str(a.blocks), "--n", str(a.n), "--first", first],
                                     env=dict(os.environ, NUMBA_NUM_THREADS="1"), capture_output=True, text=True,
                                     check=True, cwd=ROOT).stdout
                got += json.loads(out.strip().splitlines()[-1])
            rows += [dict(r, code=codes[r["which"]]) for r in got]
            print(summary(pd.DataFrame(got)).to_string(index=False, float_format=lambda v: f"{v:.4g}"),
                  file=sys.stderr, flush=True)
    frame = pd.DataFrame(rows).assign(**metadata())
    atomic_write_text(a.out, frame.to_csv(index=False))
    print(summary(frame).to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Peak memory of a run at scale: `dembench run SCENE` in a child process, its peak resident set (the
child's ru_maxrss, what `/usr/bin/time -v` calls "Maximum resident set size") and the bodies it held, one
row per repeat into a CSV (results/memory.csv), with the host, CPU, version and sitting of every row.

    python experiments/memory_study.py --scene experiments/million_ellipsoids.toml --out results/memory.csv

The peak includes the Python and numba runtime and the JIT's compiled code (about 0.2 GB of it at any n).
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import pandas as pd

from dembench.io.atomic import atomic_write_text
from dembench.io.meta import metadata

ROOT = Path(__file__).resolve().parents[1]


def peak_of_run(scene: Path) -> tuple[float, float]:
    """(peak resident set of `dembench run scene` in bytes, wall seconds); the run's failure raises."""
    dembench = Path(sys.executable).with_name("dembench")
    t0 = time.perf_counter()
    pid = subprocess.Popen([str(dembench), "run", str(scene)], stdout=subprocess.DEVNULL,
                           env=dict(os.environ, NUMBA_NUM_THREADS="1")).pid
    _, status, usage = os.wait4(pid, 0)
    if status != 0:
        raise SystemExit(f"dembench run {scene} failed (wait status {status})")
    return usage.ru_maxrss * 1024.0, time.perf_counter() - t0       # Linux: ru_maxrss in kB


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", type=Path, default=ROOT / "experiments" / "million_ellipsoids.toml")
    ap.add_argument("--out", default="runs/memory.csv")
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args(argv)
    spec = tomllib.loads(a.scene.read_text())
    n, shape = int(spec["generate"]["count"]), spec["generate"]["shape"]
    rows = []
    for repeat in range(a.repeats):
        peak, wall = peak_of_run(a.scene)
        rows.append({"scene": a.scene.name, "shape": shape, "n": n, "resolver": spec.get("resolver", ""),
                     "steps": spec["steps"], "repeat": repeat, "peak_bytes": peak, "bytes_per_body": peak / n,
                     "wall_s": round(wall, 2)})
        print(f"{repeat}: peak {peak / 1e9:.3f} GB, {peak / n:.0f} B per body, {wall:.1f} s", file=sys.stderr)
    atomic_write_text(a.out, pd.DataFrame(rows).assign(**metadata()).to_csv(index=False))
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Every hostile input and fault of dembench/bench/reliability.py, tried as a user would, into a CSV (one
row per case: its command, outcome, exit status, seconds and what it printed) and the counts.

    python experiments/reliability.py --out results/reliability.csv      (make reliability; ~2 min)

--code DIR runs the cases against another checkout's package (a worktree of an older commit: `git worktree
add /tmp/before <commit>`), the fixtures still made by this one, for a before/after.
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import pandas as pd

from dembench.bench.reliability import counts, try_all
from dembench.io.atomic import atomic_write_text
from dembench.io.meta import metadata
from dembench.paths import study_csv


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(study_csv("reliability")))
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--code", default=None, help="a checkout whose dembench the cases run (PYTHONPATH)")
    a = ap.parse_args(argv)
    if a.code:
        os.environ["PYTHONPATH"] = str(Path(a.code).resolve())      # the cases' processes only
    with tempfile.TemporaryDirectory() as work:
        rows = try_all(Path(work), workers=a.workers, log=lambda m: print(m, file=sys.stderr))
    frame = pd.DataFrame(rows).drop(columns=["changed"]).assign(**metadata())
    if a.code:
        frame["code"] = subprocess.run(["git", "-C", a.code, "rev-parse", "--short", "HEAD"], capture_output=True,
                                       text=True).stdout.strip()
    atomic_write_text(a.out, frame.to_csv(index=False))
    c = counts(rows)
    print(" ".join(f"{k} {v}" for k, v in c.items()))
    for command, group in frame.groupby(frame["case"].str.split(":").str[0].str.replace(r" \d$", "", regex=True)):
        print(f"  {command}: {len(group)} tried, {(group.outcome == 'clear').sum()} clear")
    return 0 if c["clear"] == c["tried"] else 1


if __name__ == "__main__":
    sys.exit(main())

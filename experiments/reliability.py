"""Every hostile input and fault of dembench/bench/reliability.py, tried as a user would, into a CSV (one
row per case: its command, outcome, exit status, seconds and what it printed) and the counts.

    python experiments/reliability.py --out results/reliability.csv      (make reliability; ~2 min)
"""
from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import pandas as pd

from dembench.bench.reliability import counts, try_all
from dembench.io.meta import metadata
from dembench.io.store import atomic_write_text


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="results/reliability.csv")
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as work:
        rows = try_all(Path(work), workers=a.workers, log=lambda m: print(m, file=sys.stderr))
    frame = pd.DataFrame(rows).drop(columns=["changed"]).assign(**metadata())
    atomic_write_text(a.out, frame.to_csv(index=False))
    c = counts(rows)
    print(" ".join(f"{k} {v}" for k, v in c.items()))
    return 0 if c["clear"] == c["tried"] else 1


if __name__ == "__main__":
    sys.exit(main())

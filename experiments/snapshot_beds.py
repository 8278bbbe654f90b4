"""Write the settled 500-particle beds of each shape to results/snapshots/ (the pictures of `make figures`
and the README are drawn from them). Deposits a bed that is not cached yet (minutes per shape).

    .venv/bin/python experiments/snapshot_beds.py [--n 500] [--out results/snapshots]
"""
import argparse
from pathlib import Path

from dembench.bench.beds import SHAPE_AXES, settled_bed
from dembench.io.hdf5 import write_particles
from dembench.progress import Progress


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=500)
    ap.add_argument("--out", default="results/snapshots")
    args = ap.parse_args()
    paths = []
    with Progress(len(SHAPE_AXES), "snapshot beds", unit="beds", announce=True) as bar:
        for k, shape in enumerate(SHAPE_AXES, 1):
            scene, particles, info = settled_bed(shape, args.n, seed=1, log=print)
            path = Path(args.out) / f"{shape}-bed-{args.n}.h5"
            write_particles(path, particles, {"scene": scene, "info": info})
            paths.append(path)
            bar.update(k)
    for path in paths:
        print(path)


if __name__ == "__main__":
    main()

"""Import the paper code's own four settled ellipsoid beds (ParaEllip3d's files) as shipped beds of protocol 3
(issue 32, item 4): dembench/data/beds/ellipsoid-n{150,500,2000,5000}-seed1-p3.h5 and their manifest entries.

usage: python experiments/import_paper_code_beds.py [--from ../shared/peers/paraellip3d/beds]
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

from dembench.bench import shipped_beds
from dembench.bench.beds import DT_FRACTION, PAPER_CODE_BEDS
from dembench.bench.paper_code_beds import SIZES, read_bed, scene
from dembench.config import scene_from_dict
from dembench.io.meta import machine, metadata
from dembench.simulation import Simulation

ROOT = Path(__file__).resolve().parents[1]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--from", dest="src", default=str(ROOT.parent / "shared" / "peers" / "paraellip3d" / "beds"))
    a = ap.parse_args()
    for n in SIZES:
        t = time.perf_counter()
        box, particles = read_bed(a.src, n)
        sc = scene(box, n)
        critical = Simulation(scene_from_dict({**sc, "dt": 1e-9, "allow_unstable": True}), particles.copy()).critical.dt
        sc["dt"] = DT_FRACTION * critical
        stats = shipped_beds.loaded_statistics(sc, particles)
        info = {"shape": "ellipsoid", "n": n, "seed": 1, "protocol": PAPER_CODE_BEDS, "stages": [],
                "stage_steps": [], "dt": sc["dt"], "build_seconds": time.perf_counter() - t,
                "source": f"ParaEllip3d {Path(a.src).name}/ell_n{n}_settled.particle and .boundary "
                          "(../shared/peers/paraellip3d/README.md)", **stats, **metadata(), **machine()}
        entry = shipped_beds.add(sc, particles, info, stats)
        print(f"{entry['file']}: {entry['bytes'] / 1e3:.0f} kB, pairs/body {stats['pairs_per_particle']:.2f}, "
              f"coordination {stats['coordination']:.2f}, packing {stats['packing_fraction']:.3f}")


if __name__ == "__main__":
    main()

"""The paper's published numbers (Yan & Regueiro, Tables 1-6) as data, for side-by-side tables.

Serial tables were measured on a 2010 Xeon X5690 workstation (wall seconds per time step on a packed
bed); Table 6 on up to 1,024 16-core nodes. `table(k)` returns Table k as a tidy DataFrame.
"""
from __future__ import annotations

from .particles import ELLIPSOID, KIND_NAMES, POLY_ELLIPSOID, SPHERE

CG = (50, 150, 500, 2000, 5000)
SHAPES = tuple(KIND_NAMES[k] for k in (SPHERE, ELLIPSOID, POLY_ELLIPSOID))   # the study's, in the paper's order
# the resolver of each shape's paper-style rows: the paper's own (analytic; yan2010, whose poly-ellipsoid
# form is the paper code's octant pairs, shapes/octant_pairs.py)
PAPER_RESOLVER = {"sphere": "analytic", "ellipsoid": "yan2010", "poly-ellipsoid": "yan2010"}

# Table 1: NSF (%) by shape and search
NSF_PERCENT = {
    ("ellipsoid", "brute"): (0.6, 1.3, 4.0, 13.2, 27.3),
    ("ellipsoid", "cells"): (1.7, 1.8, 2.1, 2.9, 2.8),
    ("poly-ellipsoid", "brute"): (0.2, 0.4, 1.1, 4.0, 9.0),
    ("poly-ellipsoid", "cells"): (0.3, 0.5, 0.6, 0.7, 0.8),
}

# Table 2: overall serial wall time (s per step)
OVERALL = {
    ("ellipsoid", "brute"): (3.56e-3, 1.26e-2, 5.40e-2, 2.71e-1, 8.66e-1),
    ("ellipsoid", "cells"): (3.61e-3, 1.25e-2, 5.12e-2, 2.35e-1, 6.18e-1),
    ("poly-ellipsoid", "brute"): (2.19e-2, 6.15e-2, 2.89e-1, 1.33, 3.66),
    ("poly-ellipsoid", "cells"): (2.21e-2, 6.14e-2, 2.79e-1, 1.28, 3.31),
}

CG_345 = (150, 500, 2000, 5000)
# Tables 3, 4, 5: neighbor estimate, contact resolution, overall computation (s per step)
NEIGHBOR = {
    ("sphere", "brute"): (1.44e-4, 1.80e-3, 3.71e-2, 2.26e-1),
    ("ellipsoid", "brute"): (1.69e-4, 2.19e-3, 3.57e-2, 2.37e-1),
    ("poly-ellipsoid", "brute"): (2.76e-4, 3.31e-3, 5.36e-2, 3.31e-1),
    ("sphere", "cells"): (1.28e-4, 6.26e-4, 3.09e-3, 8.30e-3),
    ("ellipsoid", "cells"): (2.28e-4, 1.08e-3, 6.70e-3, 1.70e-2),
    ("poly-ellipsoid", "cells"): (3.07e-4, 1.59e-3, 9.16e-3, 2.49e-2),
}
RESOLUTION = {
    ("sphere", "brute"): (1.18e-4, 4.72e-4, 2.56e-3, 7.41e-3),
    ("ellipsoid", "brute"): (1.15e-2, 4.86e-2, 2.21e-1, 5.94e-1),
    ("poly-ellipsoid", "brute"): (5.81e-2, 2.74e-1, 1.23, 3.21),
    ("sphere", "cells"): (1.20e-4, 4.81e-4, 2.06e-3, 5.64e-3),
    ("ellipsoid", "cells"): (1.14e-2, 4.69e-2, 2.14e-1, 5.66e-1),
    ("poly-ellipsoid", "cells"): (5.79e-2, 2.66e-1, 1.22, 3.16),
}
COMPUTATION = {
    ("sphere", "brute"): (8.78e-4, 4.62e-3, 4.97e-2, 2.59e-1),
    ("ellipsoid", "brute"): (1.26e-2, 5.40e-2, 2.71e-1, 8.66e-1),
    ("poly-ellipsoid", "brute"): (6.15e-2, 2.89e-1, 1.33, 3.66),
    ("sphere", "cells"): (8.52e-4, 3.49e-3, 1.48e-2, 3.97e-2),
    ("ellipsoid", "cells"): (1.25e-2, 5.12e-2, 2.35e-1, 6.18e-1),
    ("poly-ellipsoid", "cells"): (6.14e-2, 2.79e-1, 1.28, 3.31),
}

# Table 6: 1M ellipsoids; nodes -> (wall brute, wall cells, speedup brute, speedup cells,
# efficiency brute, efficiency cells); 16 cores per node
TABLE6 = {
    1: (128284.2, 85997.2, 1.0, 1.0, 1.0, 1.0),
    2: (27783.8, 23770.4, 4.6, 3.6, 2.3, 1.8),
    4: (6135.4, 4502.4, 20.9, 19.1, 5.2, 4.8),
    8: (1597.1, 1048.0, 80.3, 82.1, 10.0, 10.3),
    16: (477.2, 470.1, 268.8, 182.9, 16.8, 11.4),
    32: (277.3, 259.3, 462.6, 331.7, 14.5, 10.4),
    64: (134.3, 171.9, 955.3, 500.3, 14.9, 7.8),
    128: (97.3, 125.4, 1318.3, 686.0, 10.3, 5.4),
    256: (81.4, 101.3, 1575.2, 848.6, 6.2, 3.3),
    512: (71.7, 87.6, 1788.2, 982.2, 3.5, 1.9),
    768: (83.1, 95.3, 1544.5, 902.0, 2.0, 1.2),
    1024: (71.6, 82.5, 1792.9, 1042.5, 1.8, 1.0),
}


def _tidy(data: dict, cgs, value: str):
    import pandas as pd

    rows = [{"shape": shape, "search": search, "cg": cg, value: v}
            for (shape, search), vals in data.items() for cg, v in zip(cgs, vals)]
    return pd.DataFrame(rows)


def table(k: int):
    """The paper's Table k (1-6) as a tidy pandas DataFrame (times in s per step, NSF as a fraction)."""
    import pandas as pd

    if k == 1:
        t = _tidy(NSF_PERCENT, CG, "nsf")
        t["nsf"] /= 100.0
        return t
    if k == 2:
        return _tidy(OVERALL, CG, "t_step")
    if k in (3, 4, 5):
        return _tidy({3: NEIGHBOR, 4: RESOLUTION, 5: COMPUTATION}[k], CG_345,
                     {3: "t_neighbor", 4: "t_resolution", 5: "t_step"}[k])
    if k == 6:
        cols = ["wall_brute", "wall_cells", "speedup_brute", "speedup_cells", "efficiency_brute",
                "efficiency_cells"]
        return pd.DataFrame([{"nodes": n, "ranks": 16 * n, **dict(zip(cols, v))} for n, v in TABLE6.items()])
    raise ValueError(f"table = {k}: allowed: 1, 2, 3, 4, 5, 6")


# The paper's own code (ParaEllip3d, serial O(n^2) path) run on the project's machine, one core, on packed beds
# of its reference deposition input (../shared/PAPER.md): wall s per step by N, and the beds' bounding-sphere
# candidate pairs per particle
PAPER_CODE_HERE = {150: 3.72e-3, 500: 1.39e-2, 2000: 7.17e-2, 5000: 2.35e-1}
PAPER_CODE_PAIRS_PER_PARTICLE = (3.0, 3.7)

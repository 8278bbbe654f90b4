"""The paper's published numbers (Yan & Regueiro, Tables 1-6), each kept as the digits the paper prints, for
side-by-side tables. tests/test_paper.py rebuilds every table row from these strings and finds it, as printed,
in the paper's text; a value derived from them (a ratio the paper does not print) is computed where it is
used and labelled derived where it is shown.

Serial tables were measured on a 2010 Xeon X5690 workstation (wall seconds per time step on a packed
bed); Table 6 on up to 1,024 16-core nodes. `table(k)` returns Table k as a tidy DataFrame of floats.
"""
from __future__ import annotations

from .particles import ELLIPSOID, POLY_ELLIPSOID, SPHERE
from .shapes.registry import NAMES as KIND_NAMES

CG = (50, 150, 500, 2000, 5000)
SHAPES = tuple(KIND_NAMES[k] for k in (SPHERE, ELLIPSOID, POLY_ELLIPSOID))   # the study's, in the paper's order
# the resolver of each shape's paper-style rows: the paper's own (analytic; yan2010, whose poly-ellipsoid
# form is the paper code's octant pairs, shapes/octant_pairs.py)
PAPER_RESOLVER = {"sphere": "analytic", "ellipsoid": "yan2010", "poly-ellipsoid": "yan2010"}

# Table 1: NSF (%) by shape and search, at CG
NSF_PERCENT = {
    ("ellipsoid", "brute"): ("0.6", "1.3", "4.0", "13.2", "27.3"),
    ("ellipsoid", "cells"): ("1.7", "1.8", "2.1", "2.9", "2.8"),
    ("poly-ellipsoid", "brute"): ("0.2", "0.4", "1.1", "4.0", "9.0"),
    ("poly-ellipsoid", "cells"): ("0.3", "0.5", "0.6", "0.7", "0.8"),
}

# Table 2: overall serial wall time (s per step) at CG, and its printed brute / cells ratio
OVERALL = {
    ("ellipsoid", "brute"): ("3.56E-03", "1.26E-02", "5.40E-02", "2.71E-01", "8.66E-01"),
    ("ellipsoid", "cells"): ("3.61E-03", "1.25E-02", "5.12E-02", "2.35E-01", "6.18E-01"),
    ("poly-ellipsoid", "brute"): ("2.19E-02", "6.15E-02", "2.89E-01", "1.33E+00", "3.66E+00"),
    ("poly-ellipsoid", "cells"): ("2.21E-02", "6.14E-02", "2.79E-01", "1.28E+00", "3.31E+00"),
}
OVERALL_RATIO = {"ellipsoid": ("0.984", "1.002", "1.055", "1.155", "1.401"),
                 "poly-ellipsoid": ("0.989", "1.002", "1.037", "1.043", "1.108")}

CG_345 = (150, 500, 2000, 5000)
# Tables 3, 4, 5: neighbor estimate, contact resolution, overall computation (s per step) at CG_345, and
# each table's printed poly / ellipsoid row
NEIGHBOR = {
    ("sphere", "brute"): ("1.44E-04", "1.80E-03", "3.71E-02", "2.26E-01"),
    ("ellipsoid", "brute"): ("1.69E-04", "2.19E-03", "3.57E-02", "2.37E-01"),
    ("poly-ellipsoid", "brute"): ("2.76E-04", "3.31E-03", "5.36E-02", "3.31E-01"),
    ("sphere", "cells"): ("1.28E-04", "6.26E-04", "3.09E-03", "8.30E-03"),
    ("ellipsoid", "cells"): ("2.28E-04", "1.08E-03", "6.70E-03", "1.70E-02"),
    ("poly-ellipsoid", "cells"): ("3.07E-04", "1.59E-03", "9.16E-03", "2.49E-02"),
}
RESOLUTION = {
    ("sphere", "brute"): ("1.18E-04", "4.72E-04", "2.56E-03", "7.41E-03"),
    ("ellipsoid", "brute"): ("1.15E-02", "4.86E-02", "2.21E-01", "5.94E-01"),
    ("poly-ellipsoid", "brute"): ("5.81E-02", "2.74E-01", "1.23E+00", "3.21E+00"),
    ("sphere", "cells"): ("1.20E-04", "4.81E-04", "2.06E-03", "5.64E-03"),
    ("ellipsoid", "cells"): ("1.14E-02", "4.69E-02", "2.14E-01", "5.66E-01"),
    ("poly-ellipsoid", "cells"): ("5.79E-02", "2.66E-01", "1.22E+00", "3.16E+00"),
}
COMPUTATION = {
    ("sphere", "brute"): ("8.78E-04", "4.62E-03", "4.97E-02", "2.59E-01"),
    ("ellipsoid", "brute"): ("1.26E-02", "5.40E-02", "2.71E-01", "8.66E-01"),
    ("poly-ellipsoid", "brute"): ("6.15E-02", "2.89E-01", "1.33E+00", "3.66E+00"),
    ("sphere", "cells"): ("8.52E-04", "3.49E-03", "1.48E-02", "3.97E-02"),
    ("ellipsoid", "cells"): ("1.25E-02", "5.12E-02", "2.35E-01", "6.18E-01"),
    ("poly-ellipsoid", "cells"): ("6.14E-02", "2.79E-01", "1.28E+00", "3.31E+00"),
}
POLY_OVER_ELLIPSOID = {
    3: {"brute": ("1.6", "1.5", "1.5", "1.4"), "cells": ("1.3", "1.5", "1.4", "1.5")},
    4: {"brute": ("5.0", "5.6", "5.6", "5.4"), "cells": ("5.1", "5.7", "5.7", "5.6")},
    5: {"brute": ("4.9", "5.4", "4.9", "4.2"), "cells": ("4.9", "5.4", "5.5", "5.3")},
}

# Table 6: 1M ellipsoids, 16 cores a node; nodes -> wall s (brute, cells, ratio), speedup (brute, cells, ratio),
# efficiency (brute, cells, ratio), as printed; and its "average" row (the three ratios)
TABLE6_COLUMNS = ("wall_brute", "wall_cells", "wall_ratio", "speedup_brute", "speedup_cells", "speedup_ratio",
                  "efficiency_brute", "efficiency_cells", "efficiency_ratio")
TABLE6 = {
    1: ("128284.2", "85997.2", "1.49", "1.0", "1.0", "1.00", "1.0", "1.0", "1.00"),
    2: ("27783.8", "23770.4", "1.17", "4.6", "3.6", "1.28", "2.3", "1.8", "1.28"),
    4: ("6135.4", "4502.4", "1.36", "20.9", "19.1", "1.09", "5.2", "4.8", "1.09"),
    8: ("1597.1", "1048.0", "1.52", "80.3", "82.1", "0.98", "10.0", "10.3", "0.98"),
    16: ("477.2", "470.1", "1.02", "268.8", "182.9", "1.47", "16.8", "11.4", "1.47"),
    32: ("277.3", "259.3", "1.07", "462.6", "331.7", "1.39", "14.5", "10.4", "1.39"),
    64: ("134.3", "171.9", "0.78", "955.3", "500.3", "1.91", "14.9", "7.8", "1.91"),
    128: ("97.3", "125.4", "0.78", "1318.3", "686.0", "1.92", "10.3", "5.4", "1.92"),
    256: ("81.4", "101.3", "0.80", "1575.2", "848.6", "1.86", "6.2", "3.3", "1.86"),
    512: ("71.7", "87.6", "0.82", "1788.2", "982.2", "1.82", "3.5", "1.9", "1.82"),
    768: ("83.1", "95.3", "0.87", "1544.5", "902.0", "1.71", "2.0", "1.2", "1.71"),
    1024: ("71.6", "82.5", "0.87", "1792.9", "1042.5", "1.72", "1.8", "1.0", "1.72"),
}
TABLE6_AVERAGE = {"wall_ratio": "1.0", "speedup_ratio": "1.5", "efficiency_ratio": "1.5"}


def _tidy(data: dict, cgs, value: str):
    import pandas as pd

    rows = [{"shape": shape, "search": search, "cg": cg, value: float(v)}
            for (shape, search), vals in data.items() for cg, v in zip(cgs, vals)]
    return pd.DataFrame(rows)


def table(k: int):
    """The paper's Table k (1-6) as a tidy pandas DataFrame of floats (times in s per step, NSF as a fraction;
    Table 2 with its printed brute / cells `ratio`, Table 6 with its printed ratio columns)."""
    import pandas as pd

    if k == 1:
        t = _tidy(NSF_PERCENT, CG, "nsf")
        t["nsf"] /= 100.0
        return t
    if k == 2:
        t = _tidy(OVERALL, CG, "t_step")
        t["ratio"] = [float(OVERALL_RATIO[s][CG.index(c)]) for s, c in zip(t["shape"], t["cg"])]
        return t
    if k in (3, 4, 5):
        return _tidy({3: NEIGHBOR, 4: RESOLUTION, 5: COMPUTATION}[k], CG_345,
                     {3: "t_neighbor", 4: "t_resolution", 5: "t_step"}[k])
    if k == 6:
        return pd.DataFrame([{"nodes": n, "ranks": 16 * n, **{c: float(x) for c, x in zip(TABLE6_COLUMNS, v)}}
                             for n, v in TABLE6.items()])
    raise ValueError(f"table = {k}: allowed: 1, 2, 3, 4, 5, 6")


def printed_ratio(k: int, shape: str, cg: int, search: str | None = None) -> float | None:
    """A ratio as the paper prints it: Table 2's brute / cells (shape, cg), Tables 3-5's poly / ellipsoid
    (search, cg; shape "poly-ellipsoid"); None where the paper prints none (a ratio from its times is then
    derived, not printed)."""
    if k == 2 and shape in OVERALL_RATIO and cg in CG:
        return float(OVERALL_RATIO[shape][CG.index(cg)])
    if k in POLY_OVER_ELLIPSOID and shape == "poly-ellipsoid" and search and cg in CG_345:
        return float(POLY_OVER_ELLIPSOID[k][search][CG_345.index(cg)])
    return None


def printed_lines() -> list[str]:
    """Every table row these numbers make, as the paper's text prints it (tab-separated)."""
    lines = [f"{c}\t" + "\t".join(NSF_PERCENT[(s, m)][k] for s in ("ellipsoid", "poly-ellipsoid")
                                  for m in ("brute", "cells")) for k, c in enumerate(CG)]
    for k, c in enumerate(CG):
        lines.append(f"{c}\t" + "\t".join(x for s in ("ellipsoid", "poly-ellipsoid")
                                           for x in (OVERALL[(s, "brute")][k], OVERALL[(s, "cells")][k],
                                                     OVERALL_RATIO[s][k])))
    names = {"sphere": "sphere", "ellipsoid": "ellip", "poly-ellipsoid": "poly"}
    for number, data in ((3, NEIGHBOR), (4, RESOLUTION), (5, COMPUTATION)):
        for shape, name in names.items():
            lines.append(f"{name}\t" + "\t".join(data[(shape, "brute")] + data[(shape, "cells")]))
        lines.append("poly/ellip\t" + "\t".join(POLY_OVER_ELLIPSOID[number]["brute"]
                                                + POLY_OVER_ELLIPSOID[number]["cells"]))
    lines += [f"{n}\t" + "\t".join(v) for n, v in TABLE6.items()]
    lines.append("average\t\t\t" + "\t\t\t".join(TABLE6_AVERAGE[c] for c in ("wall_ratio", "speedup_ratio",
                                                                           "efficiency_ratio")))
    return lines


# The text on Figs. 11 (ellipsoids) and 12 (poly-ellipsoids), section 6: O(n^2) is "slower than O(n) using 1 node
# ... but faster using N nodes" up to 128 (150k) or 512 (1M) nodes; (shape, bodies) -> N as printed
CROSSOVER_NODES = {("ellipsoid", 150_000): "4", ("ellipsoid", 1_000_000): "64",
                   ("poly-ellipsoid", 150_000): "4", ("poly-ellipsoid", 1_000_000): "32"}
CROSSOVER_FIGURE = {"ellipsoid": "Figure 11(c, d)", "poly-ellipsoid": "Figure 12(c, d)"}

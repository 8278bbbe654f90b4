"""Accuracy of the support resolver and its variants on superquadrics against 50-digit references, beside
the ellipsoid rows of resolver_accuracy.py (its cost: resolver_cost.py --superquadric).

usage: python experiments/superquadric_accuracy.py [--seeds 4] [--out results/resolver_accuracy_superquadric.csv]
(needs the dev extra: mpmath; the reference: dembench/bench/superquadric_reference.py)

Poses: pairs of superquadrics of semi-axes 1:0.8:0.6 (a = 1 mm) at blockiness 2 2 (the ellipsoid), 3 3, 4 4
(the study beds' and the peer's blocky grain), 8 8 and the mixed 8 2 | 2.5 6; random orientations and a
random common normal, touching by construction, then pushed together along the normal by 1e-8 ... 1e-2 of
the smallest semi-axis: the reference depth is that push exactly, its normal the constructed one and its
R* the elliptical Hertz radius of the two implicit surfaces' curvatures (the reference's docstring).
Per pose and resolver: relative depth error, normal error (rad), normal-force error |(depth /
depth_ref)^1.5 (R* / R*_ref)^0.5 - 1| (Hertz), the R* error, and whether the contact was missed.
"""
from __future__ import annotations

import argparse
import math

import numpy as np

from dembench.bench.superquadric_reference import touching_pose
from dembench.io.meta import metadata
from dembench.io.store import append_rows
from dembench.paths import study_csv
from dembench.progress import Progress
from dembench.shapes import contact
from dembench.shapes.convex import RADIUS_LIMIT
from dembench.shapes.superquadric import CODE, bounding_radius

AXES = (1e-3, 0.8e-3, 0.6e-3)
FORMS = {"2 2": (2.0, 2.0), "3 3": (3.0, 3.0), "4 4": (4.0, 4.0), "8 8": (8.0, 8.0), "8 2": (8.0, 2.0),
         "2.5 6": (2.5, 6.0)}
PAIRS = [("2 2", "2 2"), ("3 3", "3 3"), ("4 4", "4 4"), ("8 8", "8 8"), ("8 2", "2.5 6")]
VARIANTS = ("support", "support-few")      # one call: support-cold is support (no last step to warm from)
OVERLAPS = (1e-8, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2)
COLUMNS = ["resolver", "pair", "seed", "overlap", "depth_ref", "depth", "depth_error", "normal_error",
           "force_error", "radius_error", "missed", "version", "git", "host", "cpu", "timestamp"]


def _row(label, pair, seed, rel, ref, got) -> dict:
    """One pose's errors against its reference (depth m, normal (3,), R* m: capped as the engine caps it)."""
    depth_ref, normal_ref, radius_ref = ref
    row = dict(resolver=label, pair=f"{pair[0]} | {pair[1]}", seed=seed, overlap=rel, depth_ref=depth_ref,
               missed=got is None)
    if got is None:
        row.update(depth=0.0, depth_error=1.0, normal_error=math.nan, force_error=1.0, radius_error=math.nan)
        return row
    ratio, rad = got.depth / depth_ref, got.radius / radius_ref
    row.update(depth=got.depth, depth_error=abs(ratio - 1.0),
               normal_error=math.acos(min(1.0, float(np.dot(got.normal, normal_ref)))),
               force_error=abs(ratio ** 1.5 * rad ** 0.5 - 1.0), radius_error=abs(rad - 1.0))
    return row


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=4)
    ap.add_argument("--out", default=str(study_csv("resolver_accuracy_superquadric")))
    a = ap.parse_args()
    rows = []
    with Progress(len(PAIRS) * a.seeds * len(OVERLAPS), "superquadric accuracy", unit="poses", announce=True) as bar:
        k = 0
        for pair in PAIRS:
            f1, f2 = FORMS[pair[0]], FORMS[pair[1]]
            r1, r2 = bounding_radius(*AXES, *f1), bounding_radius(*AXES, *f2)
            cap = RADIUS_LIMIT * r1 * r2 / (r1 + r2)
            for seed in range(100, 100 + a.seeds):
                for rel in OVERLAPS:
                    q1, q2, _, x2, depth, u, _, rstar = touching_pose(seed, AXES, f1, AXES, f2, rel * min(AXES))
                    for name in VARIANTS:
                        got = contact(CODE, AXES, q1, [0, 0, 0], CODE, AXES, q2, x2, method=name, form_a=f1,
                                      form_b=f2)
                        rows.append(_row(name, pair, seed, rel, (depth, u, min(rstar, cap)), got))
                    k += 1
                    bar.update(k)
            bar.note(f"{pair[0]} | {pair[1]}: done")
    meta = metadata()
    for r in rows:
        r.update(meta)
    append_rows(a.out, rows, COLUMNS)
    import pandas as pd

    df = pd.DataFrame(rows)
    summary = df.groupby(["resolver", "overlap"]).agg(worst_depth_error=("depth_error", "max"),
                                                       missed=("missed", "sum")).unstack("overlap")
    print(summary.to_string(float_format=lambda v: f"{v:.1e}"))


if __name__ == "__main__":
    main()

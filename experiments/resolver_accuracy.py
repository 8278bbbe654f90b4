"""Accuracy of every ellipsoid resolver and its weaker variants against 50-digit references, on the same
poses (the accuracy axis of the speed-accuracy chart; the cost axis is resolver_cost.py --variants).

usage: python experiments/resolver_accuracy.py [--seeds 4] [--out results/resolver_accuracy.csv]
(needs the dev extra: mpmath; the references: dembench/bench/reference_contact.py)

Poses: pairs of 1:0.8:0.6 ellipsoids, disks 1:1:0.1, needles 1:0.1:0.1 and needle-disk (major semi-axis
1 mm), and of poly-ellipsoids (the beds' a+, a-, b+, b-, c+, c- = 1.2, 0.96, 0.96, 0.72, 0.72, 0.6 mm,
with itself and with the tests' asymmetric POLY), random orientations, touching by construction along a
random normal, then moved together by 1e-8 ... 1e-2 of the pair's smallest semi-axis. Poly-ellipsoids
have only the support family (yan2010 is not implemented for them). Each resolver is compared with the
reference of its own definition
(yan2010 and its variants: the deepest points, Yan et al. 2010; support and its variants: the least
support-function overlap along the common normal). Per pose and resolver: relative depth error, normal
error (rad), normal-force error |(depth / depth_ref)^1.5 - 1| (Hertz at the same R*), and whether the
contact was missed.
"""
from __future__ import annotations

import argparse
import math

import numpy as np

from dembench.bench.reference_contact import (
    poly_support_reference,
    poly_touching_pose,
    support_reference,
    touching_pose,
    yan_reference,
)
from dembench.io.meta import metadata
from dembench.io.store import append_rows
from dembench.paths import study_csv
from dembench.progress import Progress
from dembench.shapes import contact

SHAPES = {"1:0.8:0.6": (1e-3, 0.8e-3, 0.6e-3), "disk 1:1:0.1": (1e-3, 1e-3, 0.1e-3),
          "needle 1:0.1:0.1": (1e-3, 0.1e-3, 0.1e-3)}
PAIRS = [("1:0.8:0.6", "1:0.8:0.6"), ("disk 1:1:0.1", "disk 1:1:0.1"), ("needle 1:0.1:0.1", "needle 1:0.1:0.1"),
         ("needle 1:0.1:0.1", "disk 1:1:0.1")]
POLY_SHAPES = {"poly bed": (1.2e-3, 0.96e-3, 0.96e-3, 0.72e-3, 0.72e-3, 0.6e-3),
               "poly asymmetric": (1.2e-3, 0.7e-3, 0.9e-3, 0.6e-3, 0.8e-3, 0.5e-3)}
POLY_PAIRS = [("poly bed", "poly bed"), ("poly bed", "poly asymmetric")]
POLY_VARIANTS = [("support", "support"), ("support-few", "support-few"), ("support-plain", "support-plain")]
OVERLAPS = (1e-8, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2)
# (label, resolver, paper_thresholds, reference definition)
VARIANTS = [("yan2010", "yan2010", False, "yan"), ("yan2010+paper-thresholds", "yan2010", True, "yan"),
            ("yan2010-f32", "yan2010-f32", False, "yan"), ("support", "support", False, "support"),
            ("support-few", "support-few", False, "support"), ("support-plain", "support-plain", False, "support")]
COLUMNS = ["resolver", "pair", "seed", "overlap", "depth_ref", "depth", "depth_error", "normal_error",
           "force_error", "missed", "version", "git", "host", "cpu", "timestamp"]


def _row(label, pair, seed, rel, depth_ref, normal_ref, got) -> dict:
    """One pose's errors against its reference (depth m, normal (3,)); a missed contact counts 1."""
    row = dict(resolver=label, pair=f"{pair[0]} | {pair[1]}", seed=seed, overlap=rel, depth_ref=depth_ref,
               missed=got is None)
    if got is None:
        row.update(depth=0.0, depth_error=1.0, normal_error=math.nan, force_error=1.0)
    else:
        ratio = got.depth / depth_ref
        row.update(depth=got.depth, depth_error=abs(ratio - 1.0),
                   normal_error=math.acos(min(1.0, float(np.dot(got.normal, normal_ref)))),
                   force_error=abs(ratio ** 1.5 - 1.0))
    return row


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=4)
    ap.add_argument("--out", default=str(study_csv("resolver_accuracy")))
    a = ap.parse_args()
    rows = []
    total = (len(PAIRS) + len(POLY_PAIRS)) * a.seeds * len(OVERLAPS)
    with Progress(total, "resolver accuracy", unit="poses", announce=True) as bar:
        k = 0
        for pair in PAIRS:
            ax1, ax2 = SHAPES[pair[0]], SHAPES[pair[1]]
            smallest = min(min(ax1), min(ax2))
            for seed in range(100, 100 + a.seeds):
                q1, q2, w, t0, u0 = touching_pose(seed, ax1, ax2)
                for rel in OVERLAPS:
                    x2 = (t0 - rel * smallest / float(np.dot(u0, w))) * w
                    refs = {"support": support_reference(ax1, q1, [0, 0, 0], ax2, q2, x2, hint=u0),
                            "yan": yan_reference(ax1, q1, [0, 0, 0], ax2, q2, x2)}
                    for label, method, paper, definition in VARIANTS:
                        got = contact(1, ax1, q1, [0, 0, 0], 1, ax2, q2, x2, method=method, paper_thresholds=paper)
                        rows.append(_row(label, pair, seed, rel, float(refs[definition][0]), refs[definition][1], got))
                    k += 1
                    bar.update(k)
            bar.note(f"{pair[0]} | {pair[1]}: done")
        for pair in POLY_PAIRS:
            ax1, ax2 = POLY_SHAPES[pair[0]], POLY_SHAPES[pair[1]]
            smallest = min(min(ax1), min(ax2))
            for seed in range(100, 100 + a.seeds):
                q1, q2, w, t0, u0 = poly_touching_pose(seed, ax1, ax2)
                for rel in OVERLAPS:
                    x2 = (t0 - rel * smallest / float(np.dot(u0, w))) * w
                    ref = poly_support_reference(ax1, q1, [0, 0, 0], ax2, q2, x2, hint=u0)
                    for label, method in POLY_VARIANTS:
                        got = contact(2, ax1, q1, [0, 0, 0], 2, ax2, q2, x2, method=method)
                        rows.append(_row(label, pair, seed, rel, float(ref[0]), ref[1], got))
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

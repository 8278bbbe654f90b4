"""Contact resolution cost per candidate pair: spheres, and every ellipsoid resolver, on settled beds.

usage: python experiments/resolver_cost.py [--cg 500,2000] [--poly] [--variants] [--run K] [--out results/resolver_cost.csv]
       python experiments/resolver_cost.py --superquadric [--cg 500] [--out results/resolver_cost_superquadric.csv]
For each bed size: the sphere bed and the ellipsoid bed of that size (shipped or cached settled beds),
candidate pairs from `cells`; each resolver is timed on the bed's pairs as the engine runs it (the bodies'
frames, then the pairs), process CPU time, min over 7 repeats. `support` is timed in steady state (warm-started from the same pairs' previous
normals, as in a run) and cold (no previous contacts). --poly adds the poly-ellipsoid bed of each size, with
support and yan2010 (the paper code's octant pairs; octant_pairs: how many it solves per candidate pair).
--superquadric instead: the superquadric study bed (blockiness 4 4, shapes/superquadric.py) with support
warm, cold and support-few, beside the ellipsoid bed's support warm and cold measured in the same run.
"""
from __future__ import annotations

import argparse
import time
from dataclasses import replace

from dembench.bench.beds import settled_bed
from dembench.io.meta import metadata
from dembench.io.store import append_rows
from dembench.paths import study_csv
from dembench.progress import Progress
from dembench.search import STRATEGIES
from dembench.shapes import RESOLVERS, ContactModel
from dembench.shapes.ellipsoid import make_workspace
from dembench.shapes.octant_pairs import poly_octant_pair

COLUMNS = ["shape", "cg", "resolver", "start", "pairs", "contacts", "us_per_pair", "octant_pairs", "repeats", "run",
           "version", "git", "host", "cpu", "timestamp"]


def _best(fn, repeats=7):
    fn()
    best = float("inf")
    for _ in range(repeats):
        t = time.process_time()
        fn()
        best = min(best, time.process_time() - t)
    return best


def _timed(bodies, pairs, name: str, warm: bool, paper: bool = False, repeats: int = 7):
    """(seconds per call, contacts): resolving `pairs` of `bodies` as the engine does (ContactModel: the
    bodies' frames, then the pairs), warm-started from the same pairs' last normals (warm) or not; the min
    over `repeats` calls."""
    resolver = RESOLVERS[name] if warm else replace(RESOLVERS[name], warm=False)
    model = ContactModel(set(bodies.kind.tolist()), resolver, paper_thresholds=paper, capacity=len(pairs) + 1)
    return _best(lambda: model.resolve(bodies, pairs), repeats), model.resolve(bodies, pairs).count


def _poly_rows(n, variants):
    """On the settled poly-ellipsoid bed of size n: support, warm-started (steady state), and yan2010 (the
    paper code's octant pairs; no warm start to have); with `variants` also support-few and support-plain
    (warm) and support-cold."""
    _, pp, _ = settled_bed("poly-ellipsoid", n, 1)
    pairs = STRATEGIES["cells"]().pairs(pp.x, pp.r_bound)
    names = ["support", "yan2010"] + (["support-few", "support-plain", "support-cold"] if variants else [])
    rows = []
    for name in names:
        cold = name in ("support-cold", "yan2010")
        repeats = 3 if name == "yan2010" else 7
        t, contacts = _timed(pp, pairs, name, warm=not cold, repeats=repeats)
        rows.append(dict(shape="poly-ellipsoid", cg=n, resolver=name, start="cold" if cold else "warm",
                         pairs=len(pairs), contacts=contacts, us_per_pair=t / len(pairs) * 1e6, repeats=repeats,
                         octant_pairs=_octant_pairs_solved(pp, pairs) if name == "yan2010" else None))
    return rows


def _octant_pairs_solved(bodies, pairs) -> float:
    """Mean number of octant pairs yan2010 solves (two sextics each) per candidate pair of `bodies`."""
    model = ContactModel(set(bodies.kind.tolist()), RESOLVERS["yan2010"], capacity=len(pairs) + 1)
    model.resolve(bodies, pairs)                          # the bodies' octant frames
    M, o, ws = model.frames.M, model.frames.o, make_workspace()
    solved = [poly_octant_pair(o[i], M[i], bodies.axes[i], o[j], M[j], bodies.axes[j],
                               max(bodies.r_bound[i], bodies.r_bound[j]), ws, False)[10] for i, j in pairs]
    return float(sum(solved)) / len(pairs)


def _superquadric_rows(n):
    """The superquadric bed of size n (support warm and cold, support-few) and the ellipsoid bed's support
    warm and cold beside it, timed one after the other in this process."""
    rows = []
    for shape, names in (("ellipsoid", (("support", True), ("support", False))),
                         ("superquadric", (("support", True), ("support", False), ("support-few", True)))):
        _, bed, _ = settled_bed(shape, n, 1)
        pairs = STRATEGIES["cells"]().pairs(bed.x, bed.r_bound)
        for name, warm in names:
            t, c = _timed(bed, pairs, name, warm, repeats=7)
            rows.append(dict(shape=shape, cg=n, resolver=name, start="warm" if warm else "cold", pairs=len(pairs),
                             contacts=c, us_per_pair=t / len(pairs) * 1e6, repeats=7))
    return rows


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cg", default="500,2000")
    ap.add_argument("--out", default=str(study_csv("resolver_cost")))
    ap.add_argument("--poly", action="store_true", help="also the poly-ellipsoid bed (support and yan2010)")
    ap.add_argument("--variants", action="store_true", help="also the weaker variants (resolver_accuracy.py)")
    ap.add_argument("--superquadric", action="store_true", help="the superquadric bed beside the ellipsoid's")
    ap.add_argument("--run", type=int, default=1, help="a label for this run, recorded in its rows (repeated runs "
                    "into one CSV show the run-to-run spread)")
    a = ap.parse_args()
    sizes, ratios = [int(v) for v in a.cg.split(",")], []
    if a.superquadric:
        for n in sizes:
            rows = _superquadric_rows(n)
            for r in rows:
                r.update(run=a.run, **metadata())
                print(f"cg {n} {r['shape']} {r['resolver']} ({r['start']}): {r['us_per_pair']:.4f} us per candidate "
                      f"pair, {r['contacts']} contacts of {r['pairs']} pairs")
            append_rows(a.out, rows, COLUMNS)
            print(f"cg {n}: superquadric/ellipsoid (support, warm) {rows[2]['us_per_pair'] / rows[0]['us_per_pair']:.2f}x")
        return
    with Progress(len(sizes), "resolver cost", unit="bed sizes", announce=True) as bar:
        for k, n in enumerate(sizes, 1):
            rows = []
            _, sp, _ = settled_bed("sphere", n, 1)
            pairs = STRATEGIES["cells"]().pairs(sp.x, sp.r_bound)
            t, c = _timed(sp, pairs, "analytic", warm=False)
            rows.append(dict(shape="sphere", cg=n, resolver="analytic", start="-", pairs=len(pairs), contacts=c,
                             us_per_pair=t / len(pairs) * 1e6, repeats=7))
            _, ep, _ = settled_bed("ellipsoid", n, 1)
            pairs = STRATEGIES["cells"]().pairs(ep.x, ep.r_bound)
            for name, warm in (("yan2010", False), ("support", True), ("support", False)):
                repeats = 7 if name != "yan2010" else 3
                t, c = _timed(ep, pairs, name, warm, repeats=repeats)
                rows.append(dict(shape="ellipsoid", cg=n, resolver=name, start="warm" if warm else "cold",
                                 pairs=len(pairs), contacts=c, us_per_pair=t / len(pairs) * 1e6, repeats=repeats))
            if a.variants:          # the weaker variants of resolver_accuracy.py, labelled as there
                for label, name, warm, paper in (("yan2010-f32", "yan2010-f32", False, False),
                                                 ("yan2010+paper-thresholds", "yan2010", False, True),
                                                 ("support-few", "support-few", True, False),
                                                 ("support-plain", "support-plain", True, False)):
                    repeats = 3 if name.startswith("yan") else 7
                    t, c = _timed(ep, pairs, name, warm, paper, repeats=repeats)
                    rows.append(dict(shape="ellipsoid", cg=n, resolver=label, start="warm" if warm else "cold",
                                     pairs=len(pairs), contacts=c, us_per_pair=t / len(pairs) * 1e6, repeats=repeats))
            if a.poly:
                poly_rows = _poly_rows(n, a.variants)
                rows.extend(poly_rows)
            for r in rows:
                r.update(run=a.run, **metadata())
                bar.note(f"cg {n} {r['shape']} {r['resolver']} ({r['start']}): {r['us_per_pair']:.4f} us per "
                         f"candidate pair, {r['contacts']} contacts of {r['pairs']} pairs")
            append_rows(a.out, rows, COLUMNS)
            sph = rows[0]["us_per_pair"]
            yan, warm, cold = (r["us_per_pair"] for r in rows[1:4])
            if a.poly:
                poly = poly_rows[0]["us_per_pair"]
                ratios.append(f"cg {n}: poly-ellipsoid/ellipsoid (support, warm) {poly / warm:.2f}x, "
                              f"poly/sphere {poly / sph:.0f}x")
            ratios.append(f"cg {n}: ellipsoid/sphere yan2010 {yan / sph:.0f}x, support {warm / sph:.0f}x; "
                          f"support speed-up over yan2010 {yan / warm:.1f}x warm, {yan / cold:.1f}x cold")
            bar.update(k)
    for line in ratios:
        print(line)


if __name__ == "__main__":
    main()

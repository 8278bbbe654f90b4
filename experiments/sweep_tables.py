"""Markdown tables of a serial sweep beside the paper's rows for the same shape (Tables 1-5).

usage: python experiments/sweep_tables.py results/sphere_sweep.csv > results/sphere_sweep.md
       python experiments/sweep_tables.py results/ellipsoid_sweep.csv > results/ellipsoid_sweep.md
"""
from __future__ import annotations

import sys

import pandas as pd

from dembench import paper


def _paper(k: int, shape: str, value: str) -> pd.DataFrame:
    t = paper.table(k)
    t = t[t["shape"] == shape]
    return t.pivot(index="cg", columns="search", values=value) if len(t) else pd.DataFrame()


def _fmt(v, spec):
    return "–" if v is None or v != v else format(v, spec)


def main(path: str):
    rows = pd.read_csv(path)
    shape = rows["shape"].iloc[0]
    med = rows.groupby(["cg", "search"]).median(numeric_only=True).reset_index()
    spread = rows.groupby(["cg", "search"]).t_step.agg(lambda s: (s.max() - s.min()) / s.median()).reset_index()
    host = ", ".join(sorted(set(rows.host + " / " + rows.cpu)))
    version = ", ".join(sorted(set(rows.version.astype(str) + " @ " + rows.git.astype(str))))
    resolver = ", ".join(sorted(set(rows.resolver)))
    reps = int(rows.groupby(["cg", "search"]).size().min())
    print(f"{shape}, resolver {resolver}. Measured on {host}; dembench {version}; median of {reps} repeats "
          f"(spread: (max - min) / median of the whole step) of the timed steps shown, after warm-up, on the "
          f"settled bed of each size. Times in microseconds per step.\n")
    print("| CG | search | steps | neighbor | resolution | force | integrate | whole step | spread | NSF | pairs/particle | contacts/particle |")
    print("|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for (_, r), (_, s) in zip(med.iterrows(), spread.iterrows()):
        print(f"| {r.cg:.0f} | {r.search} | {r.steps:.0f} | {r.t_neighbor * 1e6:.1f} | {r.t_resolution * 1e6:.1f} | "
              f"{r.t_force * 1e6:.1f} | {r.t_integrate * 1e6:.1f} | {r.t_step * 1e6:.1f} | {s.t_step:.0%} | "
              f"{r.nsf:.4f} | {r.pairs / r.cg:.2f} | {r.contacts / r.cg:.2f} |")
    piv = med.pivot(index="cg", columns="search")
    nsf = _paper(1, shape, "nsf")
    t2 = _paper(2, shape, "t_step")
    t3 = _paper(3, shape, "t_neighbor")
    t5 = _paper(5, shape, "t_step")
    print("\nbeside the paper (NSF in %; ratios brute / cells, > 1: link cells faster):\n")
    print("| CG | NSF brute | paper | NSF cells | paper | neighbor ratio | paper T3 | whole-step ratio | paper T2/T5 |")
    print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for cg in piv.index:
        def p(tab, col):
            return tab[col][cg] if len(tab) and cg in tab.index else None
        overall = t2 if len(t2) else t5
        pr3 = p(t3, "brute") / p(t3, "cells") if p(t3, "brute") else None
        pr2 = p(overall, "brute") / p(overall, "cells") if p(overall, "brute") else None
        print(f"| {cg} | {piv.nsf.brute[cg] * 100:.2f} | {_fmt(p(nsf, 'brute') * 100 if p(nsf, 'brute') else None, '.1f')} | "
              f"{piv.nsf.cells[cg] * 100:.2f} | {_fmt(p(nsf, 'cells') * 100 if p(nsf, 'cells') else None, '.1f')} | "
              f"{piv.t_neighbor.brute[cg] / piv.t_neighbor.cells[cg]:.2f} | {_fmt(pr3, '.2f')} | "
              f"{piv.t_step.brute[cg] / piv.t_step.cells[cg]:.3f} | {_fmt(pr2, '.3f')} |")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "results/sphere_sweep.csv")

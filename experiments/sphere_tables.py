"""Markdown tables of a serial sphere sweep beside the paper's sphere rows (Tables 3 and 5).

usage: python experiments/sphere_tables.py results/sphere_sweep.csv > results/sphere_sweep.md
"""
from __future__ import annotations

import sys

import pandas as pd

from dembench import paper


def main(path: str):
    rows = pd.read_csv(path)
    med = rows.groupby(["cg", "search"]).median(numeric_only=True).reset_index()
    spread = rows.groupby(["cg", "search"]).t_step.agg(lambda s: (s.max() - s.min()) / s.median()).reset_index()
    host = ", ".join(sorted(set(rows.host + " / " + rows.cpu)))
    version = ", ".join(sorted(set(rows.version.astype(str) + " @ " + rows.git.astype(str))))
    reps = int(rows.groupby(["cg", "search"]).size().min())
    print(f"Measured on {host}; dembench {version}; median of {reps} repeats (spread: (max - min) / median "
          f"of the whole step) of the timed steps shown, after warm-up, on the settled bed of each size. "
          f"Times in microseconds per step.\n")
    print("| CG | search | steps | neighbor | resolution | force | integrate | whole step | spread | NSF | pairs/particle | contacts/particle |")
    print("|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for (_, r), (_, s) in zip(med.iterrows(), spread.iterrows()):
        print(f"| {r.cg:.0f} | {r.search} | {r.steps:.0f} | {r.t_neighbor * 1e6:.1f} | {r.t_resolution * 1e6:.1f} | "
              f"{r.t_force * 1e6:.1f} | {r.t_integrate * 1e6:.1f} | {r.t_step * 1e6:.1f} | {s.t_step:.0%} | "
              f"{r.nsf:.3f} | {r.pairs / r.cg:.2f} | {r.contacts / r.cg:.2f} |")
    piv = med.pivot(index="cg", columns="search")
    t3 = paper.table(3).query("shape == 'sphere'").pivot(index="cg", columns="search", values="t_neighbor")
    t5 = paper.table(5).query("shape == 'sphere'").pivot(index="cg", columns="search", values="t_step")
    print("\nbrute / cells time ratios (> 1: link cells faster), measured here beside the paper's sphere rows:\n")
    print("| CG | neighbor estimate, here | paper Table 3 | whole step, here | paper Table 5 |")
    print("|---:|---:|---:|---:|---:|")
    for cg in piv.index:
        nb = piv.t_neighbor.brute[cg] / piv.t_neighbor.cells[cg]
        st = piv.t_step.brute[cg] / piv.t_step.cells[cg]
        p3 = t3.brute[cg] / t3.cells[cg] if cg in t3.index else float("nan")
        p5 = t5.brute[cg] / t5.cells[cg] if cg in t5.index else float("nan")
        fmt = lambda v: "–" if v != v else f"{v:.2f}"
        print(f"| {cg} | {nb:.2f} | {fmt(p3)} | {st:.2f} | {fmt(p5)} |")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "results/sphere_sweep.csv")

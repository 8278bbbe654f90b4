"""The peer benchmarks' words: LIGGGHTS on the sphere and ellipsoid scenes, the neighbor searches against
scipy, freud and vesin."""
from __future__ import annotations

import numpy as np
import pandas as pd

from .csv_text import Csv
from .formats import sig

# µs per particle-step (min / median) of LIGGGHTS-PUBLIC with superquadrics on the peer ellipsoid scene, by
# (N, dt): figures quoted from ../shared/peers/liggghts/README.md, measured for this project on this machine
# type (the Debian build here has no superquadrics, so no CSV of ours can hold them)
LIGGGHTS_SUPERQUADRIC = {(1000, 6e-6): (0.624, 0.767), (1000, 1e-5): (0.680, 0.770),
                         (8000, 6e-6): (0.626, 0.684), (8000, 1e-5): (0.730, 0.810)}


class PeerLiggghts(Csv):
    """peer_liggghts.csv: µs per particle-step (us_per_pstep, and each phase's t_*) of LIGGGHTS and of
    dembench's verlet and cells on the peer sphere scene, by N, over alternating repeats."""

    CODES = {"LIGGGHTS": "LIGGGHTS LIGGGHTS-PUBLIC 3.8.0", "verlet": "dembench verlet", "cells": "dembench cells"}

    def us(self, code: str, N: int, col: str = "us_per_pstep", stat: str = "median") -> float:
        """The median (or min) over repeats of `col` (µs per particle-step) of one code at N."""
        v = self.where(code=self.CODES[code], N=N)[col]
        return float(v.min() if stat == "min" else v.median())

    def table(self) -> str:
        """The peer table as Markdown: µs per particle-step min / median, contacts per particle, builds."""
        lines = ["| N | code | µs per particle-step, min / median | contacts per particle (2C/N) | neighbor builds |",
                 "|---:|---|---:|---:|---:|"]
        labels = {"LIGGGHTS": self.CODES["LIGGGHTS"].removeprefix("LIGGGHTS "), "verlet": "dembench `verlet`",
                  "cells": "dembench `cells`"}
        for N in sorted(self.rows["N"].unique()):
            for code, label in labels.items():
                r = self.where(code=self.CODES[code], N=N)
                med = f"{self.us(code, N):.4f}"
                lines.append(f"| {N:,} | {label} | {self.us(code, N, stat='min'):.4f} / {med}"
                             + f" | {r['contacts_per_particle'].median():.3f} | {int(r['neighbor_builds'].median()):,} |")
        return "\n".join(lines)


class SearchBench(Csv):
    """search_bench.csv: one neighbor-search call per row by input (bed, cloud), n and method; ns per
    particle, seconds per call, peak resident growth (MB)."""

    def value(self, n: int, method: str, input: str = "bed", col: str = "ns_per_particle") -> float:
        """`col` (default ns per particle) of one method at n on one input (the median where several rows
        match)."""
        return float(self.one(col, input=input, n=n, method=method))

    def ratios(self, a: str, b: str, n_min: int = 0, inputs=("bed", "cloud")) -> list[float]:
        """Method a's ns per particle over b's at every n >= n_min of the inputs where both ran."""
        out = []
        for i in inputs:
            t = self.where(input=i).pivot_table(index="n", columns="method", values="ns_per_particle")
            t = t[t.index >= n_min][[a, b]].dropna()
            out += list(t[a] / t[b])
        return out

    def values(self, method: str, col: str = "ns_per_particle", n_min: int = 0, n_max: float = np.inf,
               inputs=("bed", "cloud")) -> list[float]:
        """Every row's `col` of one method at n_min <= n <= n_max on the inputs."""
        r = self.where(method=method)
        r = r[r["input"].isin(inputs) & (r["n"] >= n_min) & (r["n"] <= n_max)]
        return list(r[col])

    def over(self, n: int, a: str, b: str, input: str = "bed") -> float:
        """Method a's ns per particle over b's at one n."""
        return self.value(n, a, input) / self.value(n, b, input)

    def pairs_per_particle(self, n_min: int = 0, input: str = "bed") -> list[float]:
        """Candidate pairs per particle of the inputs from n_min up."""
        r = self.where(input=input, method="cells")
        r = r[r["n"] >= n_min]
        return list(r["pairs"] / r["n"])

    def peak(self, method: str, n: int = 1_000_000) -> str:
        """Peak resident growth of one call at n, 'bed / cloud' in MB."""
        return " / ".join(f"{self.value(n, method, i, 'peak_mb'):.0f}" for i in ("bed", "cloud"))

    def auto_worst(self) -> dict:
        """auto's worst point against the best of brute, cells and tree: ratio, input, n, auto and best ns."""
        worst = None
        for i in ("bed", "cloud"):
            t = self.where(input=i).pivot_table(index="n", columns="method", values="ns_per_particle")
            best = t[["brute", "cells", "tree"]].min(axis=1)
            r = t["auto"] / best
            n = r.idxmax()
            if worst is None or r[n] > worst["ratio"]:
                worst = dict(ratio=float(r[n]), input=i, n=int(n), auto=float(t.loc[n, "auto"]), best=float(best[n]))
        return worst

    def table(self, ns, methods, input: str = "bed") -> str:
        """ns per particle per call as Markdown, one row per n (no cell marked: one process's min of 5 repeats
        carries no interval, so no cell is called the fastest)."""
        t = self.where(input=input).pivot_table(index="n", columns="method", values="ns_per_particle")
        lines = []
        for n in ns:
            r = t.loc[n]
            cells = []
            for m in methods:
                v = r.get(m, np.nan)
                cells.append("–" if v != v else f"{v:,.0f}")
            lines.append(f"| {n:,} | " + " | ".join(cells) + " |")
        return "\n".join(lines)


class PeerEllipsoid(Csv):
    """peer_ellipsoid.csv: dembench on the peer ellipsoid scene by resolver, N and dt; µs per
    particle-step (us_per_pstep and each phase's t_*), medians over repeats."""

    def us(self, resolver: str, N: int, dt: float, col: str = "us_per_pstep") -> float:
        """The median `col` (µs per particle-step) of one resolver at N and dt (s)."""
        r = self.where(resolver=resolver, N=N)
        return float(r[np.isclose(r["dt"], dt)][col].median())

    def faster(self) -> list[float]:
        """LIGGGHTS' median over dembench support's per point."""
        return [med / self.us("support", N, dt) for (N, dt), (_, med) in LIGGGHTS_SUPERQUADRIC.items()]

    def table(self) -> str:
        """dembench's support and yan2010 beside LIGGGHTS' superquadrics (LIGGGHTS_SUPERQUADRIC) per N and dt,
        µs per particle-step, as Markdown."""
        lines = ["| N | Δt | dembench `support` µs/particle-step (median) | dembench `yan2010` | "
                 "LIGGGHTS superquadric (min / median) |", "|---:|---:|---:|---:|---:|"]
        for (N, dt), (lo, med) in LIGGGHTS_SUPERQUADRIC.items():
            lines.append(f"| {N:,} | {dt:g} | {self.us('support', N, dt):.3f} | {sig(self.us('yan2010', N, dt))} | "
                         f"{lo:.3f} / {med:.3f} |")
        return "\n".join(lines).replace("e-06", "e-6").replace("e-05", "e-5")


class PeerBlocky(Csv):
    """peer_blocky.csv: dembench and LIGGGHTS with superquadrics on the blocky peer scene, interleaved in one
    run; µs per particle-step and contacts per particle, per code and repeat."""

    def _code(self, code: str) -> pd.DataFrame:
        return self.rows[self.rows["code"].astype(str).str.startswith(code)]

    def us(self, code: str, col: str = "us_per_pstep") -> float:
        """The median `col` (µs per particle-step, a phase's t_*, candidate pairs per particle) of the code
        whose label starts with `code`."""
        return float(self._code(code)[col].median())

    def spread(self, code: str) -> tuple[float, float]:
        """(min, max) µs per particle-step over the code's repeats."""
        r = self._code(code)["us_per_pstep"]
        return float(r.min()), float(r.max())

    def contacts(self, code: str) -> float:
        """The code's contacts per particle at the end of its run (the median over repeats)."""
        return float(self._code(code)["contacts_per_particle"].median())

    def label(self, code: str) -> str:
        """The code's full label (LIGGGHTS' names its version)."""
        return str(self._code(code)["code"].iloc[0])

"""compute(CG): the measured time per step of one rank holding CG particles, for each (shape, search,
resolver), interpolated in log-log between the measured CGs (the cache effect is in the measurements,
not assumed) and extrapolated along the last measured segment's power law beyond them."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd


@dataclass(frozen=True)
class ComputeTable:
    points: dict          # (shape, search, resolver) -> (cg (k,), seconds per step (k,)), cg ascending

    @classmethod
    def from_rows(cls, rows: pd.DataFrame) -> "ComputeTable":
        """From measured one-rank rows (columns shape, search, resolver, cg, t_step; status ok): the median
        time per step at each CG."""
        d = rows[(rows.get("ranks", 1) == 1) & (rows.get("status", "ok") == "ok")]
        med = d.groupby(["shape", "search", "resolver", "cg"])["t_step"].median().reset_index()
        points = {}
        for key, g in med.groupby(["shape", "search", "resolver"]):
            g = g.sort_values("cg")
            points[tuple(key)] = (g["cg"].to_numpy(float), g["t_step"].to_numpy(float))
        return cls(points)

    def exponent(self, key, cg: float) -> float:
        """The local power d log t / d log CG at cg (the segment it falls in, or the nearest one)."""
        c, t = self.points[key]
        if len(c) < 2:
            return 1.0
        k = int(np.clip(np.searchsorted(c, cg) - 1, 0, len(c) - 2))
        return math.log(t[k + 1] / t[k]) / math.log(c[k + 1] / c[k])

    def __call__(self, key, cg: float) -> float:
        """Seconds per step at `cg` particles per rank."""
        if key not in self.points:
            raise KeyError(f"no measured compute for {key}: measured {sorted(self.points)}")
        c, t = self.points[key]
        if len(c) == 1:
            return float(t[0] * cg / c[0])
        k = int(np.clip(np.searchsorted(c, cg) - 1, 0, len(c) - 2))
        slope = math.log(t[k + 1] / t[k]) / math.log(c[k + 1] / c[k])
        return float(t[k] * (cg / c[k]) ** slope)

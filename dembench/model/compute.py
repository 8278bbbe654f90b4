"""compute(CG): the measured time per step of one rank holding CG particles, for each (shape, search,
resolver) and each phase (neighbor, resolution, force, integrate, and `other`: the step's driver, the
rest of t_step), interpolated in log-log between the measured CGs (the cache effect is in the
measurements, not assumed) and extrapolated along the last measured segment's power law beyond them.

`rank_step` charges a rank with halo rows as the engine works: the search tests its own rows against own
and halo rows (brute: own^2 / 2 + own x halo pair tests, the serial cost of sqrt(own^2 + 2 own halo)
particles; cells: own + halo particles), resolution and forces the contacts of its own rows (own + halo / 2:
an own-halo contact is resolved on both ranks, each keeping half), the motion update its own rows."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..io.store import measured_rows, ok_rows

PHASES = ("neighbor", "resolution", "force", "integrate", "other")


@dataclass(frozen=True)
class ComputeTable:
    """Measured seconds per step of one rank against CG per (shape, search, resolver[, phase]), interpolated
    in log-log (module docstring)."""
    points: dict          # (shape, search, resolver[, phase]) -> (cg (k,), seconds per step (k,)), cg ascending

    @classmethod
    def from_rows(cls, rows: pd.DataFrame) -> "ComputeTable":
        """From measured one-rank rows (columns shape, search, resolver, cg, t_step and, when present, the
        phases t_neighbor ... t_integrate; status ok): medians at each CG, for the step and each phase."""
        d = ok_rows(measured_rows(rows[rows.get("ranks", 1) == 1])).copy()
        phases = all(f"t_{p}" in d.columns for p in PHASES[:-1])
        if phases:
            d["t_other"] = d["t_step"] - sum(d[f"t_{p}"] for p in PHASES[:-1])
        cols = ["t_step"] + ([f"t_{p}" for p in PHASES] if phases else [])
        med = d.groupby(["shape", "search", "resolver", "cg"])[cols].median().reset_index()
        points = {}
        for key, g in med.groupby(["shape", "search", "resolver"]):
            g = g.sort_values("cg")
            points[tuple(key)] = (g["cg"].to_numpy(float), g["t_step"].to_numpy(float))
            for p in PHASES if phases else ():
                points[tuple(key) + (p,)] = (g["cg"].to_numpy(float), np.maximum(g[f"t_{p}"].to_numpy(float), 1e-12))
        return cls(points)

    def rank_step(self, key, own: float, halo: float) -> float:
        """Seconds per step of a rank with `own` rows and `halo` halo copies (module docstring); the
        whole-step curve at own + halo where the phases were not measured."""
        if key + ("neighbor",) not in self.points:
            return self(key, own + halo)
        brute = key[1] == "brute"
        searched = math.sqrt(own * own + 2.0 * own * halo) if brute else own + halo
        return (self(key + ("neighbor",), searched) + self(key + ("resolution",), own + 0.5 * halo)
                + self(key + ("force",), own + 0.5 * halo) + self(key + ("integrate",), own)
                + self(key + ("other",), own))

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

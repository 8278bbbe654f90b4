"""T(n, p): a rank's time per step = compute(CG + halo rows) + halo refresh + the step's reduction.

compute (compute.py) is the measured one-rank time, phase by phase, at what the rank searches and
resolves: its own CG = n / p rows and the halo copies (halo.py: rows within one border width of its
block's neighboured faces, from the box's geometry); communication (comm.py) from the measured constants. The step's time is
the slowest rank's: even balanced ranks differ from step to step (contacts, caches, the OS), so a rank
also waits for the expected maximum of p ranks' compute, jitter sigma x E[max of p standard normals],
with sigma measured from the 2-rank runs' reduction waits (measured_jitter)."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..io.store import measured_rows, ok_rows
from .comm import CommModel
from .compute import ComputeTable
from .halo import halo_rows, messages_per_step


@dataclass(frozen=True)
class Prediction:
    """The model's step of a P-rank run at `cg` particles and `halo` halo rows per rank: compute, halo
    refresh, reduction and the wait for the slowest rank, s per step."""
    cg: float          # particles per rank
    halo: float        # halo rows per rank
    compute: float     # s per step
    halo_time: float   # s per step
    reduction: float   # s per step
    wait: float = 0.0  # s per step: the expected wait for the slowest of the ranks (jitter)

    @property
    def t_step(self) -> float:
        """Seconds per step: compute, the wait, the halo refresh and the reduction."""
        return self.compute + self.wait + self.halo_time + self.reduction

    @property
    def comm(self) -> float:
        """What the engine's communication timers hold: transfers and the wait for the slowest rank."""
        return self.halo_time + self.reduction + self.wait


def expected_max(ranks: int) -> float:
    """E[max] of `ranks` independent standard normals (Blom's approximation; exact 0.564 at 2)."""
    from statistics import NormalDist

    return 0.0 if ranks <= 1 else NormalDist().inv_cdf((ranks - 0.375) / (ranks + 0.25))


def measured_jitter(rows, allreduce: float) -> float:
    """The ranks' relative compute jitter sigma from measured multi-rank rows (columns ranks, t_step,
    t_comm, t_reduction): a rank waits E[max] - its own ~ expected_max(p) sigma x compute in the step's
    reduction, so sigma = (t_reduction - allreduce) / (expected_max(p) x compute); the median over points."""
    import pandas as pd

    d = ok_rows(measured_rows(rows[rows["ranks"] > 1]))
    d = d.groupby(["experiment", "shape", "search", "resolver", "n", "ranks"])[
        ["t_step", "t_comm", "t_reduction"]].median().reset_index()
    if d.empty:
        return 0.0
    compute = d["t_step"] - d["t_comm"]
    sigma = (d["t_reduction"] - allreduce).clip(lower=0.0) / (compute * d["ranks"].map(expected_max))
    return float(pd.Series(sigma).median())


def best_dims(ranks: int, sides, width: float):
    """The block grid (3,) per axis of the box with sides (3,) m that gives `ranks` ranks the least halo,
    among those whose blocks are no thinner than the border `width` m (the engine's one-hop halo; a user
    passes it as the run's grid); None when every grid is too thin."""
    from .halo import halo_volume

    best, best_v = None, math.inf
    for a in range(1, ranks + 1):
        if ranks % a:
            continue
        for b in range(1, ranks // a + 1):
            if (ranks // a) % b:
                continue
            dims = (a, b, ranks // (a * b))
            if any(d > 1 and side / d < width for side, d in zip(sides, dims)):
                continue
            v = halo_volume(sides, dims, width)
            if v < best_v:
                best, best_v = dims, v
    return best


def predict(compute: ComputeTable, comm: CommModel, key, n: int, ranks: int, sides, width: float,
            dims=None, jitter: float = 0.0) -> Prediction:
    """The step of n particles in a box with sides (3,) m on `ranks` ranks in the block grid `dims` (per
    axis; default: best_dims), halo border `width` m; jitter: the ranks' relative compute spread sigma."""
    grid = list(dims) if dims is not None else best_dims(ranks, sides, width)
    if grid is None:
        raise ValueError(f"ranks = {ranks}: every block grid of the box {list(sides)} m is thinner than the "
                         f"border {width:.3g} m")
    cg = n / ranks
    halo = halo_rows(n, sides, grid, width) if ranks > 1 else 0.0
    work = compute.rank_step(key, cg, halo)
    return Prediction(cg=cg, halo=halo, compute=work, halo_time=comm.halo(halo, messages_per_step(grid)),
                      reduction=comm.reduction(ranks), wait=jitter * expected_max(ranks) * work)


def predict_decomposed(compute: ComputeTable, comm: CommModel, key, x, width: float, ranks: int,
                       dims=None, jitter: float = 0.0, blocks=None) -> Prediction:
    """The step of the particles at x (n,3) decomposed for real on `ranks` ranks (the engine's block grid
    and forwarded halo, parallel/layout.py; blocks: a fixed box (lo, hi) m the grid splits, as a replicated
    bed's): the slowest rank's compute(own + halo rows) plus its refresh and the reduction. This is how the
    measured points are predicted (load imbalance counted)."""
    from ..parallel.layout import Layout

    if ranks == 1:
        own, halos = np.array([len(x)]), np.zeros(1)
        messages = 0.0
    else:
        layout = Layout.of(x, width, ranks, dims, blocks)
        own, halos = layout.counts()
        messages = messages_per_step(layout.grid.dims)
    loads = [compute.rank_step(key, float(own[r]), float(halos[r])) for r in range(ranks)]
    slow = int(np.argmax(loads))
    return Prediction(cg=float(own[slow]), halo=float(halos[slow]), compute=loads[slow],
                      halo_time=comm.halo(float(halos[slow]), messages) if ranks > 1 else 0.0,
                      reduction=comm.reduction(ranks), wait=jitter * expected_max(ranks) * loads[slow])

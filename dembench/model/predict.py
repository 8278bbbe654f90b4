"""T(n, p): a rank's time per step = compute(CG + halo rows) + halo refresh + the step's reduction.

compute (compute.py) is the measured one-rank time at the particles the rank searches and resolves: its
own CG = n / p and the halo copies (halo.py: rows within one border width of its block's neighboured
faces, from the box's geometry); communication (comm.py) from the measured constants. The step's time is
the slowest rank's; with a balanced decomposition every rank is the mean one, so T is that."""
from __future__ import annotations

from dataclasses import dataclass

from .comm import CommModel
from .compute import ComputeTable
from .halo import halo_rows, messages_per_step


@dataclass(frozen=True)
class Prediction:
    cg: float          # particles per rank
    halo: float        # halo rows per rank
    compute: float     # s per step
    halo_time: float   # s per step
    reduction: float   # s per step

    @property
    def t_step(self) -> float:
        return self.compute + self.halo_time + self.reduction

    @property
    def comm(self) -> float:
        return self.halo_time + self.reduction


def balanced_dims(ranks: int) -> tuple[int, int, int]:
    """MPI's balanced factorisation of `ranks` into a 3D grid (largest first), without MPI."""
    dims = [1, 1, 1]
    rest = ranks
    f = 2
    factors = []
    while rest > 1:
        while rest % f == 0:
            factors.append(f)
            rest //= f
        f += 1
    for f in sorted(factors, reverse=True):
        dims[dims.index(min(dims))] *= f
    return tuple(sorted(dims, reverse=True))


def predict(compute: ComputeTable, comm: CommModel, key, n: int, ranks: int, sides, width: float,
            dims=None) -> Prediction:
    """The step of n particles in a box with sides (3,) m on `ranks` ranks in a block grid `dims`
    (default balanced; sides are matched largest to largest), halo border `width` m."""
    dims = tuple(dims) if dims is not None else balanced_dims(ranks)
    order = sorted(range(3), key=lambda k: -sides[k])
    grid = [1, 1, 1]
    for axis, d in zip(order, sorted(dims, reverse=True)):
        grid[axis] = d
    cg = n / ranks
    halo = halo_rows(n, sides, grid, width) if ranks > 1 else 0.0
    return Prediction(cg=cg, halo=halo, compute=compute(key, cg + halo),
                      halo_time=comm.halo(halo, messages_per_step(grid)), reduction=comm.reduction(ranks))

"""The link-block decomposition (Yan & Regueiro §3.2): a Cartesian grid of blocks over the particles'
bounding box, one block per rank; a rank owns the particles whose centre lies in its block and keeps
halo copies of the particles within one border width (the largest bounding diameter) of it.

Halo exchange in three forwarded sweeps, as LAMMPS does: along x each rank sends its -x neighbour the
rows within the border of its low x face and its +x neighbour those of its high x face; then along y,
forwarding what arrived from x; then along z. Rows that arrived in an earlier sweep travel on, so edge
and corner regions are covered with 6 messages per rank instead of the paper's 26 (fewer, larger
messages: latency dominates at 1.5 us each here). `forwarded_halo` runs the sweeps for all ranks in one
process (the MPI exchange's reference and test oracle).

Arrays: x (n,3) m centres; ranks are numbered as MPI's Cartesian communicator numbers them (row-major
over the grid coordinates, the last axis fastest).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..search.verlet import SKIN_FRACTION


def halo_width(r_max: float, skin: float | None = None) -> float:
    """m: how far a rank's halo reaches past its block: the largest bounding diameter 2 r_max plus the
    search skin (None: the default, SKIN_FRACTION r_max)."""
    return 2.0 * r_max + skin if skin is not None else (2.0 + SKIN_FRACTION) * r_max


def grid_dims(size: int, dims=None) -> tuple[int, int, int]:
    """The block grid for `size` ranks: `dims` if given (their product must be size), else MPI's balanced
    factorisation (MPI.Compute_dims)."""
    if dims is not None:
        dims = tuple(int(d) for d in dims)
        if len(dims) != 3 or any(d < 1 for d in dims) or int(np.prod(dims)) != size:
            raise ValueError(f"grid = {list(dims)}: must be 3 positive integers whose product is the {size} ranks")
        return dims
    from mpi4py import MPI

    return tuple(MPI.Compute_dims(size, 3))


@dataclass(frozen=True)
class BlockGrid:
    """A box split into dims (px, py, pz) equal blocks, one per rank, ranks numbered z fastest."""
    dims: tuple[int, int, int]
    lo: tuple[float, float, float]        # the box the blocks split (m)
    hi: tuple[float, float, float]

    @classmethod
    def around(cls, x: np.ndarray, dims, margin: float = 0.0) -> "BlockGrid":
        """Blocks splitting the bounding box of centres x (n,3), widened by margin (m) on every side."""
        lo = x.min(axis=0) - margin if len(x) else np.zeros(3)
        hi = x.max(axis=0) + margin if len(x) else np.ones(3)
        hi = np.maximum(hi, lo + 1e-12)
        return cls(tuple(int(d) for d in dims), tuple(map(float, lo)), tuple(map(float, hi)))

    @property
    def size(self) -> int:
        """Blocks (ranks) in the grid."""
        return int(np.prod(self.dims))

    def coords(self, rank: int) -> tuple[int, int, int]:
        """The block (ix, iy, iz) of `rank`."""
        px, py, pz = self.dims
        return rank // (py * pz), (rank // pz) % py, rank % pz

    def rank_of(self, c) -> int:
        """The rank of block c (ix, iy, iz)."""
        px, py, pz = self.dims
        return (c[0] * py + c[1]) * pz + c[2]

    def neighbour(self, rank: int, axis: int, step: int) -> int | None:
        """The rank next to `rank` along axis (step -1 or +1), None at the grid's edge."""
        c = list(self.coords(rank))
        c[axis] += step
        return self.rank_of(c) if 0 <= c[axis] < self.dims[axis] else None

    def block(self, rank: int) -> tuple[np.ndarray, np.ndarray]:
        """(lo (3,), hi (3,)) of rank's block (m)."""
        c = np.array(self.coords(rank))
        lo, hi, d = np.array(self.lo), np.array(self.hi), np.array(self.dims)
        edge = (hi - lo) / d
        return lo + c * edge, lo + (c + 1) * edge

    def owner(self, x: np.ndarray) -> np.ndarray:
        """The rank (n,) owning each centre x (n,3): its block, half-open [lo, hi); centres outside the box
        belong to the nearest edge block."""
        lo, hi, d = np.array(self.lo), np.array(self.hi), np.array(self.dims)
        c = np.floor((x - lo) / (hi - lo) * d).astype(np.int64)
        c = np.clip(c, 0, d - 1)
        return (c[:, 0] * d[1] + c[:, 1]) * d[2] + c[:, 2]

    def border_rows(self, x: np.ndarray, rank: int, axis: int, step: int, width: float) -> np.ndarray:
        """Rows of x (n,3) to send across rank's face (axis, step): those within `width` of that face,
        the outer side included (rows beyond a block's face belong to it when it is at the grid's edge)."""
        lo, hi = self.block(rank)
        if step < 0:
            return np.nonzero(x[:, axis] < lo[axis] + width)[0]
        return np.nonzero(x[:, axis] >= hi[axis] - width)[0]


    def check_width(self, width: float):
        """One hop per axis reaches the whole border only if no block is thinner than the border."""
        edge = (np.array(self.hi) - np.array(self.lo)) / np.array(self.dims)
        for axis in range(3):
            if self.dims[axis] > 1 and edge[axis] < width:
                raise ValueError(f"grid = {list(self.dims)}: blocks {edge[axis]:.3g} m thick along axis {axis} "
                                 f"are thinner than the border ({width:.3g} m, the largest bounding diameter); "
                                 "use fewer ranks along that axis")


def forwarded_halo(grid: BlockGrid, x: np.ndarray, width: float) -> list[np.ndarray]:
    """For every rank, the global rows it holds as halo after the three forwarded sweeps (owned rows
    excluded), computed in one process: the reference the MPI exchange must reproduce."""
    grid.check_width(width)
    owner = grid.owner(x)
    held = [list(np.nonzero(owner == r)[0]) for r in range(grid.size)]
    n_owned = [len(h) for h in held]
    for axis in range(3):
        incoming = [[] for _ in range(grid.size)]
        for r in range(grid.size):
            rows = np.array(held[r], dtype=np.int64)
            for step in (-1, 1):
                nb = grid.neighbour(r, axis, step)
                if nb is None or not len(rows):
                    continue
                incoming[nb] += rows[grid.border_rows(x[rows], r, axis, step, width)].tolist()
        for r in range(grid.size):
            held[r] += incoming[r]
    return [np.unique(np.array(h[n:], dtype=np.int64)) for h, n in zip(held, n_owned)]

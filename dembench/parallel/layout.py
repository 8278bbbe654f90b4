"""A P-rank link-block run laid out in one process, without MPI: the block grid ParallelSimulation builds,
every rank's own rows, the halo its three forwarded sweeps bring it (in the order they arrive), and the
messages of its halo refresh. The emulation (bench/emulate.py) steps one rank from it;
`decomposition.forwarded_halo`, which runs the sweeps for every rank, is its oracle in the tests.

How a row travels: in the x sweep a rank sends each x-neighbour its rows within the border of the face
between them; in the y sweep what it holds (own and x-arrived rows) within its y faces' borders; then z.
So a row owned by block c reaches block c + d (d in {-1, 0, 1}^3, d != 0) exactly when, along every axis
with d_a != 0, that neighbour exists and the row lies within the border of c's face towards it: a
condition per axis (`counts` uses it for all ranks at once; `halo` follows the sweeps for one rank).

Arrays: x (n,3) m centres; rows are indices into x; ranks numbered as decomposition.BlockGrid numbers them.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import numpy as np

from .decomposition import BlockGrid, grid_dims

ROW_FLOATS = 13        # a halo row's packed state (pack.py): x, v, w (3 each), q (4)
CLASSES = ("interior", "face", "edge", "corner")


@dataclass(frozen=True)
class Message:
    """One Sendrecv of a halo refresh (ParallelSimulation._update_halo's plan entry): along `axis`, rows
    sent to the neighbour at `step` (`to`, None at the grid's edge) and received from the other side
    (`source`)."""
    axis: int
    step: int
    to: int | None
    source: int | None
    sent: int            # rows
    received: int        # rows

    @property
    def bytes_sent(self) -> int:
        """Bytes sent: the rows sent times ROW_FLOATS float64."""
        return self.sent * ROW_FLOATS * 8

    @property
    def bytes_received(self) -> int:
        """Bytes received: the rows received times ROW_FLOATS float64."""
        return self.received * ROW_FLOATS * 8


@dataclass
class Layout:
    """The decomposition of centres x over `grid`, halo border `width` (m)."""
    grid: BlockGrid
    width: float
    x: np.ndarray
    owner: np.ndarray = field(init=False)
    _order: np.ndarray = field(init=False, repr=False)
    _start: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        self.grid.check_width(self.width)
        self.owner = self.grid.owner(self.x)
        self._order = np.argsort(self.owner, kind="stable")
        self._start = np.searchsorted(self.owner[self._order], np.arange(self.grid.size + 1))

    @classmethod
    def of(cls, x: np.ndarray, width: float, ranks: int, dims=None, blocks=None) -> "Layout":
        """As ParallelSimulation lays out x on `ranks` ranks: the grid `dims` (None: MPI's balanced one) over
        the centres' bounding box widened by the border, or over the fixed box `blocks` ((lo, hi), m)."""
        dims = grid_dims(ranks, dims)
        grid = (BlockGrid(dims, tuple(map(float, blocks[0])), tuple(map(float, blocks[1]))) if blocks is not None
                else BlockGrid.around(x, dims, margin=width))
        return cls(grid, float(width), x)

    @property
    def size(self) -> int:
        """The number of ranks (the grid's blocks)."""
        return self.grid.size

    def own(self, rank: int) -> np.ndarray:
        """Rows owned by `rank`, ascending (the order rank 0 scatters them in)."""
        return self._order[self._start[rank]:self._start[rank + 1]]

    # ---- one rank, sweep by sweep ------------------------------------------------------------------
    def _held(self, rank: int, axis: int, memo: dict) -> list[np.ndarray]:
        """The parts `rank` holds when sweep `axis` starts: own rows, then what each earlier sweep brought."""
        key = (rank, axis)
        if key not in memo:
            parts = [self.own(rank)] if axis == 0 else (
                self._held(rank, axis - 1, memo) + [self._received(rank, axis - 1, s, memo) for s in (-1, 1)])
            memo[key] = parts
        return memo[key]

    def _sent(self, rank: int, axis: int, step: int, memo: dict) -> np.ndarray:
        """Rows `rank` sends along (axis, step): of every part it holds, those within that face's border."""
        parts = self._held(rank, axis, memo)
        out = [p[self.grid.border_rows(self.x[p], rank, axis, step, self.width)] for p in parts]
        return np.concatenate(out) if out else np.zeros(0, dtype=np.int64)

    def _received(self, rank: int, axis: int, step: int, memo: dict) -> np.ndarray:
        """Rows arriving at `rank` in the (axis, step) exchange: what its neighbour at -step sends at step."""
        source = self.grid.neighbour(rank, axis, -step)
        return np.zeros(0, dtype=np.int64) if source is None else self._sent(source, axis, step, memo)

    def halo(self, rank: int) -> np.ndarray:
        """The rows `rank` holds as halo copies, in the order they follow its own rows."""
        parts = self._held(rank, 3, {})[1:]
        return np.concatenate(parts).astype(np.int64) if parts else np.zeros(0, dtype=np.int64)

    def messages(self, rank: int) -> list[Message]:
        """The halo refresh's Sendrecvs of `rank`, in the order it makes them."""
        memo, out = {}, []
        for axis in range(3):
            for step in (-1, 1):
                to = self.grid.neighbour(rank, axis, step)
                source = self.grid.neighbour(rank, axis, -step)
                if to is None and source is None:
                    continue
                sent = len(self._sent(rank, axis, step, memo)) if to is not None else 0
                out.append(Message(axis, step, to, source, sent, len(self._received(rank, axis, step, memo))))
        return out

    # ---- every rank at once ------------------------------------------------------------------------
    def counts(self) -> tuple[np.ndarray, np.ndarray]:
        """(own rows (P,), halo rows (P,)) of every rank, from the per-axis rule of the module docstring."""
        g, P = self.grid, self.size
        own = np.diff(self._start)
        dims = np.array(g.dims)
        lo, hi = np.array(g.lo), np.array(g.hi)
        edge = (hi - lo) / dims
        c = np.stack(np.unravel_index(self.owner, g.dims), axis=1)          # (n,3) owner block coordinates
        near = {-1: (self.x < lo + c * edge + self.width) & (c > 0),       # BlockGrid.border_rows' faces
                1: (self.x >= lo + (c + 1) * edge - self.width) & (c < dims - 1)}
        halo = np.zeros(P, dtype=np.int64)
        for d in itertools.product((-1, 0, 1), repeat=3):
            if d == (0, 0, 0):
                continue
            moves = np.ones(len(self.x), dtype=bool)
            for a in range(3):
                if d[a]:
                    moves &= near[d[a]][:, a]
            if moves.any():
                target = np.ravel_multi_index(tuple((c[moves] + np.array(d)).T), g.dims)
                halo += np.bincount(target, minlength=P)
        return own, halo

    def boundary_class(self, rank: int) -> str:
        """Where `rank`'s block sits: at the end of how many of the split axes (dims > 1) — all of them
        "corner", none "interior"; with three split axes, two "edge" and one "face"; with two, one "edge"."""
        split = [a for a in range(3) if self.grid.dims[a] > 1]
        c = self.grid.coords(rank)
        ends = sum(1 for a in split if c[a] in (0, self.grid.dims[a] - 1))
        if ends == 0:
            return "interior"
        if ends == len(split):
            return "corner"
        return "edge" if ends == 2 or len(split) == 2 else "face"

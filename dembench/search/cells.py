"""`cells`: the link-cell method (the paper's O(n) neighbor estimate).

Algorithm: cubic cells of edge = the largest bounding diameter; particle -> cell by the paper's Eq. 1,
i = Integer((x - x_min) / dx) per axis, binned by a counting sort (count per cell, prefix sum,
permutation, centres copied in cell order); then each cell is tested against itself and the 13 cells
of the forward half-shell (the paper's Figure 2 in 3D: dz > 0, or dz = 0 and dy > 0, or dz = dy = 0 and
dx > 0), so each pair is found exactly once without marking cells. The 13 cells are visited as 5 runs
of consecutive cells (the grid is padded with empty cells), which keeps the inner loops long.
Complexity: O(n) time and memory at bounded density; a box that would need more than 8 cells per
particle gets larger cells (still correct, a pair can never span more than one cell).
When it wins: from about 60 particles up on this machine (auto's calibration: brute is faster at 48,
cells at 64), by 27x at 5,000 and at 170 ns per particle at 10^6; it loses its edge when a few coarse
grains set the cell size for many fines (then `tree`).
Reference: Grest, Duenweg & Kremer (1989) CPC 55:269; Yan & Regueiro section 3.1, Eq. 1, Fig. 2.
"""
import numpy as np
from numba import njit

from .base import SearchStrategy

MAX_CELLS_PER_PARTICLE = 8



@njit(cache=True)
def cell_grid(x, r):
    """Grid origin lo (3,), cell edge (m) and dims (3,) int64 for centres x (n,3) and bounding radii r (n,):
    edge = the largest bounding diameter, enlarged only if the grid would exceed the cell budget."""
    n = x.shape[0]
    lo = np.zeros(3)
    dims = np.ones(3, dtype=np.int64)
    if n == 0:
        return lo, 1.0, dims
    hi = np.empty(3)
    rmax = 0.0
    for d in range(3):
        lo[d] = x[0, d]
        hi[d] = x[0, d]
    for i in range(n):
        for d in range(3):
            v = x[i, d]
            if v < lo[d]:
                lo[d] = v
            if v > hi[d]:
                hi[d] = v
        if r[i] > rmax:
            rmax = r[i]
    edge = max(2.0 * rmax, 1e-300)
    budget = MAX_CELLS_PER_PARTICLE * n + 64
    while True:
        total = 1
        for d in range(3):
            dims[d] = int((hi[d] - lo[d]) / edge) + 1
            total *= dims[d]
        if total <= budget:
            return lo, edge, dims
        edge *= 1.25


@njit(cache=True)
def _bin(x, r, lo, edge, dims):
    """Counting sort of particles into cells by Eq. 1 (clamped to the grid), on a grid padded with one
    empty layer per side so every stencil neighbour of a real cell exists.
    Returns cell_start (ncell+1,), order (n,) and the sorted centres and radii xs (n,4) = (x, y, z, r)."""
    n = x.shape[0]
    px, py = dims[0] + 2, dims[1] + 2
    ncell = px * py * (dims[2] + 2)
    cell = np.empty(n, dtype=np.int64)
    start = np.zeros(ncell + 1, dtype=np.int64)
    for i in range(n):
        ix = min(max(int((x[i, 0] - lo[0]) / edge), 0), dims[0] - 1) + 1
        iy = min(max(int((x[i, 1] - lo[1]) / edge), 0), dims[1] - 1) + 1
        iz = min(max(int((x[i, 2] - lo[2]) / edge), 0), dims[2] - 1) + 1
        c = ix + px * (iy + py * iz)
        cell[i] = c
        start[c + 1] += 1
    for c in range(ncell):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    order = np.empty(n, dtype=np.int64)
    xs = np.empty((n, 4))
    for i in range(n):
        c = cell[i]
        k = fill[c]
        fill[c] = k + 1
        order[k] = i
        xs[k, 0] = x[i, 0]
        xs[k, 1] = x[i, 1]
        xs[k, 2] = x[i, 2]
        xs[k, 3] = r[i]
    return start, order, xs


@njit(cache=True)
def _cell_pairs(x, r, n_owned, out):
    lo, edge, dims = cell_grid(x, r)
    start, order, xs = _bin(x, r, lo, edge, dims)
    px, py = dims[0] + 2, dims[1] + 2
    # The half-shell's 13 cells lie in 5 x-rows of 3 consecutive cells, contiguous in the sorted arrays:
    # row 0 is the own row (the rest of the own cell, then cell +x); rows 1-4 are (dy, dz) = (1, 0),
    # (-1, 1), (0, 1), (1, 1), each spanning cells cx-1 .. cx+1.
    off1, off2, off3, off4 = px, px * py - px, px * py, px * py + px
    cap = out.shape[0]
    halo = n_owned < x.shape[0]
    m = 0
    for cz in range(1, dims[2] + 1):
        for cy in range(1, dims[1] + 1):
            row = px * (cy + py * cz)
            for cx in range(1, dims[0] + 1):
                c = cx + row
                a0, a1 = start[c], start[c + 1]
                if a0 == a1:
                    continue
                own_end = start[c + 2]
                for a in range(a0, a1):
                    xi, yi, zi, ri = xs[a, 0], xs[a, 1], xs[a, 2], xs[a, 3]
                    for k in range(5):
                        if k == 0:
                            b0, b1 = a + 1, own_end
                        else:
                            off = off1 if k == 1 else (off2 if k == 2 else (off3 if k == 3 else off4))
                            b0, b1 = start[c + off - 1], start[c + off + 2]
                        for b in range(b0, b1):
                            dx = xs[b, 0] - xi
                            dy = xs[b, 1] - yi
                            dz = xs[b, 2] - zi
                            t = ri + xs[b, 3]
                            if dx * dx + dy * dy + dz * dz <= t * t:
                                i, j = order[a], order[b]
                                if halo and i >= n_owned and j >= n_owned:
                                    continue
                                if m < cap:
                                    out[m, 0] = min(i, j)
                                    out[m, 1] = max(i, j)
                                m += 1
    return m


class LinkCells(SearchStrategy):
    """Link cells of the largest bounding diameter: bodies binned by counting sort, each tested against its
    own and the 13 forward neighbouring cells; O(n) for bodies of similar size."""
    name = "cells"
    complexity = "O(n)"

    def _find(self, x, r, n_owned, out):
        return _cell_pairs(x, r, n_owned, out)

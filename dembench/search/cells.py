"""`cells`: the link-cell method (the paper's O(n) neighbor estimate).

Algorithm: cubic cells of edge = the largest bounding diameter; particle -> cell by the paper's Eq. 1,
i = Integer((x - x_min) / dx) per axis, binned by a counting sort (count per cell, prefix sum,
permutation); then each cell is tested against itself and the 13 cells of the forward half-shell
(the paper's Figure 2 in 3D), so each pair is found exactly once without marking cells.
Complexity: O(n) time and memory at bounded density; a box that would need more than 8 cells per
particle gets larger cells (still correct, a pair can never span more than one cell).
When it wins: from a few hundred particles up; below ~100 the binning overhead makes `brute` as fast.
Reference: Grest, Duenweg & Kremer (1989) CPC 55:269; Yan & Regueiro section 3.1, Eq. 1, Fig. 2.
"""
import numpy as np
from numba import njit

from .base import SearchStrategy

MAX_CELLS_PER_PARTICLE = 8

# forward half-shell: (dx, dy, dz) with dz > 0, or dz == 0 and dy > 0, or dz == dy == 0 and dx > 0
HALF_SHELL = np.array([(dx, dy, dz) for dz in (-1, 0, 1) for dy in (-1, 0, 1) for dx in (-1, 0, 1)
                       if (dz, dy, dx) > (0, 0, 0)], dtype=np.int64)


@njit(cache=True)
def _bin(x, lo, edge, dims):
    """Cell of each particle (Eq. 1, clamped to the grid) and the counting-sort order: (cell_start, order)."""
    n = x.shape[0]
    nx, ny, nz = dims[0], dims[1], dims[2]
    ncell = nx * ny * nz
    cell = np.empty(n, dtype=np.int64)
    start = np.zeros(ncell + 1, dtype=np.int64)
    for i in range(n):
        ix = min(max(int((x[i, 0] - lo[0]) / edge), 0), nx - 1)
        iy = min(max(int((x[i, 1] - lo[1]) / edge), 0), ny - 1)
        iz = min(max(int((x[i, 2] - lo[2]) / edge), 0), nz - 1)
        c = ix + nx * (iy + ny * iz)
        cell[i] = c
        start[c + 1] += 1
    for c in range(ncell):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    order = np.empty(n, dtype=np.int64)
    for i in range(n):
        c = cell[i]
        order[fill[c]] = i
        fill[c] += 1
    return start, order


@njit(cache=True)
def _cell_pairs(x, r, n_owned, lo, edge, dims, shell, out):
    start, order = _bin(x, lo, edge, dims)
    nx, ny, nz = dims[0], dims[1], dims[2]
    cap = out.shape[0]
    m = 0
    for cz in range(nz):
        for cy in range(ny):
            for cx in range(nx):
                c = cx + nx * (cy + ny * cz)
                a0, a1 = start[c], start[c + 1]
                if a0 == a1:
                    continue
                for s in range(-1, shell.shape[0]):
                    if s < 0:
                        d = c
                    else:
                        ex, ey, ez = cx + shell[s, 0], cy + shell[s, 1], cz + shell[s, 2]
                        if ex < 0 or ex >= nx or ey < 0 or ey >= ny or ez >= nz:
                            continue
                        d = ex + nx * (ey + ny * ez)
                    b1 = start[d + 1]
                    for a in range(a0, a1):
                        i = order[a]
                        xi, yi, zi, ri = x[i, 0], x[i, 1], x[i, 2], r[i]
                        b0 = a + 1 if s < 0 else start[d]
                        for b in range(b0, b1):
                            j = order[b]
                            if i >= n_owned and j >= n_owned:
                                continue
                            dx = x[j, 0] - xi
                            dy = x[j, 1] - yi
                            dz = x[j, 2] - zi
                            t = ri + r[j]
                            if dx * dx + dy * dy + dz * dz <= t * t:
                                if m < cap:
                                    out[m, 0] = min(i, j)
                                    out[m, 1] = max(i, j)
                                m += 1
    return m


def cell_grid(x: np.ndarray, r: np.ndarray):
    """Grid origin (3,), cell edge (m) and dims (3,) int64 for centres x (n,3) and bounding radii r (n,)."""
    n = x.shape[0]
    if n == 0:
        return np.zeros(3), 1.0, np.ones(3, dtype=np.int64)
    lo = x.min(axis=0)
    extent = x.max(axis=0) - lo
    edge = max(2.0 * float(r.max()), 1e-300)
    budget = MAX_CELLS_PER_PARTICLE * n + 64
    while True:
        dims = (extent // edge).astype(np.int64) + 1
        if int(np.prod(dims)) <= budget:
            return lo, edge, dims
        edge *= 1.25


class LinkCells(SearchStrategy):
    name = "cells"
    complexity = "O(n)"

    def _find(self, x, r, n_owned, out):
        lo, edge, dims = cell_grid(x, r)
        return _cell_pairs(x, r, n_owned, lo, edge, dims, HALF_SHELL, out)

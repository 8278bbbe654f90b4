"""Walls: rigid planes n . x = d with inward unit normal n (pointing into the box).

Body-plane contact (resolve.py): spheres analytically, delta = r - (n . x - d); ellipsoids by the
support point of the octant facing the plane (polyellipsoid.poly_plane_support; an ellipsoid's
octants are all alike). The normal points from the body
into the wall (-n), the contact point is midway through the overlap, R* is the body's own (flat wall).

`WallList` keeps the rows whose bounding sphere is within a skin of some wall, so the per-step wall
test visits those rows only (a Verlet list for walls: rebuilt when some row has moved more than the skin).
"""
from __future__ import annotations

import numpy as np
from numba import njit

from ..search.verlet import default_skin

_FACE_AXIS = {"x-": (0, 1.0), "x+": (0, -1.0), "y-": (1, 1.0), "y+": (1, -1.0), "z-": (2, 1.0), "z+": (2, -1.0)}


class Walls:
    """Planar walls: normals (k,3) pointing into the domain, offsets (k,) in m, names (k,)."""

    def __init__(self, normals, offsets, names):
        self.normals = np.ascontiguousarray(normals, dtype=np.float64).reshape(-1, 3)
        self.offsets = np.ascontiguousarray(offsets, dtype=np.float64).reshape(-1)
        self.names = tuple(names)

    @property
    def count(self) -> int:
        """Walls."""
        return self.offsets.shape[0]

    @classmethod
    def box(cls, lo, hi, faces) -> "Walls":
        """The walls on the named faces (xlo, xhi, ...) of the box lo..hi (m), normals into the box."""
        normals, offsets = [], []
        for f in faces:
            axis, sign = _FACE_AXIS[f]
            n = np.zeros(3)
            n[axis] = sign
            normals.append(n)
            offsets.append(sign * (lo[axis] if sign > 0 else hi[axis]))
        return cls(np.array(normals).reshape(-1, 3), np.array(offsets), faces)


@njit(cache=True)
def near_walls(x, r, n_owned, wn, wd, reach, out):
    """Rows i < n_owned whose bounding sphere (radius r + reach) touches some wall's half-space boundary,
    written to out (n,); returns their count."""
    m = 0
    for i in range(n_owned):
        for w in range(wn.shape[0]):
            gap = wn[w, 0] * x[i, 0] + wn[w, 1] * x[i, 1] + wn[w, 2] * x[i, 2] - wd[w]
            if gap < r[i] + reach:
                out[m] = i
                m += 1
                break
    return m


@njit(cache=True)
def max_displacement(x, x_ref):
    """max_i |x_i - x_ref_i| (m)."""
    best = 0.0
    for i in range(x.shape[0]):
        dx = x[i, 0] - x_ref[i, 0]
        dy = x[i, 1] - x_ref[i, 1]
        dz = x[i, 2] - x_ref[i, 2]
        d = dx * dx + dy * dy + dz * dz
        if d > best:
            best = d
    return np.sqrt(best)


class WallList:
    """The rows near any of `walls`, reused while no row has moved more than `skin` (m; None: 0.2 of the
    largest bounding radius at the first build). `builds` counts builds."""

    def __init__(self, walls: Walls, skin: float | None = None):
        self.walls, self.skin = walls, skin
        self.builds = 0
        self._rows = np.zeros(0, dtype=np.int64)
        self._count = 0
        self._x = None

    def rows(self, x, r_bound, n_owned, rebuild=None):
        """(rows (k,) int64, k): the owned rows to test against the walls this step. rebuild: when a verlet
        search with the same skin decides for both (it rebuilds when two rows' displacements sum past the
        skin, so no row has moved more than the skin while it reuses), True or False; None: check here."""
        if self.walls.count == 0:
            return self._rows, 0
        stale = self._x is None or self._x.shape != x.shape or n_owned != self._n_owned
        if stale or (rebuild if rebuild is not None else max_displacement(x, self._x) > self.skin):
            if self.skin is None:
                self.skin = default_skin(r_bound)
            if self._rows.shape[0] < n_owned:
                self._rows = np.empty(n_owned, dtype=np.int64)
            self._count = near_walls(x, r_bound, n_owned, self.walls.normals, self.walls.offsets, self.skin,
                                     self._rows)
            self._x, self._n_owned = x.copy(), n_owned
            self.builds += 1
        return self._rows, self._count

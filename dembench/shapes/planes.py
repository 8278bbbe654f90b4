"""Walls: rigid planes n . x = d with inward unit normal n (pointing into the box).

Sphere-plane contact is analytic: delta = r - (n . x - d), normal from the sphere into the wall (-n),
contact point midway through the overlap, R* = r (the plane is flat).
"""
from __future__ import annotations

import numpy as np
from numba import njit

_FACE_AXIS = {"x-": (0, 1.0), "x+": (0, -1.0), "y-": (1, 1.0), "y+": (1, -1.0), "z-": (2, 1.0), "z+": (2, -1.0)}


class Walls:
    """Planar walls: normals (k,3) pointing into the domain, offsets (k,) in m, names (k,)."""

    def __init__(self, normals, offsets, names):
        self.normals = np.ascontiguousarray(normals, dtype=np.float64).reshape(-1, 3)
        self.offsets = np.ascontiguousarray(offsets, dtype=np.float64).reshape(-1)
        self.names = tuple(names)

    @property
    def count(self) -> int:
        return self.offsets.shape[0]

    @classmethod
    def box(cls, lo, hi, faces) -> "Walls":
        normals, offsets = [], []
        for f in faces:
            axis, sign = _FACE_AXIS[f]
            n = np.zeros(3)
            n[axis] = sign
            normals.append(n)
            offsets.append(sign * (lo[axis] if sign > 0 else hi[axis]))
        return cls(np.array(normals).reshape(-1, 3), np.array(offsets), faces)


@njit(cache=True)
def resolve_sphere_walls(x, r, n_owned, wn, wd, ci, cj, depth, normal, point, radius):
    """Contacts of owned spheres (rows < n_owned) with walls (wn (k,3), wd (k,)); returns the count.
    Capacity needed: at most n_owned * k rows."""
    c = 0
    for i in range(n_owned):
        for w in range(wn.shape[0]):
            gap = wn[w, 0] * x[i, 0] + wn[w, 1] * x[i, 1] + wn[w, 2] * x[i, 2] - wd[w]
            dep = r[i] - gap
            if dep <= 0.0:
                continue
            ci[c] = i
            cj[c] = w
            depth[c] = dep
            normal[c, 0] = -wn[w, 0]
            normal[c, 1] = -wn[w, 1]
            normal[c, 2] = -wn[w, 2]
            s = r[i] - 0.5 * dep
            point[c, 0] = x[i, 0] - s * wn[w, 0]
            point[c, 1] = x[i, 1] - s * wn[w, 1]
            point[c, 2] = x[i, 2] - s * wn[w, 2]
            radius[c] = r[i]
            c += 1
    return c

"""Walls: rigid planes n . x = d with inward unit normal n (pointing into the box).

Body-plane contact (resolve.py): spheres analytically, delta = r - (n . x - d); ellipsoids by the
support point of the octant facing the plane (polyellipsoid.poly_plane_support; an ellipsoid's
octants are all alike). The normal points from the body
into the wall (-n), the contact point is midway through the overlap, R* is the body's own (flat wall).
"""
from __future__ import annotations

import numpy as np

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

"""Contacts: the resolved touching pairs of one step (structure of arrays, reused between steps).

For particle-particle contacts row k holds (capacity C, first `count` rows valid):
    i, j     (C,)   int64    row indices of the two bodies (i < j); for wall contacts j is the wall index
    sub      (C,)   int64    clumps: which members touch (pairs: m_i * MAX_MEMBERS + m_j; walls: the member); else 0
    depth    (C,)   float64  overlap delta >= 0, m
    normal   (C,3)  float64  unit normal from body i to body j (for walls: from the body into the wall)
    point    (C,3)  float64  contact point, world frame, m
    radius   (C,)   float64  effective Hertz radius R*, m
    octant   (C,)   int64    poly-ellipsoids: the touching octants (0-7, bit k: negative along axis k), pairs
                             8 * body i's + body j's, walls the body's; else 0
    fn       (C,)   float64  normal force magnitude (N), written by the force phase
    ft       (C,3)  float64  tangential force on body j (N), written by the force phase
"""
from __future__ import annotations

import numpy as np

_FIELDS = {"i": ((), np.int64), "j": ((), np.int64), "sub": ((), np.int64), "depth": ((), np.float64), "normal": ((3,), np.float64),
           "point": ((3,), np.float64), "radius": ((), np.float64), "octant": ((), np.int64), "fn": ((), np.float64),
           "ft": ((3,), np.float64)}


def rows_for(n: int) -> int:
    """Contact rows to start with for n bodies: 4 a body (a dense bed has 2-3 pairs a body) and a few spare
    (rows grow as a step needs)."""
    return 4 * n + 16


def bodies_in_contact(i: np.ndarray, j: np.ndarray, n: int) -> np.ndarray:
    """(n,) float: how many other bodies touch each of n bodies, from contact rows i, j (a clump touching
    another at several members counts it once)."""
    pairs = np.unique(np.stack([i, j], axis=1), axis=0).reshape(-1, 2)
    return (np.bincount(pairs[:, 0], minlength=n) + np.bincount(pairs[:, 1], minlength=n)).astype(float)


class Contacts:
    """The contact rows of one step (the module docstring's fields), with room for `capacity` rows."""
    def __init__(self, capacity: int = 256):
        self.count = 0
        self._alloc(max(int(capacity), 1))

    def _alloc(self, cap):
        for name, (tail, dtype) in _FIELDS.items():
            setattr(self, name, np.zeros((cap,) + tail, dtype=dtype))

    @property
    def capacity(self) -> int:
        """Rows allocated (count of them are valid)."""
        return self.i.shape[0]

    def reserve(self, cap: int):
        """Make room for at least `cap` rows (contents are not kept)."""
        if cap > self.capacity:
            self._alloc(int(cap * 1.25) + 256)

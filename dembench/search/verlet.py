"""`verlet`: a base strategy's candidate list, widened by a skin and reused while it stays valid.

Algorithm: at a build the base strategy (`cells` by default) lists every pair within r_i + r_j + skin;
each later call only filters that list to the pairs within r_i + r_j now. The list stays a superset as
long as no two particles have together closed more than the skin since the build: with d_i each row's
displacement plus any growth of its bounding radius, it is rebuilt when the two largest d_i sum past
the skin (a sharper test than the usual "one particle moved half the skin", and as safe). Bounding
spheres are about the centre of mass, so rotation never changes a particle's reach. A change of n or
n_owned also rebuilds (halo layouts change under MPI); a reordering of rows shows as displacement.
Complexity: a build costs the base strategy's O(n) with ((2r + skin) / 2r)^3 more candidates; a reuse
O(n + list) with no binning, so a bed that barely moves pays almost nothing for its search.
When it wins: wherever particles move less than the skin over many steps (settled and slowly flowing
beds: every production DEM code, LIGGGHTS, LAMMPS, Yade, uses it); it loses when the flow is fast
enough to rebuild every few steps.
Reference: Verlet (1967) Phys. Rev. 159:98; Allen & Tildesley, "Computer Simulation of Liquids", 5.3.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from .base import SearchStrategy, checked
from .direct import DIRECT

SKIN_FRACTION = 0.2     # default skin: this fraction of the largest bounding radius at the first build


def default_skin(r_bound) -> float:
    """The skin (m) a list gets when none is given: SKIN_FRACTION of the largest bounding radius (1 m for
    no bodies). The wall list and the MPI halo use the same."""
    return SKIN_FRACTION * float(r_bound.max()) if len(r_bound) else 1.0


@njit(cache=True)
def closing_bound(x, r, x_ref, r_ref):
    """The largest sum over two rows of (displacement + bounding-radius growth) since the reference (m):
    no pair has closed its gap by more than this."""
    d1, d2 = 0.0, 0.0
    for i in range(x.shape[0]):
        dx = x[i, 0] - x_ref[i, 0]
        dy = x[i, 1] - x_ref[i, 1]
        dz = x[i, 2] - x_ref[i, 2]
        d = np.sqrt(dx * dx + dy * dy + dz * dz) + max(r[i] - r_ref[i], 0.0)
        if d > d1:
            d1, d2 = d, d1
        elif d > d2:
            d2 = d
    return d1 + d2


@njit(cache=True)
def filter_pairs(candidates, x, r):
    """The rows (i, j) of candidates (m,2) whose spheres overlap now, in the same order. Branch-free (the
    row is always written, the count advanced by the test): a filter that keeps about half its input
    mispredicts every other branch otherwise (3x slower)."""
    m = candidates.shape[0]
    out = np.empty_like(candidates)
    k = 0
    for c in range(m):
        i, j = candidates[c, 0], candidates[c, 1]
        dx = x[j, 0] - x[i, 0]
        dy = x[j, 1] - x[i, 1]
        dz = x[j, 2] - x[i, 2]
        t = r[i] + r[j]
        out[k, 0] = i
        out[k, 1] = j
        k += dx * dx + dy * dy + dz * dz <= t * t
    return out[:k]


class VerletList(SearchStrategy):
    """Verlet list over `base` (a strategy name) with a skin (m; None: SKIN_FRACTION of the largest
    bounding radius at the first build). `builds` counts list builds, `calls` calls. `every` (steps)
    replaces the displacement rule by a rebuild every that many calls, the fixed interval some codes offer:
    unsafe (a pair that closes faster than the skin in that time is missed), kept to measure it."""

    name = "verlet"
    complexity = "O(n) per build, O(n + list) per reuse"

    def __init__(self, base: str = "cells", skin: float | None = None, every: int | None = None):
        super().__init__(skin)
        if base not in DIRECT:
            raise ValueError(f"verlet base = {base!r}: allowed: {', '.join(DIRECT)}")
        if skin is not None and not skin > 0:
            raise ValueError(f"verlet skin = {skin!r}: must be > 0 (m)")
        if every is not None and not (isinstance(every, int) and every >= 1):
            raise ValueError(f"verlet every = {every!r}: must be an integer >= 1 (steps)")
        self.base_name, self.skin, self.every = base, skin, every
        self.base = DIRECT[base]()
        self._list = None
        self._since = 0

    def pairs(self, x: np.ndarray, r_bound: np.ndarray, n_owned: int | None = None) -> np.ndarray:
        """SearchStrategy.pairs from the list, rebuilt by the base strategy when the skin may have been
        closed (or the rows changed)."""
        x, r, n_owned = checked(x, r_bound, n_owned)
        self.calls += 1
        if self.skin is None:
            self.skin = default_skin(r)
        self._since += 1
        stale = (self._since >= self.every if self.every is not None
                 else self._list is not None and closing_bound(x, r, self._x, self._r) > self.skin)
        if self._list is None or x.shape[0] != self._x.shape[0] or n_owned != self._n_owned or stale:
            self._list = self.base.pairs(x, r + 0.5 * self.skin, n_owned)
            self._x, self._r, self._n_owned = x.copy(), r.copy(), n_owned
            self.builds += 1
            self._since = 0
        return filter_pairs(self._list, x, r)

"""The one contract every neighbor-search strategy keeps.

`pairs(x, r_bound, n_owned=None)` takes centres x (n,3) in m and bounding radii r_bound (n,) in m and
returns an int64 array (m, 2): every unordered pair with |x_i - x_j| <= r_i + r_j exactly once, i < j,
sorted by (i, j). Rows at or after `n_owned` are halo copies (MPI); a pair of two halo rows is never
returned. The strategy knows nothing of shapes: bounding spheres are its whole input.
"""
from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def sort_pairs(pairs, n):
    """Sort (m,2) pairs with i < j < n by (i, j) in O(n + m): counting sort on i, insertion sort on j."""
    m = pairs.shape[0]
    start = np.zeros(n + 1, dtype=np.int64)
    for k in range(m):
        start[pairs[k, 0] + 1] += 1
    for i in range(n):
        start[i + 1] += start[i]
    fill = start[:-1].copy()
    out = np.empty_like(pairs)
    for k in range(m):
        i = pairs[k, 0]
        slot = fill[i]
        fill[i] += 1
        out[slot, 0] = i
        out[slot, 1] = pairs[k, 1]
    for i in range(n):
        for a in range(start[i] + 1, start[i + 1]):
            j = out[a, 1]
            b = a - 1
            while b >= start[i] and out[b, 1] > j:
                out[b + 1, 1] = out[b, 1]
                b -= 1
            out[b + 1, 1] = j
    return out


def checked(x, r_bound, n_owned):
    """(x, r_bound, n_owned) as contiguous float64 arrays and an int, or a ValueError naming the argument."""
    x = np.ascontiguousarray(x, dtype=np.float64)
    r = np.ascontiguousarray(r_bound, dtype=np.float64)
    n = x.shape[0]
    if x.ndim != 2 or x.shape[1] != 3 or r.shape != (n,):
        raise ValueError(f"pairs: x must be (n,3) and r_bound (n,), got {x.shape} and {r.shape}")
    n_owned = n if n_owned is None else int(n_owned)
    if not 0 <= n_owned <= n:
        raise ValueError(f"pairs: n_owned = {n_owned} must be in [0, {n}]")
    return x, r, n_owned


class SearchStrategy:
    """Base of the registry's strategies. Subclasses implement `_find(x, r, n_owned, out) -> count`,
    a numba kernel call that writes up to len(out) pairs and returns how many it found."""

    name = "?"
    complexity = "?"

    def __init__(self, skin: float | None = None):
        """skin (m): the margin of a list kept between steps; only `verlet` keeps one (the others build
        their structure at every call and take no skin)."""
        self._out = np.empty((1024, 2), dtype=np.int64)
        self.calls = 0
        self.builds = 0

    def pairs(self, x: np.ndarray, r_bound: np.ndarray, n_owned: int | None = None) -> np.ndarray:
        """Candidate pairs (m,2) int64, i < j, sorted by (i, j), of bodies with centres x (n,3) m whose
        bounding spheres r_bound (n,) m overlap; with n_owned only pairs with at least one row < n_owned."""
        x, r, n_owned = checked(x, r_bound, n_owned)
        n = x.shape[0]
        self.calls += 1
        self.builds += 1
        while True:
            m = self._find(x, r, n_owned, self._out)
            if m <= self._out.shape[0]:
                break
            self._out = np.empty((int(m * 1.25) + 1024, 2), dtype=np.int64)
        return sort_pairs(self._out[:m], n)

    def _find(self, x, r, n_owned, out) -> int:  # pragma: no cover - abstract
        raise NotImplementedError

"""`brute`: the n-by-n bounding-sphere test (the paper's O(n^2) neighbor estimate).

Algorithm: test every pair i < j, i owned. Complexity O(n^2) time, O(1) extra memory.
When it wins: small n (tens to a few hundred particles), where it has no set-up cost; the paper finds it
as fast or faster than link cells below ~150 particles per core (Yan & Regueiro, Table 2, Fig. 9).
Reference: Yan & Regueiro, "Comparison between O(n^2) and O(n) neighbor search algorithm ..." section 3.1.
"""
from numba import njit

from .base import SearchStrategy


@njit(cache=True)
def _brute_pairs(x, r, n_owned, out):
    n = x.shape[0]
    cap = out.shape[0]
    m = 0
    for i in range(n_owned):
        xi, yi, zi, ri = x[i, 0], x[i, 1], x[i, 2], r[i]
        for j in range(i + 1, n):
            dx = x[j, 0] - xi
            dy = x[j, 1] - yi
            dz = x[j, 2] - zi
            s = ri + r[j]
            if dx * dx + dy * dy + dz * dz <= s * s:
                if m < cap:
                    out[m, 0] = i
                    out[m, 1] = j
                m += 1
    return m


class BruteForce(SearchStrategy):
    """Every pair tested: O(n^2) distance checks, no structure; fastest for a few dozen bodies."""
    name = "brute"
    complexity = "O(n^2)"

    def _find(self, x, r, n_owned, out):
        return _brute_pairs(x, r, n_owned, out)

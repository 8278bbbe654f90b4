"""`tree`: a bounding-volume hierarchy over the bounding spheres (the O(n log n) method).

Algorithm: particles are sorted along a Morton (Z-order) curve of their quantised centres, grouped into
leaves of LEAF consecutive particles, and a complete binary tree is laid over the leaves in that order
(implicit, heap-indexed); each node's axis-aligned box encloses its particles' spheres, built bottom-up.
Each owned particle then walks the tree with its own sphere, descending only into boxes it touches and
into nodes holding particles later in the order (so each pair is found once), and tests the spheres of
the leaves it reaches exactly.
Complexity: O(n log n) to sort, O(n log n + m) to query (m candidate pairs), O(n) memory.
Why a BVH and not a k-d tree or sort-and-sweep: the boxes carry every sphere's own radius, so a bed of
mixed sizes costs no more than a uniform one (link cells size every cell by the largest sphere, a k-d
tree queries with the largest radius, and one-axis sort-and-sweep tests a whole slab: O(n^(5/3)) in 3D).
When it wins (measured here, auto's calibration): beds of fines with a few coarse grains, where the cell
edge set by the largest sphere puts many fines in every cell: with 1% of the spheres 10x larger it is
2x faster than `cells` from n ~ 200 up; on uniform or narrow size distributions `cells` is 3-4x faster.
Reference: Karras (2012) "Maximizing parallelism in the construction of BVHs, octrees and k-d trees",
HPG; Ericson (2005) "Real-Time Collision Detection", ch. 6 and 7.3 (Morton order).
"""
import numpy as np
from numba import njit

from .base import SearchStrategy

LEAF = 16


@njit(cache=True, inline="always")
def _spread_bits(v):
    """The low 21 bits of v moved to every third bit (a Morton code's one axis)."""
    v &= 0x1FFFFF
    v = (v | (v << 32)) & 0x1F00000000FFFF
    v = (v | (v << 16)) & 0x1F0000FF0000FF
    v = (v | (v << 8)) & 0x100F00F00F00F00F
    v = (v | (v << 4)) & 0x10C30C30C30C30C3
    v = (v | (v << 2)) & 0x1249249249249249
    return v


@njit(cache=True)
def morton_order(x):
    """Permutation (n,) of the centres x (n,3) along the Morton curve of their bounding box."""
    n = x.shape[0]
    lo = np.empty(3)
    hi = np.empty(3)
    for d in range(3):
        lo[d] = x[0, d]
        hi[d] = x[0, d]
    for i in range(n):
        for d in range(3):
            if x[i, d] < lo[d]:
                lo[d] = x[i, d]
            if x[i, d] > hi[d]:
                hi[d] = x[i, d]
    span = max(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 1e-300)
    q = 2097151.0 / span
    code = np.empty(n, dtype=np.int64)
    for i in range(n):
        cx = _spread_bits(np.int64((x[i, 0] - lo[0]) * q))
        cy = _spread_bits(np.int64((x[i, 1] - lo[1]) * q))
        cz = _spread_bits(np.int64((x[i, 2] - lo[2]) * q))
        code[i] = cx | (cy << 1) | (cz << 2)
    return np.argsort(code, kind="mergesort")


@njit(cache=True)
def _tree_pairs(x, r, n_owned, out):
    n = x.shape[0]
    if n < 2:
        return 0
    order = morton_order(x)
    xs = np.empty((n, 4))
    for a in range(n):
        i = order[a]
        xs[a, 0], xs[a, 1], xs[a, 2], xs[a, 3] = x[i, 0], x[i, 1], x[i, 2], r[i]
    n_leaf = (n + LEAF - 1) // LEAF
    width = 1
    while width < n_leaf:
        width *= 2
    # node k (1-based heap): children 2k, 2k+1; leaves width .. 2 width - 1; box[k] = (lo xyz, hi xyz);
    # end[k] = one past the last sorted position the node holds
    box = np.empty((2 * width, 6))
    end = np.zeros(2 * width, dtype=np.int64)
    for leaf in range(width):
        k = width + leaf
        a0 = leaf * LEAF
        a1 = min(a0 + LEAF, n)
        for d in range(3):
            box[k, d] = np.inf
            box[k, 3 + d] = -np.inf
        end[k] = a1 if a0 < n else 0
        for a in range(a0, a1):
            for d in range(3):
                lo = xs[a, d] - xs[a, 3]
                hi = xs[a, d] + xs[a, 3]
                if lo < box[k, d]:
                    box[k, d] = lo
                if hi > box[k, 3 + d]:
                    box[k, 3 + d] = hi
    for k in range(width - 1, 0, -1):
        for d in range(3):
            box[k, d] = min(box[2 * k, d], box[2 * k + 1, d])
            box[k, 3 + d] = max(box[2 * k, 3 + d], box[2 * k + 1, 3 + d])
        end[k] = max(end[2 * k], end[2 * k + 1])
    stack = np.empty(64, dtype=np.int64)
    cap = out.shape[0]
    m = 0
    for a in range(n):
        i = order[a]
        xi, yi, zi, ri = xs[a, 0], xs[a, 1], xs[a, 2], xs[a, 3]
        stack[0] = 1
        top = 1
        while top > 0:
            top -= 1
            k = stack[top]
            if end[k] <= a + 1:
                continue
            if (xi + ri < box[k, 0] or xi - ri > box[k, 3] or yi + ri < box[k, 1] or yi - ri > box[k, 4]
                    or zi + ri < box[k, 2] or zi - ri > box[k, 5]):
                continue
            if k < width:
                stack[top] = 2 * k
                stack[top + 1] = 2 * k + 1
                top += 2
                continue
            b0 = max((k - width) * LEAF, a + 1)
            for b in range(b0, end[k]):
                dx = xs[b, 0] - xi
                dy = xs[b, 1] - yi
                dz = xs[b, 2] - zi
                t = ri + xs[b, 3]
                if dx * dx + dy * dy + dz * dz <= t * t:
                    j = order[b]
                    if i >= n_owned and j >= n_owned:
                        continue
                    if m < cap:
                        out[m, 0] = min(i, j)
                        out[m, 1] = max(i, j)
                    m += 1
    return m


class BoundingVolumeTree(SearchStrategy):
    """A bounding-volume tree over the bodies' spheres, each body queried against it: O(n log n), robust to
    wide size spreads."""
    name = "tree"
    complexity = "O(n log n)"

    def _find(self, x, r, n_owned, out):
        return _tree_pairs(x, r, n_owned, out)

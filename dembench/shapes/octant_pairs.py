"""`yan2010` on poly-ellipsoids: the paper code's octant-pair method (its Ellip3d poly-ellipsoid contact,
the "minor modifications" of an ellipsoid method that Peters et al. 2009 propose).

1. Bounding boxes. Each body's box [-a-, a+] x [-b-, b+] x [-c-, c+] in its octant frame, seen from the
   other's frame: the pair is apart when one box lies wholly beyond a face of the other (the paper code
   tests the 8 corners; a box's extreme along an axis is at a corner, so its interval says the same).
2. The 64 octant sub-box pairs (each octant's box, e.g. [0, a+] x [-b-, 0] x [0, c+]), in the paper code's
   order (PAPER_OCTANT_ORDER for body 1, and within it for body 2), pruned by the same test.
3. Each surviving pair: the two full ellipsoids of those octants (centred on the octant origins) through
   yan2010 (shapes/yan2010.py: two sextics, the deepest point of each surface inside the other). The
   pair is accepted when each deepest point lies in its own octant (closed: a point on an octant plane
   belongs to both sides); the first accepted pair is the contact, with its depth, normal, point and the
   Hertz radius of those two octant ellipsoids at their points.
A pair none of whose surviving octant pairs is accepted is apart by this definition, even if the bodies
overlap (the deepest points of the full octant ellipsoids may fall outside their octants near an octant
plane): the method's own misses, which the studies count against `support`. Cost: one to 64 pairs of
sextics (each ~5 us) per candidate pair.
"""
import numpy as np
from numba import njit

from .polyellipsoid import octant_semi_axes
from .yan2010 import DOUBLE, yan2010_pair

# the paper code's octants 1..8, (+++), (-++), (--+), (+-+), (++-), (-+-), (---), (+--), as our octant codes
# (bit k set: negative along axis k)
PAPER_OCTANT_ORDER = (0, 1, 3, 2, 4, 5, 7, 6)


@njit(cache=True, inline="always")
def _box(ax6, code):
    """(lo, hi) corners of a body's box in its octant frame: the whole box for code -1, else octant code's."""
    if code < 0:
        return (-ax6[1], -ax6[3], -ax6[5]), (ax6[0], ax6[2], ax6[4])
    lo = (-ax6[1] if code & 1 else 0.0, -ax6[3] if code & 2 else 0.0, -ax6[5] if code & 4 else 0.0)
    hi = (0.0 if code & 1 else ax6[0], 0.0 if code & 2 else ax6[2], 0.0 if code & 4 else ax6[4])
    return lo, hi


@njit(cache=True, inline="always")
def _beyond_a_face(Rr, t0, t1, t2, lo_b, hi_b, lo_a, hi_a):
    """Whether box b ([lo_b, hi_b] in its frame, seen in frame a through y_a = t + Rr y_b) lies wholly
    beyond one face of box a ([lo_a, hi_a])."""
    t = (t0, t1, t2)
    for k in range(3):
        mn = t[k]
        mx = t[k]
        for j in range(3):
            p = Rr[k, j] * lo_b[j]
            q = Rr[k, j] * hi_b[j]
            if p < q:
                mn += p
                mx += q
            else:
                mn += q
                mx += p
        if mn >= hi_a[k] or mx <= lo_a[k]:
            return True
    return False


@njit(cache=True, inline="always")
def _in_octant(M, vx, vy, vz, code):
    """Whether world offset v from a body's octant origin lies in its octant `code` (closed)."""
    for k in range(3):
        s = M[0, k] * vx + M[1, k] * vy + M[2, k] * vz
        if (code >> k) & 1:
            if s > 0.0:
                return False
        elif s < 0.0:
            return False
    return True


@njit(cache=True)
def poly_octant_pair(o1, M1, ax1, o2, M2, ax2, scale, ws, paper_thresholds):
    """Resolve two bodies by octant origins o (3,) m, octant frames M (3,3) (world <- octant) and six
    semi-axes ax (6,) m each (an ellipsoid has equal pairs, a sphere six equal values); scale (m): the
    pair's size; ws: make_workspace() (A1, A2 hold the relative rotations, ax1w, ax2w the octants'
    semi-axes: yan2010 in double precision leaves them alone). Returns (depth m, nx, ny, nz, px, py, pz,
    R* m, octant 1, octant 2, octant pairs solved, ok): depth 0 when apart (octants -1); ok False when
    no octant pair was accepted and a root finder failed on one (the answer is unknown, not apart)."""
    Rr, Rt, e1, e2 = ws.A1, ws.A2, ws.ax1w, ws.ax2w
    for i in range(3):                        # Rr = M1^T M2: body 2's frame seen from body 1's; Rt its inverse
        for j in range(3):
            v = M1[0, i] * M2[0, j] + M1[1, i] * M2[1, j] + M1[2, i] * M2[2, j]
            Rr[i, j] = v
            Rt[j, i] = v
    dx, dy, dz = o2[0] - o1[0], o2[1] - o1[1], o2[2] - o1[2]
    t0 = M1[0, 0] * dx + M1[1, 0] * dy + M1[2, 0] * dz      # o2 in body 1's frame
    t1 = M1[0, 1] * dx + M1[1, 1] * dy + M1[2, 1] * dz
    t2 = M1[0, 2] * dx + M1[1, 2] * dy + M1[2, 2] * dz
    u0 = -(M2[0, 0] * dx + M2[1, 0] * dy + M2[2, 0] * dz)   # o1 in body 2's frame
    u1 = -(M2[0, 1] * dx + M2[1, 1] * dy + M2[2, 1] * dz)
    u2 = -(M2[0, 2] * dx + M2[1, 2] * dy + M2[2, 2] * dz)
    lo1, hi1 = _box(ax1, -1)
    lo2, hi2 = _box(ax2, -1)
    if _beyond_a_face(Rr, t0, t1, t2, lo2, hi2, lo1, hi1) or _beyond_a_face(Rt, u0, u1, u2, lo1, hi1, lo2, hi2):
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1, -1, 0, True
    solved = 0
    failed = False
    for a in PAPER_OCTANT_ORDER:
        lo1, hi1 = _box(ax1, a)
        for b in PAPER_OCTANT_ORDER:
            lo2, hi2 = _box(ax2, b)
            if _beyond_a_face(Rr, t0, t1, t2, lo2, hi2, lo1, hi1) or \
                    _beyond_a_face(Rt, u0, u1, u2, lo1, hi1, lo2, hi2):
                continue
            octant_semi_axes(ax1, a, e1)
            octant_semi_axes(ax2, b, e2)
            solved += 1
            dep, nx, ny, nz, px, py, pz, rs, ok = yan2010_pair(o1, M1, e1, o2, M2, e2, scale, ws, paper_thresholds, np.int64(DOUBLE))
            if not ok:
                failed = True
                continue
            if dep <= 0.0:
                continue
            # yan2010_pair leaves the deepest points in its scaled frame centred on o1: p1 = ws.p1 (on
            # surface 1), p2 = ws.y2 (on surface 2), o2 - o1 = ws.d; scaling keeps the signs
            p1, p2, d = ws.p1, ws.y2, ws.d
            if _in_octant(M1, p1[0], p1[1], p1[2], a) and \
                    _in_octant(M2, p2[0] - d[0], p2[1] - d[1], p2[2] - d[2], b):
                return dep, nx, ny, nz, px, py, pz, rs, a, b, solved, True
    return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1, -1, solved, not failed

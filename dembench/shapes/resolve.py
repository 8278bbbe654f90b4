"""Contact resolution kernels over candidate pairs and walls for scenes with non-spherical bodies (private:
shapes/driver.py runs them).

Sphere-sphere pairs take the analytic path; any other pair the resolver's family: yan2010 (for a pair with
a poly-ellipsoid, the paper code's octant pairs, octant_pairs.py) or support (poly-ellipsoids: their own
support kernel), run as the resolver's table entry says (shapes/resolvers.py: precision, few, compensated, warm). Frames and quadrics are built once per
call per body, the scratch space once per call.
"""
import math

import numpy as np
from numba import njit

from ..particles import POLY_ELLIPSOID, SPHERE
from ..quaternion import to_matrix
from .ellipsoid import make_workspace, quadric
from .polyellipsoid import poly_plane_support, poly_support_pair
from .octant_pairs import poly_octant_pair
from .resolvers import SUPPORT, YAN2010
from .support import support_pair
from .yan2010 import DOUBLE, yan2010_pair
from .sphere import sphere_rows


@njit(cache=True)
def body_frames_into(q, axes, R, A, Q):
    """Fill rotation matrices R (n,3,3), quadrics A = R diag(a^-2) R^T (m^-2) and their inverses
    Q = R diag(a^2) R^T (m^2) of every body (ellipsoid semi-axes axes[:, 0::2])."""
    for i in range(q.shape[0]):
        to_matrix(q[i], R[i])
        a, b, c = axes[i, 0], axes[i, 2], axes[i, 4]
        quadric(R[i], a, b, c, A[i])
        quadric(R[i], 1.0 / a, 1.0 / b, 1.0 / c, Q[i])


@njit(cache=True)
def shape_frames_into(x, R, shape_q, shape_offset, M, o):
    """Fill octant frames M = R S (n,3,3) (world <- shape frame; S from shape_q) and shape origins
    o = x + R shape_offset (n,3), m: where each body's geometry sits in the world."""
    S = np.empty((3, 3))
    for i in range(x.shape[0]):
        to_matrix(shape_q[i], S)
        for a in range(3):
            o[i, a] = x[i, a] + R[i, a, 0] * shape_offset[i, 0] + R[i, a, 1] * shape_offset[i, 1] \
                + R[i, a, 2] * shape_offset[i, 2]
            for b in range(3):
                M[i, a, b] = R[i, a, 0] * S[0, b] + R[i, a, 1] * S[1, b] + R[i, a, 2] * S[2, b]


def body_frames(q, axes):
    """(R, A, Q) of body_frames_into, freshly allocated (n,3,3) each."""
    n = q.shape[0]
    R, A, Q = np.empty((n, 3, 3)), np.empty((n, 3, 3)), np.empty((n, 3, 3))
    body_frames_into(q, axes, R, A, Q)
    return R, A, Q


def shape_frames(x, R, shape_q, shape_offset):
    """(M, o) of shape_frames_into, freshly allocated."""
    n = x.shape[0]
    M, o = np.empty((n, 3, 3)), np.empty((n, 3))
    shape_frames_into(x, R, shape_q, shape_offset, M, o)
    return M, o


@njit(cache=True, inline="always")
def _warm_normal(prev_i, prev_j, prev_n, prev_count, p, i, j, warm):
    """Advance the merge pointer p over last step's sorted contacts to pair (i, j); warm (3,) gets its
    normal, or zeros if (i, j) was not in contact. Returns the new pointer."""
    while p < prev_count and (prev_i[p] < i or (prev_i[p] == i and prev_j[p] < j)):
        p += 1
    if p < prev_count and prev_i[p] == i and prev_j[p] == j:
        warm[0], warm[1], warm[2] = prev_n[p, 0], prev_n[p, 1], prev_n[p, 2]
    else:
        warm[0] = warm[1] = warm[2] = 0.0
    return p


@njit(cache=True)
def _resolve_bodies(x, kind, axes, r_bound, R, A, Q, M, o, pairs, family, precision, few, compensated, warm_start,
                    paper_thresholds, prev_i, prev_j, prev_n, prev_count, ci, cj, depth, normal, point, radius, octant):
    """Resolve candidate pairs (m,2) sorted by (i, j); touching ones go to the contact arrays, in pair
    order (octant: a poly-ellipsoid pair's octants, 8 * body i's + body j's; else 0). The previous step's
    contacts (prev_i, prev_j sorted the same way, their normals prev_n) warm-start the support resolver
    (a merge walk finds each pair's last normal) when warm_start. Returns (their count,
    fallbacks, dropped): an ellipsoid pair none of whose support starts converges is resolved by yan2010
    instead, and one whose yan2010 root finder fails by support (fallbacks: pairs resolved by the other
    method; a poly-ellipsoid pair under yan2010 likewise); a pair neither method resolves, or a
    poly-ellipsoid pair none of whose support starts converges under support, is left out of the contacts
    (dropped)."""
    ws = make_workspace()
    ax1 = np.empty(3)
    ax2 = np.empty(3)
    warm = np.zeros(3)
    u = np.empty(3)
    c = 0
    p = 0
    fallbacks = 0
    dropped = 0
    for k in range(pairs.shape[0]):
        i, j = pairs[k, 0], pairs[k, 1]
        if kind[i] == SPHERE and kind[j] == SPHERE:
            dep, nx, ny, nz, px, py, pz, rs = sphere_rows(x, r_bound, i, j)
            if dep <= 0.0 or rs == 0.0:
                continue
            code = 0
        elif kind[i] == POLY_ELLIPSOID or kind[j] == POLY_ELLIPSOID:
            scale = max(r_bound[i], r_bound[j])
            ok = False
            if family == YAN2010:
                res = poly_octant_pair(o[i], M[i], axes[i], o[j], M[j], axes[j], scale, ws, paper_thresholds)
                dep, nx, ny, nz, px, py, pz, rs, ok = res[0], res[1], res[2], res[3], res[4], res[5], res[6], \
                    res[7], res[11]
                code = 8 * res[8] + res[9]
            if not ok:                            # support, or yan2010's root finder failed: support answers
                p = _warm_normal(prev_i, prev_j, prev_n, prev_count if warm_start else 0, p, i, j, warm)
                out = poly_support_pair(o[i], M[i], axes[i], o[j], M[j], axes[j], scale, warm, u, ws, few,
                                        compensated)
                dep, nx, ny, nz, px, py, pz, rs, ok = out[0], out[1], out[2], out[3], out[4], out[5], out[6], \
                    out[7], out[10]
                code = 8 * out[8] + out[9]
                if not ok:
                    dropped += 1
                    continue
                if family == YAN2010:
                    fallbacks += 1
            if dep <= 0.0 or not math.isfinite(rs):
                continue
        else:                                     # ellipsoids (a sphere among them as one with equal axes)
            scale = max(r_bound[i], r_bound[j])
            ax1[0], ax1[1], ax1[2] = axes[i, 0], axes[i, 2], axes[i, 4]
            ax2[0], ax2[1], ax2[2] = axes[j, 0], axes[j, 2], axes[j, 4]
            ok = False
            if family != SUPPORT:
                dep, nx, ny, nz, px, py, pz, rs, ok = yan2010_pair(x[i], R[i], ax1, x[j], R[j], ax2, scale, ws,
                                                                   paper_thresholds, np.int64(precision))
            if not ok:                            # support, or yan2010's root finder failed: support answers
                if family == SUPPORT:
                    p = _warm_normal(prev_i, prev_j, prev_n, prev_count if warm_start else 0, p, i, j, warm)
                    iters, full = np.int64(3 if few else 30), compensated
                else:
                    warm[0] = warm[1] = warm[2] = 0.0
                    iters, full = np.int64(30), np.bool_(True)
                # the one inlined copy of support_pair (called, it costs 1.8x per pair: its array arguments)
                dep, nx, ny, nz, px, py, pz, rs, ok = support_pair(x[i], R[i], ax1, Q[i], A[i], x[j], R[j], ax2,
                                                                   Q[j], A[j], scale, warm, u, ws, iters, full)
                if ok and family != SUPPORT:
                    fallbacks += 1
                elif not ok and family == SUPPORT:          # no support start converged: yan2010 answers
                    dep, nx, ny, nz, px, py, pz, rs, ok = yan2010_pair(x[i], R[i], ax1, x[j], R[j], ax2, scale, ws,
                                                                       np.bool_(False), np.int64(DOUBLE))
                    fallbacks += 1 if ok else 0
                if not ok:
                    dropped += 1
                    continue
            if dep <= 0.0 or not math.isfinite(rs):
                continue
            code = 0
        ci[c] = i
        cj[c] = j
        depth[c] = dep
        normal[c, 0], normal[c, 1], normal[c, 2] = nx, ny, nz
        point[c, 0], point[c, 1], point[c, 2] = px, py, pz
        radius[c] = rs
        octant[c] = code
        c += 1
    return c, fallbacks, dropped


@njit(cache=True)
def _resolve_walls(x, kind, axes, r_bound, M, o, rows, n_rows, wn, wd, ci, cj, depth, normal, point, radius, octant):
    """Contacts with walls (inward normals wn (k,3), offsets wd (k,)) of the bodies rows[:n_rows]: spheres
    analytically, ellipsoids and poly-ellipsoids by the support point of the octant facing the wall
    (an ellipsoid's octants are all alike; octant: that octant, 0 for spheres). Returns the count."""
    ws = make_workspace()
    c = 0
    for k in range(n_rows):
        i = rows[k]
        for w in range(wn.shape[0]):
            nx, ny, nz = wn[w, 0], wn[w, 1], wn[w, 2]
            if kind[i] == SPHERE:
                gap = nx * x[i, 0] + ny * x[i, 1] + nz * x[i, 2] - wd[w]
                dep = r_bound[i] - gap
                if dep <= 0.0:
                    continue
                s = r_bound[i] - 0.5 * dep
                px, py, pz = x[i, 0] - s * nx, x[i, 1] - s * ny, x[i, 2] - s * nz
                rs = r_bound[i]
                code = 0
            else:
                gap = nx * x[i, 0] + ny * x[i, 1] + nz * x[i, 2] - wd[w]
                if gap >= r_bound[i]:
                    continue
                dep, sx, sy, sz, rs, code = poly_plane_support(o[i], M[i], axes[i], nx, ny, nz, wd[w], ws)
                if dep <= 0.0:
                    continue
                px, py, pz = sx + 0.5 * dep * nx, sy + 0.5 * dep * ny, sz + 0.5 * dep * nz
            ci[c] = i
            cj[c] = w
            depth[c] = dep
            normal[c, 0], normal[c, 1], normal[c, 2] = -nx, -ny, -nz
            point[c, 0], point[c, 1], point[c, 2] = px, py, pz
            radius[c] = rs
            octant[c] = code
            c += 1
    return c

"""Ellipsoid contact geometry: the paper's `yan2010` resolver, curvature radii, and the plane support point.

An ellipsoid of semi-axes (a, b, c) about centre c with orientation R is f(x) = (x-c)^T A (x-c) - 1 <= 0,
A = R diag(a^-2, b^-2, c^-2) R^T.

yan2010 (Yan, Regueiro & Sture 2010, Eng. Comput. 27(4)): the point of surface 2 deepest inside body 1
minimises f1 subject to f2 = 0. The Lagrange condition (A1 + l A2) x = l A2 (c2 - c1) (origin at c1)
gives x(l) = l adj(A1 + l A2) A2 (c2 - c1) / det(A1 + l A2); putting it into f2 = 0 and clearing the
determinant gives a sextic in l whose real roots (companion-matrix eigenvalues, `polyroots.py`) are all
the stationary points. The root with f2(x) = 0 and the least f1 < 0 is the deepest point p2; the same with
the bodies swapped gives p1. Depth |p1 - p2|, normal (p1 - p2)/|p1 - p2| (from body 1 to body 2), contact
point their midpoint. Unlike the paper's code, everything is computed in a frame centred on one body and
scaled by the pair's largest semi-axis, with relative tolerances, and each point is polished by Newton
steps on the Lagrange system (the roots of a sextic carry relative error ~1e-12, the points then ~1e-16).
Cost: two sextics (~2-4 us per candidate pair). Touching is decided by f1 < 0 at the deepest point.

Effective Hertz radius: the sum of the two surfaces' curvature tensors P A P / |A (x - c)| (P the
projector on the contact plane) has eigenvalues k1, k2 in that plane (the relative principal curvatures);
R* is the radius for which 4/3 E* sqrt(R*) delta^1.5 is the exact elliptical Hertz force (hertz.py):
the Gaussian mean 1/sqrt(k1 k2) times a factor of k1/k2 (r1 r2 / (r1 + r2) for spheres).
"""
import math

import numpy as np
from numba import njit

from .hertz import TABLE, hertz_radius
from .polyroots import real_roots

PAPER_F_TOL = 1e-12          # the paper code's absolute |f2| < EPS test (paper_thresholds option only)
PAPER_MIN_REL_OVERLAP = 1e-6
PAPER_OVERLAP_QUANTUM = 1e-8  # m


@njit(cache=True, inline="always")
def quadric(R, a, b, c, A):
    """A (3,3) = R diag(a^-2, b^-2, c^-2) R^T."""
    ia, ib, ic = 1.0 / (a * a), 1.0 / (b * b), 1.0 / (c * c)
    for i in range(3):
        for j in range(i, 3):
            v = R[i, 0] * R[j, 0] * ia + R[i, 1] * R[j, 1] * ib + R[i, 2] * R[j, 2] * ic
            A[i, j] = v
            A[j, i] = v


@njit(cache=True, inline="always")
def _lin2(p, q, r, s, t, u, v, w):
    """Coefficients of (p + q l)(r + s l) - (t + u l)(v + w l) in l: (c0, c1, c2)."""
    return p * r - t * v, p * s + q * r - t * w - u * v, q * s - u * w


@njit(cache=True)
def sextic(P, Q, d, coef, adj, D, G):
    """Coefficients (ascending, coef (7,)) of the sextic whose roots l make x(l) stationary, for the
    problem min x^T P x s.t. (x-d)^T Q (x-d) = 1 (origin at body 1). Also fills adj (3,3,3): the
    coefficients of adj(P + l Q) (quadratic in l), D (4,): det(P + l Q), G (3,4): N - D d with
    N = l adj(P + l Q) Q d, so that x(l) - d = G(l) / D(l)."""
    # cofactors of the symmetric M = P + l Q
    c = _lin2(P[1, 1], Q[1, 1], P[2, 2], Q[2, 2], P[1, 2], Q[1, 2], P[1, 2], Q[1, 2])
    adj[0, 0, 0], adj[0, 0, 1], adj[0, 0, 2] = c
    c = _lin2(P[0, 0], Q[0, 0], P[2, 2], Q[2, 2], P[0, 2], Q[0, 2], P[0, 2], Q[0, 2])
    adj[1, 1, 0], adj[1, 1, 1], adj[1, 1, 2] = c
    c = _lin2(P[0, 0], Q[0, 0], P[1, 1], Q[1, 1], P[0, 1], Q[0, 1], P[0, 1], Q[0, 1])
    adj[2, 2, 0], adj[2, 2, 1], adj[2, 2, 2] = c
    c = _lin2(P[0, 2], Q[0, 2], P[1, 2], Q[1, 2], P[0, 1], Q[0, 1], P[2, 2], Q[2, 2])
    adj[0, 1, 0], adj[0, 1, 1], adj[0, 1, 2] = c
    c = _lin2(P[0, 1], Q[0, 1], P[1, 2], Q[1, 2], P[0, 2], Q[0, 2], P[1, 1], Q[1, 1])
    adj[0, 2, 0], adj[0, 2, 1], adj[0, 2, 2] = c
    c = _lin2(P[0, 1], Q[0, 1], P[0, 2], Q[0, 2], P[0, 0], Q[0, 0], P[1, 2], Q[1, 2])
    adj[1, 2, 0], adj[1, 2, 1], adj[1, 2, 2] = c
    for k in range(3):
        adj[1, 0, k] = adj[0, 1, k]
        adj[2, 0, k] = adj[0, 2, k]
        adj[2, 1, k] = adj[1, 2, k]
    for k in range(4):
        D[k] = 0.0
    for j in range(3):
        p, q = P[0, j], Q[0, j]
        D[0] += p * adj[0, j, 0]
        D[1] += p * adj[0, j, 1] + q * adj[0, j, 0]
        D[2] += p * adj[0, j, 2] + q * adj[0, j, 1]
        D[3] += q * adj[0, j, 2]
    b0 = Q[0, 0] * d[0] + Q[0, 1] * d[1] + Q[0, 2] * d[2]
    b1 = Q[1, 0] * d[0] + Q[1, 1] * d[1] + Q[1, 2] * d[2]
    b2 = Q[2, 0] * d[0] + Q[2, 1] * d[1] + Q[2, 2] * d[2]
    for i in range(3):
        G[i, 0] = -D[0] * d[i]
        for k in range(3):
            G[i, k + 1] = adj[i, 0, k] * b0 + adj[i, 1, k] * b1 + adj[i, 2, k] * b2 - D[k + 1] * d[i]
    for k in range(7):
        coef[k] = 0.0
    for i in range(3):
        for j in range(3):
            qij = Q[i, j]
            for u in range(4):
                gu = G[i, u] * qij
                for v in range(4):
                    coef[u + v] += gu * G[j, v]
    for u in range(4):
        for v in range(4):
            coef[u + v] -= D[u] * D[v]


@njit(cache=True, inline="always")
def _two_sum(a, b):
    """s + e == a + b exactly (Knuth)."""
    s = a + b
    bb = s - a
    return s, (a - (s - bb)) + (b - bb)


@njit(cache=True, inline="always")
def _two_prod(a, b):
    """p + e == a * b exactly (Dekker's splitting; no FMA needed)."""
    p = a * b
    c = 134217729.0 * a
    ah = c - (c - a)
    al = a - ah
    c = 134217729.0 * b
    bh = c - (c - b)
    bl = b - bh
    return p, ((ah * bh - p) + ah * bl + al * bh) + al * bl


@njit(cache=True)
def ellipsoid_value_compensated(R, inv_ax, y, d):
    """sum_k (inv_ax_k r_k . (y - d))^2 - 1, r_k the body axes (columns of R), in compensated
    (double-double) arithmetic in the body frame. Where it cancels to ~0 on the surface it is still
    accurate to ~1e-16 |y| |grad f|, even for disks and needles whose world quadric A has entries
    (a/c)^2 apart, so the Newton polish fixes a surface point to the last bit."""
    e0, l0 = _two_sum(y[0], -d[0])
    e1, l1 = _two_sum(y[1], -d[1])
    e2, l2 = _two_sum(y[2], -d[2])
    e = (e0, e1, e2)
    el = (l0, l1, l2)
    hi, lo = -1.0, 0.0
    for k in range(3):
        th, tl = 0.0, 0.0               # t = s_k r_k . e as a double-double
        for i in range(3):
            rs = R[i, k] * inv_ax[k]
            p, pe = _two_prod(rs, e[i])
            th, err = _two_sum(th, p)
            tl += err + pe + rs * el[i]
        p, pe = _two_prod(th, th)
        hi, err = _two_sum(hi, p)
        lo += err + pe + 2.0 * th * tl
    return hi + lo


@njit(cache=True, inline="always")
def _support_dd(R, ax, u):
    """h(u) = sqrt(sum_k (ax_k r_k . u)^2) as a double-double (hi, lo)."""
    hi, lo = 0.0, 0.0
    for k in range(3):
        th, tl = 0.0, 0.0
        for i in range(3):
            p, pe = _two_prod(R[i, k] * ax[k], u[i])
            th, err = _two_sum(th, p)
            tl += err + pe
        p, pe = _two_prod(th, th)
        hi, err = _two_sum(hi, p)
        lo += err + pe + 2.0 * th * tl
    r = math.sqrt(hi)
    return r, (hi - r * r + lo) / (2.0 * r)


@njit(cache=True, inline="always")
def support_overlap_compensated(R1, ax1, R2, ax2, d, u):
    """h1(u) + h2(u) - u . d in compensated arithmetic (ax: scaled semi-axes), for the final depth: at
    the minimiser it is insensitive to u, so its accuracy is that of this sum of O(1) terms."""
    h1, l1 = _support_dd(R1, ax1, u)
    h2, l2 = _support_dd(R2, ax2, u)
    hi, lo = _two_sum(h1, h2)
    lo += l1 + l2
    for i in range(3):
        p, pe = _two_prod(u[i], d[i])
        hi, err = _two_sum(hi, -p)
        lo += err - pe
    return hi + lo


@njit(cache=True, inline="always")
def _pow2_scale(size):
    """The power of two at or above `size` (m): scaling by it is exact in binary floating point."""
    return 2.0 ** math.ceil(math.log2(size))


@njit(cache=True)
def _solve4(J, r, out):
    """Solve the 4x4 system J out = r by Gaussian elimination with partial pivoting (J, r destroyed).
    Returns False when J is singular."""
    for col in range(4):
        piv = col
        for row in range(col + 1, 4):
            if abs(J[row, col]) > abs(J[piv, col]):
                piv = row
        if J[piv, col] == 0.0:
            return False
        if piv != col:
            for k in range(4):
                J[col, k], J[piv, k] = J[piv, k], J[col, k]
            r[col], r[piv] = r[piv], r[col]
        for row in range(col + 1, 4):
            f = J[row, col] / J[col, col]
            for k in range(col, 4):
                J[row, k] -= f * J[col, k]
            r[row] -= f * r[col]
    for row in range(3, -1, -1):
        s = r[row]
        for k in range(row + 1, 4):
            s -= J[row, k] * out[k]
        out[row] = s / J[row, row]
    return True


@njit(cache=True)
def lagrange_newton(P, Q, d, Rq, sq, y, lam, iters, J, r, step):
    """Newton steps on  P y + lam Q (y - d) = 0,  ((y-d)^T Q (y-d) - 1)/2 = 0  from (y, lam); y (3,) is
    updated in place. Rq, sq: the constraint body's axes and inverse scaled semi-axes (Q = Rq diag(sq^2)
    Rq^T), for the compensated constraint residual. Returns (lam, residual of the last iterate, ok)."""
    res = 0.0
    for _ in range(iters):
        e0, e1, e2 = y[0] - d[0], y[1] - d[1], y[2] - d[2]
        for i in range(3):
            qe = Q[i, 0] * e0 + Q[i, 1] * e1 + Q[i, 2] * e2
            r[i] = -(P[i, 0] * y[0] + P[i, 1] * y[1] + P[i, 2] * y[2] + lam * qe)
            J[i, 3] = qe
            J[3, i] = qe
            for j in range(3):
                J[i, j] = P[i, j] + lam * Q[i, j]
        J[3, 3] = 0.0
        r[3] = -0.5 * ellipsoid_value_compensated(Rq, sq, y, d)
        res = abs(r[0]) + abs(r[1]) + abs(r[2]) + abs(r[3])
        if not _solve4(J, r, step):
            return lam, res, False
        y[0] += step[0]
        y[1] += step[1]
        y[2] += step[2]
        lam += step[3]
        if abs(step[0]) + abs(step[1]) + abs(step[2]) < 1e-19:
            break
    return lam, res, True


@njit(cache=True, inline="always")
def deepest_point(P, Q, d, Rq, sq, y, ws, paper_thresholds):
    """Point y (3,) on {(y-d)^T Q (y-d) = 1} with the least y^T P y - 1 among the sextic's stationary
    points, in a scaled frame centred on body 1. Returns (f1 at y, lam, found); found is False when no
    stationary point lies inside body 1 (f1 < 0). ws: `make_workspace()`."""
    coef, adj, D, G, roots, work, wr, wi, J, r, step, yt = ws[:12]
    sextic(P, Q, d, coef, adj, D, G)
    count = real_roots(coef, roots, work, wr, wi)
    best, best_lam, found = 0.0, 0.0, False
    dscale = abs(D[0]) + abs(D[1]) + abs(D[2]) + abs(D[3])
    for k in range(count):
        lam = roots[k]
        det = D[0] + lam * (D[1] + lam * (D[2] + lam * D[3]))
        if abs(det) <= 1e-13 * dscale * (1.0 + abs(lam) ** 3):
            continue
        for i in range(3):
            g = G[i, 0] + lam * (G[i, 1] + lam * (G[i, 2] + lam * G[i, 3]))
            yt[i] = d[i] + g / det
        e0, e1, e2 = yt[0] - d[0], yt[1] - d[1], yt[2] - d[2]
        f2 = (e0 * (Q[0, 0] * e0 + Q[0, 1] * e1 + Q[0, 2] * e2) + e1 * (Q[1, 0] * e0 + Q[1, 1] * e1 + Q[1, 2] * e2)
              + e2 * (Q[2, 0] * e0 + Q[2, 1] * e1 + Q[2, 2] * e2)) - 1.0
        if abs(f2) > (PAPER_F_TOL if paper_thresholds else 1e-6):
            continue
        f1 = (yt[0] * (P[0, 0] * yt[0] + P[0, 1] * yt[1] + P[0, 2] * yt[2])
              + yt[1] * (P[1, 0] * yt[0] + P[1, 1] * yt[1] + P[1, 2] * yt[2])
              + yt[2] * (P[2, 0] * yt[0] + P[2, 1] * yt[1] + P[2, 2] * yt[2])) - 1.0
        if f1 < best:
            best, best_lam, found = f1, lam, True
            y[0], y[1], y[2] = yt[0], yt[1], yt[2]
    if found and not paper_thresholds:
        lam, _, ok = lagrange_newton(P, Q, d, Rq, sq, y, best_lam, 4, J, r, step)
        best_lam = lam
        best = (y[0] * (P[0, 0] * y[0] + P[0, 1] * y[1] + P[0, 2] * y[2])
                + y[1] * (P[1, 0] * y[0] + P[1, 1] * y[1] + P[1, 2] * y[2])
                + y[2] * (P[2, 0] * y[0] + P[2, 1] * y[1] + P[2, 2] * y[2])) - 1.0
        found = best < 0.0
    return best, best_lam, found


@njit(cache=True)
def make_workspace():
    """Scratch arrays for ellipsoid kernels, allocated once per kernel call (never per pair):
    (coef, adj, D, G, roots, work, wr, wi, J, r, step, yt,   -- deepest_point
     P, Q, d, dm, y1, y2, p1, C,                              -- yan2010_pair, plane_support
     s1, s2, A1, A2)                                          -- yan2010_pair, support_pair"""
    return (np.empty(7), np.empty((3, 3, 3)), np.empty(4), np.empty((3, 4)), np.empty(6), np.empty((6, 6)),
            np.empty(6), np.empty(6), np.empty((4, 4)), np.empty(4), np.empty(4), np.empty(3),
            np.empty((3, 3)), np.empty((3, 3)), np.empty(3), np.empty(3), np.empty(3), np.empty(3),
            np.empty(3), np.empty((3, 3)), np.empty(3), np.empty(3), np.empty((3, 3)), np.empty((3, 3)))


@njit(cache=True, inline="always")
def _add_curvature(C, A, x, cx, cy, cz, nx, ny, nz):
    """C += P A P / |A (x - c)| with P = I - n n^T: the curvature tensor of surface f = 0 at x."""
    gx = A[0, 0] * (x[0] - cx) + A[0, 1] * (x[1] - cy) + A[0, 2] * (x[2] - cz)
    gy = A[1, 0] * (x[0] - cx) + A[1, 1] * (x[1] - cy) + A[1, 2] * (x[2] - cz)
    gz = A[2, 0] * (x[0] - cx) + A[2, 1] * (x[1] - cy) + A[2, 2] * (x[2] - cz)
    g = math.sqrt(gx * gx + gy * gy + gz * gz)
    # P A P = A - n (n^T A) - (A n) n^T + (n^T A n) n n^T
    an0 = A[0, 0] * nx + A[0, 1] * ny + A[0, 2] * nz
    an1 = A[1, 0] * nx + A[1, 1] * ny + A[1, 2] * nz
    an2 = A[2, 0] * nx + A[2, 1] * ny + A[2, 2] * nz
    nan = nx * an0 + ny * an1 + nz * an2
    n = (nx, ny, nz)
    an = (an0, an1, an2)
    for i in range(3):
        for j in range(3):
            C[i, j] += (A[i, j] - n[i] * an[j] - an[i] * n[j] + nan * n[i] * n[j]) / g


@njit(cache=True, inline="always")
def contact_radius(C):
    """Hertz R* (hertz.py) from the tangent-plane eigenvalues k1, k2 of the curvature tensor C (3,3):
    k1 + k2 = tr C, k1 k2 = ((tr C)^2 - tr C^2) / 2 (the third eigenvalue, along the normal, is 0)."""
    tr = C[0, 0] + C[1, 1] + C[2, 2]
    tr2 = 0.0
    for i in range(3):
        for j in range(3):
            tr2 += C[i, j] * C[j, i]
    prod = 0.5 * (tr * tr - tr2)
    disc = math.sqrt(max(0.25 * tr * tr - prod, 0.0))
    return hertz_radius(0.5 * tr + disc, 0.5 * tr - disc, TABLE)


@njit(cache=True, inline="always")
def yan2010_pair(x1, R1, ax1, x2, R2, ax2, scale, ws, paper_thresholds):
    """Resolve bodies 1, 2 (centres x (3,), orientations R (3,3), semi-axes ax (3,), m); scale (m): the
    pair's largest semi-axis. Returns (depth m, nx, ny, nz, px, py, pz, R* m); depth <= 0 when apart.
    y2: the point on surface 2 (frame of body 1), y1: on surface 1 (frame of body 2), scaled."""
    P, Q, d, dm, y1, y2, p1, C = ws[12], ws[13], ws[14], ws[15], ws[16], ws[17], ws[18], ws[19]
    s1, s2 = ws[20], ws[21]
    scale = _pow2_scale(scale)
    for k in range(3):
        s1[k] = scale / ax1[k]
        s2[k] = scale / ax2[k]
    quadric(R1, ax1[0] / scale, ax1[1] / scale, ax1[2] / scale, P)
    quadric(R2, ax2[0] / scale, ax2[1] / scale, ax2[2] / scale, Q)
    for i in range(3):
        d[i] = (x2[i] - x1[i]) / scale
        dm[i] = -d[i]
    _, _, ok2 = deepest_point(P, Q, d, R2, s2, y2, ws, paper_thresholds)
    if not ok2:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    _, _, ok1 = deepest_point(Q, P, dm, R1, s1, y1, ws, paper_thresholds)
    if not ok1:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    # p1 - p2 in the frame of body 1: (d + y1) - y2, all O(1): no cancellation of large coordinates
    ex, ey, ez = d[0] + y1[0] - y2[0], d[1] + y1[1] - y2[1], d[2] + y1[2] - y2[2]
    e = math.sqrt(ex * ex + ey * ey + ez * ez)
    depth = e * scale
    if e == 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    if paper_thresholds:
        if depth / (2.0 * scale) <= PAPER_MIN_REL_OVERLAP:
            return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
        depth = math.floor(depth / PAPER_OVERLAP_QUANTUM + 0.5) * PAPER_OVERLAP_QUANTUM
        if depth <= 0.0:
            return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    nx, ny, nz = ex / e, ey / e, ez / e
    for i in range(3):
        for j in range(3):
            C[i, j] = 0.0
    for i in range(3):
        p1[i] = d[i] + y1[i]
    _add_curvature(C, P, p1, 0.0, 0.0, 0.0, nx, ny, nz)
    _add_curvature(C, Q, y2, d[0], d[1], d[2], nx, ny, nz)
    rstar = contact_radius(C) * scale
    px = x1[0] + 0.5 * (p1[0] + y2[0]) * scale
    py = x1[1] + 0.5 * (p1[1] + y2[1]) * scale
    pz = x1[2] + 0.5 * (p1[2] + y2[2]) * scale
    return depth, nx, ny, nz, px, py, pz, rstar


@njit(cache=True, inline="always")
def plane_support(x, A, R, ax, nx, ny, nz, wd, ws):
    """Deepest point of an ellipsoid (centre x, quadric A, orientation R, semi-axes ax (3,)) against the
    plane n . p = wd with n pointing away from the wall: s = x - Q n / sqrt(n^T Q n), Q = A^-1.
    Returns (depth, sx, sy, sz, R*) with depth = wd - n . s (> 0 when touching)."""
    # Q n = R diag(a^2) R^T n
    u0 = R[0, 0] * nx + R[1, 0] * ny + R[2, 0] * nz
    u1 = R[0, 1] * nx + R[1, 1] * ny + R[2, 1] * nz
    u2 = R[0, 2] * nx + R[1, 2] * ny + R[2, 2] * nz
    u0 *= ax[0] * ax[0]
    u1 *= ax[1] * ax[1]
    u2 *= ax[2] * ax[2]
    qx = R[0, 0] * u0 + R[0, 1] * u1 + R[0, 2] * u2
    qy = R[1, 0] * u0 + R[1, 1] * u1 + R[1, 2] * u2
    qz = R[2, 0] * u0 + R[2, 1] * u1 + R[2, 2] * u2
    h = math.sqrt(nx * qx + ny * qy + nz * qz)
    sx, sy, sz = x[0] - qx / h, x[1] - qy / h, x[2] - qz / h
    depth = wd - (nx * sx + ny * sy + nz * sz)
    if depth <= 0.0:
        return depth, sx, sy, sz, 0.0
    sp, C = ws[18], ws[19]
    for i in range(3):
        for j in range(3):
            C[i, j] = 0.0
    sp[0], sp[1], sp[2] = sx, sy, sz
    _add_curvature(C, A, sp, x[0], x[1], x[2], nx, ny, nz)
    return depth, sx, sy, sz, contact_radius(C)


# ---- support: the penetration depth along the common normal, from the bodies' support functions ----
#
# overlap(u) = h1(u) + h2(-u) - u . (c2 - c1),  h(u) = sqrt(u^T Q u),  Q = A^-1 = R diag(a^2) R^T,
# is the overlap of the two bodies' projections on the direction u. The bodies intersect iff it is
# positive for every u; the penetration depth (minimum translational distance) is its minimum over unit
# u, attained at the common normal u*, with support points s1 = c1 + Q1 u*/h1, s2 = c2 - Q2 u*/h2. By the
# envelope theorem d(depth)/d(c2) = -u* and the rotation derivatives are the lever arms of s1, s2, so a
# force F(depth) along u* is the exact gradient of a potential U(depth): the contact is conservative.
# A negative overlap at any u proves the bodies apart (u is a separating axis).

@njit(cache=True, inline="always")
def _mv(Q, x, y, z):
    """Q (3,3) times (x, y, z), as three scalars."""
    return (Q[0, 0] * x + Q[0, 1] * y + Q[0, 2] * z, Q[1, 0] * x + Q[1, 1] * y + Q[1, 2] * z,
            Q[2, 0] * x + Q[2, 1] * y + Q[2, 2] * z)


@njit(cache=True)
def min_overlap(Q1, Q2, d, u, max_iter):
    """Newton on the unit sphere for the least overlap(u) = h1(u) + h2(u) - u.d, from unit u (3,),
    updated in place (scaled units; Q the bodies' R diag(a^2) R^T). Returns (overlap at u, converged,
    separated): separated as soon as any iterate has overlap < 0 (u is then a separating axis)."""
    ux, uy, uz = u[0], u[1], u[2]
    dx, dy, dz = d[0], d[1], d[2]
    val = 0.0
    for _ in range(max_iter):
        a0, a1, a2 = _mv(Q1, ux, uy, uz)
        b0, b1, b2 = _mv(Q2, ux, uy, uz)
        h1 = math.sqrt(ux * a0 + uy * a1 + uz * a2)
        h2 = math.sqrt(ux * b0 + uy * b1 + uz * b2)
        val = h1 + h2 - (ux * dx + uy * dy + uz * dz)
        if val < 0.0:
            u[0], u[1], u[2] = ux, uy, uz
            return val, True, True
        i1, i2 = 1.0 / h1, 1.0 / h2
        gx = a0 * i1 + b0 * i2 - dx
        gy = a1 * i1 + b1 * i2 - dy
        gz = a2 * i1 + b2 * i2 - dz
        # tangent basis e, f of u
        if abs(ux) < 0.9:
            ex, ey, ez = 0.0, -uz, uy
        else:
            ex, ey, ez = uz, 0.0, -ux
        ne = 1.0 / math.sqrt(ex * ex + ey * ey + ez * ez)
        ex, ey, ez = ex * ne, ey * ne, ez * ne
        fx, fy, fz = uy * ez - uz * ey, uz * ex - ux * ez, ux * ey - uy * ex
        ge = gx * ex + gy * ey + gz * ez
        gf = gx * fx + gy * fy + gz * fz
        # Riemannian Hessian: sum_k (e^T Q_k e / h_k - (q_k . e)^2 / h_k^3) - overlap (e^T e)
        qe0, qe1, qe2 = _mv(Q1, ex, ey, ez)
        qf0, qf1, qf2 = _mv(Q1, fx, fy, fz)
        ae, af = a0 * ex + a1 * ey + a2 * ez, a0 * fx + a1 * fy + a2 * fz
        i13 = i1 * i1 * i1
        hee = (ex * qe0 + ey * qe1 + ez * qe2) * i1 - ae * ae * i13
        hef = (fx * qe0 + fy * qe1 + fz * qe2) * i1 - ae * af * i13
        hff = (fx * qf0 + fy * qf1 + fz * qf2) * i1 - af * af * i13
        qe0, qe1, qe2 = _mv(Q2, ex, ey, ez)
        qf0, qf1, qf2 = _mv(Q2, fx, fy, fz)
        be, bf = b0 * ex + b1 * ey + b2 * ez, b0 * fx + b1 * fy + b2 * fz
        i23 = i2 * i2 * i2
        hee += (ex * qe0 + ey * qe1 + ez * qe2) * i2 - be * be * i23 - val
        hef += (fx * qe0 + fy * qe1 + fz * qe2) * i2 - be * bf * i23
        hff += (fx * qf0 + fy * qf1 + fz * qf2) * i2 - bf * bf * i23 - val
        det = hee * hff - hef * hef
        if hee > 0.0 and det > 0.0:
            s1 = -(hff * ge - hef * gf) / det
            s2 = -(hee * gf - hef * ge) / det
        else:                                     # not convex here: a bounded gradient step
            gn = math.sqrt(ge * ge + gf * gf)
            scale = min(0.25 / gn, 1.0) if gn > 0.0 else 0.0
            s1, s2 = -ge * scale, -gf * scale
        step = math.sqrt(s1 * s1 + s2 * s2)
        if step > 0.5:                            # trust region on the sphere
            s1 *= 0.5 / step
            s2 *= 0.5 / step
        ux += s1 * ex + s2 * fx
        uy += s1 * ey + s2 * fy
        uz += s1 * ez + s2 * fz
        nu = 1.0 / math.sqrt(ux * ux + uy * uy + uz * uz)
        ux, uy, uz = ux * nu, uy * nu, uz * nu
        if step < 1e-9:     # the depth is second order in u: 1e-9 rad leaves ~1e-18 of it
            a0, a1, a2 = _mv(Q1, ux, uy, uz)
            b0, b1, b2 = _mv(Q2, ux, uy, uz)
            val = (math.sqrt(ux * a0 + uy * a1 + uz * a2) + math.sqrt(ux * b0 + uy * b1 + uz * b2)
                   - (ux * dx + uy * dy + uz * dz))
            u[0], u[1], u[2] = ux, uy, uz
            return val, True, val < 0.0
    u[0], u[1], u[2] = ux, uy, uz
    return val, False, val < 0.0


@njit(cache=True, inline="always")
def support_pair(x1, R1, ax1, Qw1, Aw1, x2, R2, ax2, Qw2, Aw2, scale, warm, u_out, ws):
    """Resolve bodies 1, 2 by the least overlap of their support functions: centres x (3,), orientations
    R (3,3), semi-axes ax (3,) (m), Q = R diag(ax^2) R^T (m^2) and A = Q^-1 (m^-2) of each; `scale` (m)
    the pair's size. warm (3,): a unit normal to start from (zeros: none); then the centre line, then
    the bodies' six axes. Writes the normal to u_out.
    Returns (depth m, nx, ny, nz, px, py, pz, R* m, ok); depth <= 0 when apart (ok False: no start converged)."""
    Q1, Q2, d, dm, y1, y2, u, C = ws[12], ws[13], ws[14], ws[15], ws[16], ws[17], ws[18], ws[19]
    A1, A2 = ws[22], ws[23]
    scale = _pow2_scale(scale)
    inv2 = 1.0 / (scale * scale)          # a power of two: the scaling below is exact
    for i in range(3):
        for j in range(3):
            Q1[i, j] = Qw1[i, j] * inv2
            Q2[i, j] = Qw2[i, j] * inv2
        d[i] = (x2[i] - x1[i]) / scale
    dn = math.sqrt(d[0] ** 2 + d[1] ** 2 + d[2] ** 2)
    best = math.inf
    ok = False
    has_warm = not (warm[0] == 0.0 and warm[1] == 0.0 and warm[2] == 0.0)
    for start in range(14):
        if start == 0:
            if not has_warm:
                continue
            u[0], u[1], u[2] = warm[0], warm[1], warm[2]
        elif start == 1:
            if dn == 0.0:
                continue
            u[0], u[1], u[2] = d[0] / dn, d[1] / dn, d[2] / dn
        else:                                    # cold fall-back: the six axes of the two bodies, both senses
            k = start - 2
            Rk = R1 if k < 6 else R2
            col = (k % 6) // 2
            sg = 1.0 if k % 2 == 0 else -1.0
            u[0], u[1], u[2] = sg * Rk[0, col], sg * Rk[1, col], sg * Rk[2, col]
        val, conv, sep = min_overlap(Q1, Q2, d, u, 30)
        if sep:
            return val * scale, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, True
        if conv and val < best:
            best = val
            ok = True
            u_out[0], u_out[1], u_out[2] = u[0], u[1], u[2]
        if conv and start <= 1:
            break                                # warm start or centre line converged: accept
    if not ok:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, False
    nx, ny, nz = u_out[0], u_out[1], u_out[2]
    if best < 1e-5:
        # tiny overlap: the plain sum h1 + h2 - u.d cancels to it; recompute it compensated
        for k in range(3):
            dm[k] = ax1[k] / scale
            y1[k] = ax2[k] / scale
        best = support_overlap_compensated(R1, dm, R2, y1, d, u_out)
        if best <= 0.0:
            return best * scale, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, True
    # support points (scaled, origin at body 1): s1 = Q1 n / h1, s2 = d - Q2 n / h2
    for i in range(3):
        y1[i] = Q1[i, 0] * nx + Q1[i, 1] * ny + Q1[i, 2] * nz
        y2[i] = Q2[i, 0] * nx + Q2[i, 1] * ny + Q2[i, 2] * nz
    h1 = math.sqrt(nx * y1[0] + ny * y1[1] + nz * y1[2])
    h2 = math.sqrt(nx * y2[0] + ny * y2[1] + nz * y2[2])
    s2 = scale * scale
    for i in range(3):
        y1[i] = y1[i] / h1
        y2[i] = d[i] - y2[i] / h2
        for j in range(3):
            C[i, j] = 0.0
            A1[i, j] = Aw1[i, j] * s2
            A2[i, j] = Aw2[i, j] * s2
    _add_curvature(C, A1, y1, 0.0, 0.0, 0.0, nx, ny, nz)
    _add_curvature(C, A2, y2, d[0], d[1], d[2], nx, ny, nz)
    rstar = contact_radius(C) * scale
    px = x1[0] + 0.5 * (y1[0] + y2[0]) * scale
    py = x1[1] + 0.5 * (y1[1] + y2[1]) * scale
    pz = x1[2] + 0.5 * (y1[2] + y2[2]) * scale
    return best * scale, nx, ny, nz, px, py, pz, rstar, True

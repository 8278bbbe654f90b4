"""`yan2010`: the paper's contact resolution (Yan, Regueiro & Sture 2010, Eng. Comput. 27(4)).

The point of surface 2 deepest inside body 1 minimises f1 subject to f2 = 0. The Lagrange condition
(A1 + l A2) x = l A2 (c2 - c1) (origin at c1) gives x(l) = l adj(A1 + l A2) A2 (c2 - c1) / det(A1 + l A2);
putting it into f2 = 0 and clearing the determinant gives a sextic in l whose real roots
(companion-matrix eigenvalues, polyroots.py) are all the stationary points. The root with f2(x) = 0 and
the least f1 < 0 is the deepest point p2; the same with the bodies swapped gives p1. Depth |p1 - p2|,
normal (p1 - p2)/|p1 - p2| (from body 1 to body 2), contact point their midpoint.

Unlike the paper's code, everything is computed in a frame centred on one body and scaled by a power of
two at the pair's size (exact), with relative tolerances, and each point is polished by Newton steps on
the Lagrange system whose surface residual is evaluated in compensated arithmetic in the body frame,
so points are exact to ~1e-16 of the size even for disks and needles. Cost: two sextics, ~5 us per
candidate pair. `paper_thresholds` restores the paper code's absolute tests and overlap quantum.

Precision modes (study variants): DOUBLE; F32, the sextic rounded to float32 and solved in float32 without
polish; F32_WORLD, that with each body first seen as a float32 solver working in world coordinates (the
paper code's frame: metres from the scene's origin) sees it, through its quadric's coefficients rounded
to float32 (`world_f32_body`).
"""
import math

import numpy as np
from numba import njit

from .ellipsoid import _add_curvature, _pow2_scale, _two_prod, _two_sum, contact_radius, quadric
from .polyroots import real_roots

PAPER_F_TOL = 1e-12          # the paper code's absolute |f2| < EPS test (paper_thresholds option only)
PAPER_MIN_REL_OVERLAP = 1e-6
PAPER_OVERLAP_QUANTUM = 1e-8  # m
DOUBLE, F32, F32_WORLD = 0, 1, 2


@njit(cache=True)
def world_f32_body(x, R, ax):
    """The body a float32 code working in world coordinates sees: the quadric x^T A x + g.x + k <= 0 of
    the body at centre x (3,) m with axes R (3,3) and semi-axes ax (3,) m, its 10 coefficients rounded to
    float32, read back as an ellipsoid. Returns (cx, cy, cz, s): its centre (m) and the factor on its
    semi-axes. The constant k = x^T A x - 1 is ~(|x|/a)^2, so its rounding moves the surface by
    ~eps32 (|x|/a)^2 a / 2 (~3e-8 m for 1 mm grains 3 cm from the origin, 10x their resting overlap), and
    that of g the centre by ~eps32 |x|; s <= 0: the body vanished.
    The rounding of A's own entries (an eps32 tilt) is left out: it is (|x|/a)^2 smaller."""
    f4 = np.float32
    i0, i1, i2 = 1.0 / (ax[0] * ax[0]), 1.0 / (ax[1] * ax[1]), 1.0 / (ax[2] * ax[2])
    a00 = R[0, 0] * R[0, 0] * i0 + R[0, 1] * R[0, 1] * i1 + R[0, 2] * R[0, 2] * i2
    a11 = R[1, 0] * R[1, 0] * i0 + R[1, 1] * R[1, 1] * i1 + R[1, 2] * R[1, 2] * i2
    a22 = R[2, 0] * R[2, 0] * i0 + R[2, 1] * R[2, 1] * i1 + R[2, 2] * R[2, 2] * i2
    a01 = R[0, 0] * R[1, 0] * i0 + R[0, 1] * R[1, 1] * i1 + R[0, 2] * R[1, 2] * i2
    a02 = R[0, 0] * R[2, 0] * i0 + R[0, 1] * R[2, 1] * i1 + R[0, 2] * R[2, 2] * i2
    a12 = R[1, 0] * R[2, 0] * i0 + R[1, 1] * R[2, 1] * i1 + R[1, 2] * R[2, 2] * i2
    h0 = a00 * x[0] + a01 * x[1] + a02 * x[2]      # A x = -g / 2
    h1 = a01 * x[0] + a11 * x[1] + a12 * x[2]
    h2 = a02 * x[0] + a12 * x[1] + a22 * x[2]
    k = float(f4(x[0] * h0 + x[1] * h1 + x[2] * h2 - 1.0))
    h0, h1, h2 = float(f4(-2.0 * h0)) / -2.0, float(f4(-2.0 * h1)) / -2.0, float(f4(-2.0 * h2)) / -2.0
    # the centre c: A c = h, by the adjugate of the symmetric A
    b00, b11, b22 = a11 * a22 - a12 * a12, a00 * a22 - a02 * a02, a00 * a11 - a01 * a01
    b01, b02, b12 = a02 * a12 - a01 * a22, a01 * a12 - a02 * a11, a01 * a02 - a00 * a12
    det = a00 * b00 + a01 * b01 + a02 * b02
    cx = (b00 * h0 + b01 * h1 + b02 * h2) / det
    cy = (b01 * h0 + b11 * h1 + b12 * h2) / det
    cz = (b02 * h0 + b12 * h1 + b22 * h2) / det
    level = cx * h0 + cy * h1 + cz * h2 - k          # c^T A c - k, exactly 1 before rounding
    return cx, cy, cz, math.sqrt(level) if level > 0.0 else 0.0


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
def deepest_point(P, Q, d, Rq, sq, y, ws, paper_thresholds, low_precision):
    """Point y (3,) on {(y-d)^T Q (y-d) = 1} with the least y^T P y - 1 among the sextic's stationary
    points, in a scaled frame centred on body 1. Returns (f1 at y, lam, found, failed); found is False when
    no stationary point lies inside body 1 (f1 < 0); failed: the sextic's root finder did not converge (the
    answer is unknown, not "apart"). ws: `make_workspace()`. low_precision: the sextic
    rounded to float32 and solved in float32, no polish (the "conventional low-precision solver" the paper
    warns against; a study variant)."""
    coef, adj, D, G, roots, work, wr, wi = ws.coef, ws.adj, ws.D, ws.G, ws.roots, ws.work, ws.wr, ws.wi
    J, r, step, yt = ws.J, ws.r, ws.step, ws.yt
    sextic(P, Q, d, coef, adj, D, G)
    if low_precision:
        c32, roots32, work32, wr32, wi32 = ws.coef32, ws.roots32, ws.work32, ws.wr32, ws.wi32
        for k in range(7):
            c32[k] = coef[k]
        count = real_roots(c32, roots32, work32, wr32, wi32)
        for k in range(count):
            roots[k] = roots32[k]
    else:
        count = real_roots(coef, roots, work, wr, wi)
    if count < 0:
        return 0.0, 0.0, False, True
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
    if found and not paper_thresholds and not low_precision:
        lam, _, ok = lagrange_newton(P, Q, d, Rq, sq, y, best_lam, 4, J, r, step)
        best_lam = lam
        best = (y[0] * (P[0, 0] * y[0] + P[0, 1] * y[1] + P[0, 2] * y[2])
                + y[1] * (P[1, 0] * y[0] + P[1, 1] * y[1] + P[1, 2] * y[2])
                + y[2] * (P[2, 0] * y[0] + P[2, 1] * y[1] + P[2, 2] * y[2])) - 1.0
        found = best < 0.0
    return best, best_lam, found, False


@njit(cache=True)            # called, not inlined: one compiled copy for its three callers, no slower per pair
def yan2010_pair(x1, R1, ax1, x2, R2, ax2, scale, ws, paper_thresholds, precision=DOUBLE):
    """Resolve bodies 1, 2 (centres x (3,), orientations R (3,3), semi-axes ax (3,), m); scale (m): the
    pair's largest semi-axis; precision: DOUBLE, F32 or F32_WORLD (module docstring). Returns (depth m,
    nx, ny, nz, px, py, pz, R* m, ok); depth <= 0 when apart; ok False when the root finder failed (the
    pair is unresolved, not apart).
    y2: the point on surface 2 (frame of body 1), y1: on surface 1 (frame of body 2), scaled."""
    if precision == F32_WORLD:
        w1, w2, wa1, wa2 = ws.x1w, ws.x2w, ws.ax1w, ws.ax2w
        w1[0], w1[1], w1[2], f1 = world_f32_body(x1, R1, ax1)
        w2[0], w2[1], w2[2], f2 = world_f32_body(x2, R2, ax2)
        if f1 == 0.0 or f2 == 0.0:
            return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, True
        for k in range(3):
            wa1[k] = ax1[k] * f1
            wa2[k] = ax2[k] * f2
        x1, x2, ax1, ax2 = w1, w2, wa1, wa2
    low_precision = precision != DOUBLE
    P, Q, d, dm, y1, y2, p1, C = ws.P, ws.Q, ws.d, ws.dm, ws.y1, ws.y2, ws.p1, ws.C
    s1, s2 = ws.s1, ws.s2
    scale = _pow2_scale(scale)
    for k in range(3):
        s1[k] = scale / ax1[k]
        s2[k] = scale / ax2[k]
    quadric(R1, ax1[0] / scale, ax1[1] / scale, ax1[2] / scale, P)
    quadric(R2, ax2[0] / scale, ax2[1] / scale, ax2[2] / scale, Q)
    for i in range(3):
        d[i] = (x2[i] - x1[i]) / scale
        dm[i] = -d[i]
    _, _, ok2, failed = deepest_point(P, Q, d, R2, s2, y2, ws, paper_thresholds, low_precision)
    if not ok2:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, not failed
    _, _, ok1, failed = deepest_point(Q, P, dm, R1, s1, y1, ws, paper_thresholds, low_precision)
    if not ok1:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, not failed
    # p1 - p2 in the frame of body 1: (d + y1) - y2, all O(1): no cancellation of large coordinates
    ex, ey, ez = d[0] + y1[0] - y2[0], d[1] + y1[1] - y2[1], d[2] + y1[2] - y2[2]
    e = math.sqrt(ex * ex + ey * ey + ez * ez)
    depth = e * scale
    if e == 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, True
    if paper_thresholds:
        if depth / (2.0 * scale) <= PAPER_MIN_REL_OVERLAP:
            return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, True
        depth = math.floor(depth / PAPER_OVERLAP_QUANTUM + 0.5) * PAPER_OVERLAP_QUANTUM
        if depth <= 0.0:
            return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, True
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
    return depth, nx, ny, nz, px, py, pz, rstar, True

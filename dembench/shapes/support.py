"""`support`: the penetration depth along the common normal, from the bodies' support functions.

overlap(u) = h1(u) + h2(-u) - u . (c2 - c1),  h(u) = sqrt(u^T Q u),  Q = A^-1 = R diag(a^2) R^T,
is the overlap of the two bodies' projections on the direction u. The bodies intersect iff it is
positive for every u; the penetration depth (minimum translational distance) is its minimum over unit
u, attained at the common normal u*, with support points s1 = c1 + Q1 u*/h1, s2 = c2 - Q2 u*/h2. By the
envelope theorem d(depth)/d(c2) = -u* and the rotation derivatives are the lever arms of s1, s2, so a
force F(depth) along u* is the exact gradient of a potential U(depth): the contact is conservative.
A negative overlap at any u proves the bodies apart (u is a separating axis).
Newton on the unit sphere, warm-started from the previous step's normal, costs ~0.5 us per candidate pair.
"""
import math

from numba import njit

from .ellipsoid import _add_curvature, _pow2_scale, _two_prod, _two_sum, contact_radius

MAX_NEWTON = 30          # Newton steps per start of the support resolver
STARTS = 2 + 12          # per pair: the warm start, the centre line, then the two bodies' six axes, both senses
TINY_OVERLAP = 1e-5      # of the pair's scale: below it h1 + h2 - u.d cancels, so it is recomputed compensated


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
def _mv(Q, x, y, z):
    """Q (3,3) times (x, y, z), as three scalars."""
    return (Q[0, 0] * x + Q[0, 1] * y + Q[0, 2] * z, Q[1, 0] * x + Q[1, 1] * y + Q[1, 2] * z,
            Q[2, 0] * x + Q[2, 1] * y + Q[2, 2] * z)


@njit(cache=True, inline="always")
def octant_quadric(M, ax6, ux, uy, uz, sign, inv2, Q):
    """Q = M diag(a_s^2) M^T * inv2 for the octant a poly-ellipsoid presents in direction sign * u
    (M: world <- octant frame, ax6: (a+, a-, b+, b-, c+, c-)); returns the octant's signs as 0..7
    (bit k set: negative along axis k)."""
    s0 = sign * (M[0, 0] * ux + M[1, 0] * uy + M[2, 0] * uz)
    s1 = sign * (M[0, 1] * ux + M[1, 1] * uy + M[2, 1] * uz)
    s2 = sign * (M[0, 2] * ux + M[1, 2] * uy + M[2, 2] * uz)
    a0 = ax6[0] if s0 >= 0.0 else ax6[1]
    a1 = ax6[2] if s1 >= 0.0 else ax6[3]
    a2 = ax6[4] if s2 >= 0.0 else ax6[5]
    code = (0 if s0 >= 0.0 else 1) + (0 if s1 >= 0.0 else 2) + (0 if s2 >= 0.0 else 4)
    a = (a0 * a0 * inv2, a1 * a1 * inv2, a2 * a2 * inv2)
    for i in range(3):
        for j in range(i, 3):
            v = M[i, 0] * M[j, 0] * a[0] + M[i, 1] * M[j, 1] * a[1] + M[i, 2] * M[j, 2] * a[2]
            Q[i, j] = v
            Q[j, i] = v
    return code


@njit(cache=True, inline="always")
def tangent_basis(ux, uy, uz):
    """A unit tangent basis e, f (six scalars) of unit u."""
    if abs(ux) < 0.9:
        ex, ey, ez = 0.0, -uz, uy
    else:
        ex, ey, ez = uz, 0.0, -ux
    ne = 1.0 / math.sqrt(ex * ex + ey * ey + ez * ez)
    ex, ey, ez = ex * ne, ey * ne, ez * ne
    return ex, ey, ez, uy * ez - uz * ey, uz * ex - ux * ez, ux * ey - uy * ex


@njit(cache=True, inline="always")
def sphere_step(hee, hef, hff, ge, gf):
    """The step (s1, s2) along the tangent basis for the tangent gradient (ge, gf) and Riemannian Hessian
    (hee, hef, hff): Newton where the Hessian is positive definite, else a bounded gradient step, within a
    trust region of 0.5 rad; and its length."""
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
        step = 0.5
    return s1, s2, step


@njit(cache=True, inline="always")
def _newton_on_sphere(Q1, Q2, dx, dy, dz, ux, uy, uz):
    """One Newton step on the unit sphere for overlap(u) = sqrt(u^T Q1 u) + sqrt(u^T Q2 u) - u.d.
    Returns (overlap at u, new ux, uy, uz, step length, |tangent gradient|_1)."""
    a0, a1, a2 = _mv(Q1, ux, uy, uz)
    b0, b1, b2 = _mv(Q2, ux, uy, uz)
    h1 = math.sqrt(ux * a0 + uy * a1 + uz * a2)
    h2 = math.sqrt(ux * b0 + uy * b1 + uz * b2)
    val = h1 + h2 - (ux * dx + uy * dy + uz * dz)
    if val < 0.0:
        return val, ux, uy, uz, 0.0, 0.0
    i1, i2 = 1.0 / h1, 1.0 / h2
    gx = a0 * i1 + b0 * i2 - dx
    gy = a1 * i1 + b1 * i2 - dy
    gz = a2 * i1 + b2 * i2 - dz
    ex, ey, ez, fx, fy, fz = tangent_basis(ux, uy, uz)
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
    s1, s2, step = sphere_step(hee, hef, hff, ge, gf)
    ux += s1 * ex + s2 * fx
    uy += s1 * ey + s2 * fy
    uz += s1 * ez + s2 * fz
    nu = 1.0 / math.sqrt(ux * ux + uy * uy + uz * uz)
    return val, ux * nu, uy * nu, uz * nu, step, abs(ge) + abs(gf)


@njit(cache=True, inline="always")
def _overlap(Q1, Q2, dx, dy, dz, ux, uy, uz):
    a0, a1, a2 = _mv(Q1, ux, uy, uz)
    b0, b1, b2 = _mv(Q2, ux, uy, uz)
    return (math.sqrt(ux * a0 + uy * a1 + uz * a2) + math.sqrt(ux * b0 + uy * b1 + uz * b2)
            - (ux * dx + uy * dy + uz * dz))


@njit(cache=True)
def min_overlap(Q1, Q2, d, u, max_iter):
    """Newton on the unit sphere for the least overlap(u) = h1(u) + h2(u) - u.d, from unit u (3,),
    updated in place (scaled units; Q the bodies' R diag(a^2) R^T). Returns (overlap at u, converged,
    separated): separated as soon as any iterate has overlap < 0 (u is then a separating axis).
    The depth is second order in u: stopping at steps below 1e-9 rad leaves ~1e-18 of it."""
    ux, uy, uz = u[0], u[1], u[2]
    dx, dy, dz = d[0], d[1], d[2]
    for _ in range(max_iter):
        val, vx, vy, vz, step, _ = _newton_on_sphere(Q1, Q2, dx, dy, dz, ux, uy, uz)
        if val < 0.0:
            u[0], u[1], u[2] = ux, uy, uz
            return val, True, True
        ux, uy, uz = vx, vy, vz
        if step < 1e-9:
            val = _overlap(Q1, Q2, dx, dy, dz, ux, uy, uz)
            u[0], u[1], u[2] = ux, uy, uz
            return val, True, val < 0.0
    u[0], u[1], u[2] = ux, uy, uz
    return _overlap(Q1, Q2, dx, dy, dz, ux, uy, uz), False, False


@njit(cache=True)
def min_overlap_poly(Q1, Q2, d, u, max_iter, M1, ax1, M2, ax2, inv2):
    """min_overlap for poly-ellipsoids (octant frames M, six semi-axes ax, inv2 = 1/scale^2): Q1, Q2 are
    rebuilt each iterate for the octants facing u (body 1) and -u (body 2); the support function is C^1,
    so a minimum on an octant plane, where the Hessian jumps, is accepted on a vanishing gradient."""
    ux, uy, uz = u[0], u[1], u[2]
    dx, dy, dz = d[0], d[1], d[2]
    for _ in range(max_iter):
        octant_quadric(M1, ax1, ux, uy, uz, 1.0, inv2, Q1)
        octant_quadric(M2, ax2, ux, uy, uz, -1.0, inv2, Q2)
        val, vx, vy, vz, step, grad = _newton_on_sphere(Q1, Q2, dx, dy, dz, ux, uy, uz)
        if val < 0.0:
            u[0], u[1], u[2] = ux, uy, uz
            return val, True, True
        if grad < 1e-13:
            u[0], u[1], u[2] = ux, uy, uz
            return val, True, False
        ux, uy, uz = vx, vy, vz
        if step < 1e-9:
            octant_quadric(M1, ax1, ux, uy, uz, 1.0, inv2, Q1)
            octant_quadric(M2, ax2, ux, uy, uz, -1.0, inv2, Q2)
            val = _overlap(Q1, Q2, dx, dy, dz, ux, uy, uz)
            u[0], u[1], u[2] = ux, uy, uz
            return val, True, val < 0.0
    u[0], u[1], u[2] = ux, uy, uz
    return val, False, False


@njit(cache=True, inline="always")
def least_overlap(Q1, Q2, d, u, u_out, warm, poly, M1, ax1, M2, ax2, inv2, max_iter):
    """The least overlap over unit directions from several starts: warm (3,) if non-zero, the centre
    line d, then the six axes of the two bodies (columns of M1, M2) both ways; the first of the warm
    start or the centre line to converge is accepted. Returns (least overlap, ok, separated); u_out
    holds its direction (or, when separated, nothing: the bodies are apart).
    support_pair keeps its own copy of this loop for ellipsoids: routing them through here (inlined or
    not) measured 2x slower per pair (0.77 vs 0.38 us), the cost of the array arguments it carries."""
    dn = math.sqrt(d[0] ** 2 + d[1] ** 2 + d[2] ** 2)
    best = math.inf
    ok = False
    has_warm = not (warm[0] == 0.0 and warm[1] == 0.0 and warm[2] == 0.0)
    for start in range(STARTS):
        if start == 0:
            if not has_warm:
                continue
            u[0], u[1], u[2] = warm[0], warm[1], warm[2]
        elif start == 1:
            if dn == 0.0:
                continue
            u[0], u[1], u[2] = d[0] / dn, d[1] / dn, d[2] / dn
        else:
            k = start - 2
            Mk = M1 if k < 6 else M2
            col = (k % 6) // 2
            sg = 1.0 if k % 2 == 0 else -1.0
            u[0], u[1], u[2] = sg * Mk[0, col], sg * Mk[1, col], sg * Mk[2, col]
        if poly:
            val, conv, sep = min_overlap_poly(Q1, Q2, d, u, max_iter, M1, ax1, M2, ax2, inv2)
        else:
            val, conv, sep = min_overlap(Q1, Q2, d, u, max_iter)
        conv = conv or max_iter < MAX_NEWTON      # a capped variant takes its last iterate as it is
        if sep:
            return val, False, True
        if conv and val < best:
            best = val
            ok = True
            u_out[0], u_out[1], u_out[2] = u[0], u[1], u[2]
        if conv and start <= 1:
            break
    return best, ok, False


@njit(cache=True, inline="always")
def support_pair(x1, R1, ax1, Qw1, Aw1, x2, R2, ax2, Qw2, Aw2, scale, warm, u_out, ws, max_iter=MAX_NEWTON,
                 compensated=True):
    """Resolve bodies 1, 2 by the least overlap of their support functions: centres x (3,), orientations
    R (3,3), semi-axes ax (3,) (m), Q = R diag(ax^2) R^T (m^2) and A = Q^-1 (m^-2) of each; `scale` (m)
    the pair's size. warm (3,): a unit normal to start from (zeros: none); then the centre line, then
    the bodies' six axes. Writes the normal to u_out.
    Returns (depth m, nx, ny, nz, px, py, pz, R* m, ok); depth <= 0 when apart (ok False: no start converged).
    max_iter (Newton steps per start; below MAX_NEWTON the last iterate is accepted unconverged) and
    compensated (the tiny-overlap recomputation) exist to measure weaker variants; the defaults are the
    resolver."""
    Q1, Q2, d, dm, y1, y2, u, C = ws.P, ws.Q, ws.d, ws.dm, ws.y1, ws.y2, ws.p1, ws.C
    A1, A2 = ws.A1, ws.A2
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
    for start in range(STARTS):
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
        val, conv, sep = min_overlap(Q1, Q2, d, u, max_iter)
        conv = conv or max_iter < MAX_NEWTON      # a capped variant takes its last iterate as it is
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
    if best < TINY_OVERLAP and compensated:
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

"""High-precision (mpmath, 50 digits) references for ellipsoid contact, independent of dembench's solvers.

Both start from the best points of a dense NumPy sampling (global search) and refine the stationarity
conditions by Newton's method in mpmath with analytic Jacobians; the answer is the best stationary point.

- `yan_reference`: the deepest point of surface 2 inside body 1 (min f1 on f2 = 0) and vice versa, as
  Yan et al. (2010) define them; depth |p1 - p2|, normal (p1 - p2)/depth, point the midpoint.
- `support_reference`: the least overlap of the support functions over unit directions u,
  h1(u) + h2(-u) - u.(c2 - c1), its minimiser (the normal) and the midpoint of the support points.
"""
from __future__ import annotations

import mpmath as mp
import numpy as np

DPS = 50


def _fib(n):
    k = np.arange(n) + 0.5
    phi = np.arccos(1 - 2 * k / n)
    theta = np.pi * (1 + 5 ** 0.5) * k
    return np.stack([np.cos(theta) * np.sin(phi), np.sin(theta) * np.sin(phi), np.cos(phi)], axis=1)


def _rot(q):
    w, x, y, z = [mp.mpf(float(v)) for v in q]
    n = mp.sqrt(w * w + x * x + y * y + z * z)
    w, x, y, z = w / n, x / n, y / n, z / n
    return mp.matrix([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                      [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                      [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def _body(axes, q, x):
    R = _rot(q)
    ax = [mp.mpf(float(a)) for a in axes]
    A = R * mp.diag([1 / a ** 2 for a in ax]) * R.T
    Q = R * mp.diag([a ** 2 for a in ax]) * R.T
    return A, Q, mp.matrix([mp.mpf(float(v)) for v in x]), R, ax


def _newton(F, J, z0, tol=mp.mpf(10) ** (-35), steps=60):
    """Newton's method in mpmath with an analytic Jacobian; None unless |F| < tol is reached."""
    z = mp.matrix(z0)
    for _ in range(steps):
        f = F(z)
        if mp.norm(f) < tol:
            return z
        try:
            z = z - mp.lu_solve(J(z), f)
        except ZeroDivisionError:
            return None
    return z if mp.norm(F(z)) < tol else None


def _deepest(A1, c1, A2, c2, R2, ax2, n_samples=20000, starts=6):
    """argmin over surface 2 of f1 (x - c1)^T A1 (x - c1) - 1: (point, f1)."""
    pts = _fib(n_samples)
    Rf = np.array(R2.tolist(), dtype=float)
    surf = (pts * np.array([float(a) for a in ax2])) @ Rf.T + np.array(c2.tolist(), dtype=float).ravel()
    A1f = np.array(A1.tolist(), dtype=float)
    rel = surf - np.array(c1.tolist(), dtype=float).ravel()
    f1 = np.einsum("ni,ij,nj->n", rel, A1f, rel) - 1
    best = None
    def F(z):
        X = mp.matrix([z[0], z[1], z[2]])
        g = 2 * A1 * (X - c1) + z[3] * 2 * A2 * (X - c2)
        return mp.matrix([g[0], g[1], g[2], ((X - c2).T * A2 * (X - c2))[0] - 1])

    def J(z):
        X = mp.matrix([z[0], z[1], z[2]])
        M = 2 * A1 + z[3] * 2 * A2
        g2 = 2 * A2 * (X - c2)
        out = mp.matrix(4, 4)
        for i in range(3):
            for j in range(3):
                out[i, j] = M[i, j]
            out[i, 3] = g2[i]
            out[3, i] = g2[i]
        return out

    for k in np.argsort(f1)[:starts]:
        X0 = mp.matrix([mp.mpf(v) for v in surf[k]])
        g1 = 2 * A1 * (X0 - c1)
        g2 = 2 * A2 * (X0 - c2)
        lam0 = -(g1.T * g2)[0] / (g2.T * g2)[0]
        z = _newton(F, J, [X0[0], X0[1], X0[2], lam0])
        if z is None:
            continue
        X = mp.matrix([z[0], z[1], z[2]])
        val = ((X - c1).T * A1 * (X - c1))[0] - 1
        if best is None or val < best[1]:
            best = (X, val)
    return best


def _yan_points(axes1, q1, x1, axes2, q2, x2):
    """(p1, p2): the point of surface 1 deepest in body 2 and that of surface 2 deepest in body 1 (mpmath
    3-vectors), or None if apart. Call inside mp.workdps(DPS)."""
    A1, _, c1, R1, ax1 = _body(axes1, q1, x1)
    A2, _, c2, R2, ax2 = _body(axes2, q2, x2)
    p2, f1 = _deepest(A1, c1, A2, c2, R2, ax2)
    p1, f2 = _deepest(A2, c2, A1, c1, R1, ax1)
    if f1 >= 0 or f2 >= 0:
        return None
    return p1, p2


def _depth_normal_point(p1, p2):
    e = p1 - p2
    depth = mp.norm(e)
    return depth, np.array([float(v) for v in e / depth]), np.array([float(v) for v in (p1 + p2) / 2])


def yan_reference(axes1, q1, x1, axes2, q2, x2):
    """(depth, normal (3,), point (3,)) as mpf/float arrays, or None if apart, at 50 digits."""
    with mp.workdps(DPS):
        pts = _yan_points(axes1, q1, x1, axes2, q2, x2)
        return None if pts is None else _depth_normal_point(*pts)


PAPER_OCTANT_ORDER = (0, 1, 3, 2, 4, 5, 7, 6)     # the paper code's octants 1..8 as codes (bit k: negative)


def _octant_box(ax6, code):
    ax6 = np.asarray(ax6, float)
    if code < 0:
        return -ax6[1::2], ax6[0::2]
    neg = np.array([(code >> k) & 1 for k in range(3)], bool)
    return np.where(neg, -ax6[1::2], 0.0), np.where(neg, 0.0, ax6[0::2])


def _box_beyond_a_face(Rr, t, box_b, box_a):
    """Box b (its frame; y_a = t + Rr y_b) wholly beyond a face of box a, by its 8 corners."""
    (lo_b, hi_b), (lo_a, hi_a) = box_b, box_a
    corners = np.array([[(lo_b, hi_b)[(c >> k) & 1][k] for k in range(3)] for c in range(8)])
    seen = corners @ Rr.T + t
    return bool(np.any(np.all(seen >= hi_a, axis=0)) or np.any(np.all(seen <= lo_a, axis=0)))


def poly_yan_reference(axes1, q1, x1, axes2, q2, x2):
    """The paper code's octant-pair definition for two poly-ellipsoids (six semi-axes, octant frames q,
    centres of mass x): box and octant-sub-box pruning by corners (float64), then in PAPER_OCTANT_ORDER the
    first octant pair whose two full octant ellipsoids' deepest points (yan_reference's, 50 digits) lie
    each in its own octant. Returns (depth, normal (3,), point (3,), (octant 1, octant 2)) or None."""
    from dembench.shapes.polyellipsoid import poly_moments

    frames = []
    for ax, q, x in ((axes1, q1, x1), (axes2, q2, x2)):
        with mp.workdps(DPS):
            R = np.array(_rot(q).tolist(), dtype=float)
        frames.append((R, np.asarray(x, float) - R @ poly_moments(np.asarray(ax, float))[1]))
    (R1, o1), (R2, o2) = frames
    Rr, t, u = R1.T @ R2, R1.T @ (o2 - o1), R2.T @ (o1 - o2)

    def pruned(a, b):
        b1, b2 = _octant_box(axes1, a), _octant_box(axes2, b)
        return _box_beyond_a_face(Rr, t, b2, b1) or _box_beyond_a_face(Rr.T, u, b1, b2)

    if pruned(-1, -1):
        return None
    for a in PAPER_OCTANT_ORDER:
        for b in PAPER_OCTANT_ORDER:
            if pruned(a, b):
                continue
            e1 = [axes1[2 * k + ((a >> k) & 1)] for k in range(3)]
            e2 = [axes2[2 * k + ((b >> k) & 1)] for k in range(3)]
            with mp.workdps(DPS):
                pts = _yan_points(e1, q1, o1, e2, q2, o2)
                if pts is None:
                    continue
                p1, p2 = pts
                M1, M2 = _rot(q1), _rot(q2)
                l1 = M1.T * (p1 - mp.matrix([mp.mpf(float(v)) for v in o1]))
                l2 = M2.T * (p2 - mp.matrix([mp.mpf(float(v)) for v in o2]))
                if all((l1[k] <= 0) if (a >> k) & 1 else (l1[k] >= 0) for k in range(3)) and \
                        all((l2[k] <= 0) if (b >> k) & 1 else (l2[k] >= 0) for k in range(3)):
                    return (*_depth_normal_point(p1, p2), (a, b))
    return None


def support_reference(axes1, q1, x1, axes2, q2, x2, n_samples=20000, starts=6, hint=None):
    """(least overlap (mpf, < 0 when apart), normal (3,), point (3,)) at 50 digits. `hint`: an extra
    starting direction (the test's construction normal), besides the sampled ones."""
    with mp.workdps(DPS):
        _, Q1, c1, _, _ = _body(axes1, q1, x1)
        _, Q2, c2, _, _ = _body(axes2, q2, x2)
        d = c2 - c1
        U = _fib(n_samples)
        Q1f = np.array(Q1.tolist(), dtype=float)
        Q2f = np.array(Q2.tolist(), dtype=float)
        df = np.array(d.tolist(), dtype=float).ravel()
        ov = (np.sqrt(np.einsum("ni,ij,nj->n", U, Q1f, U)) + np.sqrt(np.einsum("ni,ij,nj->n", U, Q2f, U)) - U @ df)

        def overlap(u):
            return mp.sqrt((u.T * Q1 * u)[0]) + mp.sqrt((u.T * Q2 * u)[0]) - (u.T * d)[0]

        best = None
        seeds = [U[k] for k in np.argsort(ov)[:starts]]
        if hint is not None:
            seeds.append(np.asarray(hint, float))
        def F(z):
            u = mp.matrix([z[0], z[1], z[2]])
            g = Q1 * u / mp.sqrt((u.T * Q1 * u)[0]) + Q2 * u / mp.sqrt((u.T * Q2 * u)[0]) - d
            return mp.matrix([g[0] - z[3] * z[0], g[1] - z[3] * z[1], g[2] - z[3] * z[2],
                              z[0] ** 2 + z[1] ** 2 + z[2] ** 2 - 1])

        def J(z):
            u = mp.matrix([z[0], z[1], z[2]])
            out = mp.matrix(4, 4)
            H = mp.matrix(3, 3)
            for Q in (Q1, Q2):
                qu = Q * u
                h = mp.sqrt((u.T * qu)[0])
                H += Q / h - (qu * qu.T) / h ** 3
            for i in range(3):
                for j in range(3):
                    out[i, j] = H[i, j] - (z[3] if i == j else 0)
                out[i, 3] = -z[i]
                out[3, i] = 2 * z[i]
            return out

        for seed in seeds:
            u0 = mp.matrix([mp.mpf(v) for v in seed])
            z = _newton(F, J, [u0[0], u0[1], u0[2], overlap(u0)])
            if z is None:
                continue
            u = mp.matrix([z[0], z[1], z[2]])
            u = u / mp.norm(u)
            val = overlap(u)
            if best is None or val < best[0]:
                best = (val, u)
        if best is None:
            raise RuntimeError("support reference: no start converged")
        val, u = best
        s1 = c1 + Q1 * u / mp.sqrt((u.T * Q1 * u)[0])
        s2 = c2 - Q2 * u / mp.sqrt((u.T * Q2 * u)[0])
        return (val, np.array([float(v) for v in u]), np.array([float(v) for v in (s1 + s2) / 2]))


def poly_support_reference(axes1, q1, x1, axes2, q2, x2, n_samples=20000, starts=6, hint=None):
    """As support_reference for poly-ellipsoids: axes (6,) (a+, a-, b+, b-, c+, c-), q the octant frame's
    orientation, x the centre of mass (the octants' origin sits at x - R centroid). The support function
    h(u) = o.u + sqrt(sum_k (a_k(sign v_k) v_k)^2), v = R^T u, is piecewise by octant; Newton works on the
    octant of the current iterate. Returns (least overlap, normal (3,), point (3,), (octant 1, octant 2))."""
    with mp.workdps(DPS):
        bodies = []
        for axes, q, x in ((axes1, q1, x1), (axes2, q2, x2)):
            R = _rot(q)
            ax = [mp.mpf(float(a)) for a in axes]
            V, S = mp.mpf(0), mp.matrix(3, 1)
            # the centroid at 50 digits: sum over octants of s pi A^2 BC / 16 (and cyclic) over the volume
            for sx in (1, -1):
                for sy in (1, -1):
                    for sz in (1, -1):
                        A = ax[0] if sx > 0 else ax[1]
                        B = ax[2] if sy > 0 else ax[3]
                        C = ax[4] if sz > 0 else ax[5]
                        V += mp.pi * A * B * C / 6
                        S += mp.matrix([sx * A, sy * B, sz * C]) * (mp.pi * A * B * C / 16)
            o = mp.matrix([mp.mpf(float(v)) for v in x]) - R * (S / V)
            bodies.append((R, ax, o))
        (R1, ax1, o1), (R2, ax2, o2) = bodies
        d = o2 - o1

        def Qsel(R, ax, u, sign):
            v = R.T * u * sign
            a = [ax[0] if v[0] >= 0 else ax[1], ax[2] if v[1] >= 0 else ax[3], ax[4] if v[2] >= 0 else ax[5]]
            code = (0 if v[0] >= 0 else 1) + (0 if v[1] >= 0 else 2) + (0 if v[2] >= 0 else 4)
            return R * mp.diag([t ** 2 for t in a]) * R.T, code

        def overlap(u):
            Q1, _ = Qsel(R1, ax1, u, 1)
            Q2, _ = Qsel(R2, ax2, u, -1)
            return mp.sqrt((u.T * Q1 * u)[0]) + mp.sqrt((u.T * Q2 * u)[0]) - (u.T * d)[0]

        U = _fib(n_samples)
        ov = np.array([float(overlap(mp.matrix([mp.mpf(c) for c in uu]))) for uu in U[::10]])
        seeds = [U[::10][k] for k in np.argsort(ov)[:starts]]
        if hint is not None:
            seeds.append(np.asarray(hint, float))

        def F(z):
            u = mp.matrix([z[0], z[1], z[2]])
            Q1, _ = Qsel(R1, ax1, u, 1)
            Q2, _ = Qsel(R2, ax2, u, -1)
            g = Q1 * u / mp.sqrt((u.T * Q1 * u)[0]) + Q2 * u / mp.sqrt((u.T * Q2 * u)[0]) - d
            return mp.matrix([g[0] - z[3] * z[0], g[1] - z[3] * z[1], g[2] - z[3] * z[2],
                              z[0] ** 2 + z[1] ** 2 + z[2] ** 2 - 1])

        def J(z):
            u = mp.matrix([z[0], z[1], z[2]])
            out = mp.matrix(4, 4)
            H = mp.matrix(3, 3)
            for Q in (Qsel(R1, ax1, u, 1)[0], Qsel(R2, ax2, u, -1)[0]):
                qu = Q * u
                h = mp.sqrt((u.T * qu)[0])
                H += Q / h - (qu * qu.T) / h ** 3
            for i in range(3):
                for j in range(3):
                    out[i, j] = H[i, j] - (z[3] if i == j else 0)
                out[i, 3] = -z[i]
                out[3, i] = 2 * z[i]
            return out

        best = None
        for seed in seeds:
            u0 = mp.matrix([mp.mpf(v) for v in seed])
            z = _newton(F, J, [u0[0], u0[1], u0[2], overlap(u0)])
            if z is None:
                continue
            u = mp.matrix([z[0], z[1], z[2]])
            u = u / mp.norm(u)
            val = overlap(u)
            if best is None or val < best[0]:
                best = (val, u)
        if best is None:
            raise RuntimeError("poly support reference: no start converged")
        val, u = best
        Q1, c1 = Qsel(R1, ax1, u, 1)
        Q2, c2 = Qsel(R2, ax2, u, -1)
        s1 = o1 + Q1 * u / mp.sqrt((u.T * Q1 * u)[0])
        s2 = o2 - Q2 * u / mp.sqrt((u.T * Q2 * u)[0])
        return (val, np.array([float(v) for v in u]), np.array([float(v) for v in (s1 + s2) / 2]), (c1, c2))


def touching_pose(seed, ax1, ax2):
    """Random orientations and a random common normal u; body 2 placed so that its support point in -u
    meets body 1's in +u: the two convex bodies then touch exactly, with normal u. Returns the
    orientations, the unit centre line w, the touching distance t0 along it and u."""
    rng = np.random.default_rng(seed)
    q1, q2 = rng.normal(size=4), rng.normal(size=4)
    q1, q2 = q1 / np.linalg.norm(q1), q2 / np.linalg.norm(q2)
    u = rng.normal(size=3)
    u /= np.linalg.norm(u)
    c2 = np.zeros(3)
    for q, ax in ((q1, ax1), (q2, ax2)):
        w, x, y, z = q
        R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                      [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                      [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
        Q = R @ np.diag(np.square(ax)) @ R.T
        c2 += Q @ u / np.sqrt(u @ Q @ u)
    t0 = np.linalg.norm(c2)
    return q1, q2, c2 / t0, t0, u


def poly_touching(q1, ax1, q2, ax2, u):
    """Centre of mass of poly-ellipsoid 2 (six semi-axes ax2, octant frame q2) touching poly-ellipsoid 1
    (ax1, q1, centre of mass at the origin) with common normal u from 1 to 2: their octants' support
    points in +u and -u meet."""
    from dembench.shapes.polyellipsoid import poly_moments

    pts = []
    for q, ax, sign in ((q1, ax1, 1.0), (q2, ax2, -1.0)):
        R = _rot(q)
        R = np.array([[float(R[i, j]) for j in range(3)] for i in range(3)])
        v = R.T @ (sign * np.asarray(u, float))
        a = np.where(v >= 0, np.asarray(ax)[0::2], np.asarray(ax)[1::2])
        support = R @ (a ** 2 * v) / np.sqrt(((a * v) ** 2).sum())      # from the octant origin
        pts.append((support, R @ poly_moments(np.asarray(ax, float))[1]))
    (s1, c1), (s2, c2) = pts
    return -c1 + s1 - s2 + c2          # o1 = -c1 (body 1's centre of mass at 0); o2 = o1 + s1 - s2


def poly_touching_pose(seed, ax1, ax2):
    """Random orientations and common normal u for two poly-ellipsoids, body 2 touching body 1 (its
    centre of mass at the origin). Returns q1, q2, the unit centre line w, the touching distance t0 and u."""
    rng = np.random.default_rng(seed)
    q1, q2, u = rng.normal(size=4), rng.normal(size=4), rng.normal(size=3)
    q1, q2, u = q1 / np.linalg.norm(q1), q2 / np.linalg.norm(q2), u / np.linalg.norm(u)
    x = poly_touching(q1, ax1, q2, ax2, u)
    t0 = float(np.linalg.norm(x))
    return q1, q2, x / t0, t0, u

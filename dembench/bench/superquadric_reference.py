"""High-precision (mpmath, 50 digits) reference contacts of superquadrics, independent of dembench's solver.

A pose is built so that its answer is known exactly: random orientations and a random unit normal u; the
support points s1 of body 1 in +u and s2 of body 2 in -u, each checked to be one (on the surface F = 1, its
outward normal grad F parallel to the direction, to 40 digits: the implicit surface alone, not the support
map's formula, decides); body 2 placed so that s2 meets s1 (the bodies touch, common normal u) and then
moved by `delta` along -u. For a push small beside both radii of curvature at the touching point, u stays
the least-overlap direction and the penetration depth is delta exactly (overlap(u) = f0(u) + delta u.u', f0
>= 0 with its minimum 0 at u, and u.u' stationary at u); the contact point is the middle of s1 and s2 moved,
and R* comes from the curvature tensors P Hess F P / |grad F| of the two implicit surfaces there (hertz.py's
elliptical Hertz radius), never from the support map's Hessian.
"""
from __future__ import annotations

import mpmath as mp
import numpy as np

from .reference_contact import DPS, _rot


def _F(x, ax, n1, n2):
    """F (module docstring) at body-frame x, its gradient (3) and Hessian (3,3), in mpmath."""
    a, b, c = ax
    X, Y, Z = abs(x[0]) / a, abs(x[1]) / b, abs(x[2]) / c
    sx, sy, sz = mp.sign(x[0]), mp.sign(x[1]), mp.sign(x[2])
    g = X ** n2 + Y ** n2
    F = g ** (n1 / n2) + Z ** n1
    k = n1 / n2
    dg = [n2 * X ** (n2 - 1) * sx / a, n2 * Y ** (n2 - 1) * sy / b]
    grad = mp.matrix([k * g ** (k - 1) * dg[0], k * g ** (k - 1) * dg[1], n1 * Z ** (n1 - 1) * sz / c])
    H = mp.matrix(3, 3)
    d2 = [n2 * (n2 - 1) * X ** (n2 - 2) / a ** 2, n2 * (n2 - 1) * Y ** (n2 - 2) / b ** 2]
    for i in range(2):
        for j in range(2):
            H[i, j] = k * (k - 1) * g ** (k - 2) * dg[i] * dg[j] + (k * g ** (k - 1) * d2[i] if i == j else 0)
    H[2, 2] = n1 * (n1 - 1) * Z ** (n1 - 2) / c ** 2
    return F, grad, H


def support_point(ax, n1, n2, v):
    """The support point (mp 3-vector, body frame) of the superquadric in unit direction v (body frame),
    found by Newton on {grad F(x) = lam v, F(x) = 1} from the closed-form guess, then checked."""
    ax = [mp.mpf(float(t)) for t in ax]
    n1, n2 = mp.mpf(float(n1)), mp.mpf(float(n2))
    v = mp.matrix([mp.mpf(float(t)) if not isinstance(t, mp.mpf) else t for t in v])
    p1, p2 = n1 / (n1 - 1), n2 / (n2 - 1)
    w = [ax[k] * v[k] for k in range(3)]
    r = (abs(w[0]) ** p2 + abs(w[1]) ** p2) ** (1 / p2)
    h = (r ** p1 + abs(w[2]) ** p1) ** (1 / p1)
    x = mp.matrix([ax[0] * (r / h) ** (p1 - 1) * mp.sign(w[0]) * (abs(w[0]) / r) ** (p2 - 1),
                   ax[1] * (r / h) ** (p1 - 1) * mp.sign(w[1]) * (abs(w[1]) / r) ** (p2 - 1),
                   ax[2] * mp.sign(w[2]) * (abs(w[2]) / h) ** (p1 - 1)])
    for _ in range(40):
        F, grad, H = _F(x, ax, n1, n2)
        lam = mp.norm(grad)
        res = mp.matrix([grad[0] - lam * v[0], grad[1] - lam * v[1], grad[2] - lam * v[2], F - 1])
        if mp.norm(res) < mp.mpf(10) ** (-45):
            break
        J = mp.matrix(4, 4)
        for i in range(3):
            for j in range(3):
                J[i, j] = H[i, j]
            J[i, 3] = -v[i]
            J[3, i] = grad[i]
        z = mp.lu_solve(J, res)
        x = x - mp.matrix([z[0], z[1], z[2]])
    F, grad, _ = _F(x, ax, n1, n2)
    normal = grad / mp.norm(grad)
    if abs(F - 1) > mp.mpf(10) ** (-40) or mp.norm(normal - v) > mp.mpf(10) ** (-40):
        raise RuntimeError(f"superquadric reference: no support point in {[float(t) for t in v]}")
    return x


def _curvature(ax, n1, n2, x, R):
    """The curvature tensor P Hess F P / |grad F| (world, 3x3 mp) of the surface at body-frame point x."""
    _, grad, H = _F(x, [mp.mpf(float(t)) for t in ax], mp.mpf(float(n1)), mp.mpf(float(n2)))
    g = R * grad
    n = g / mp.norm(g)
    P = mp.eye(3) - n * n.T
    return P * (R * H * R.T) * P / mp.norm(g)


def hertz_radius(C):
    """R* of the relative curvature tensor C (float 3x3) by dembench's elliptical Hertz table (hertz.py: the
    law both the engine and this reference apply to the same curvatures)."""
    from dembench.shapes.hertz import TABLE, hertz_radius as radius

    tr = float(np.trace(C))
    prod = 0.5 * (tr * tr - float(np.trace(C @ C)))
    disc = max(0.25 * tr * tr - prod, 0.0) ** 0.5
    return radius(0.5 * tr + disc, 0.5 * tr - disc, TABLE)


def touching_pose(seed: int, ax1, form1, ax2, form2, delta: float):
    """A pose (module docstring): (q1, q2 (4,), x1 = 0, x2 (3,) m, depth delta m, normal u (3,), point (3,) m,
    R* m or inf where the two are flat there). ax: (a, b, c) m; form: (n1, n2)."""
    rng = np.random.default_rng(seed)
    q1, q2, u = rng.normal(size=4), rng.normal(size=4), rng.normal(size=3)
    q1, q2, u = q1 / np.linalg.norm(q1), q2 / np.linalg.norm(q2), u / np.linalg.norm(u)
    with mp.workdps(DPS):
        R1, R2 = _rot(q1), _rot(q2)
        um = mp.matrix([mp.mpf(float(t)) for t in u])
        um = um / mp.norm(um)
        b1 = support_point(ax1, *form1, R1.T * um)
        b2 = support_point(ax2, *form2, -(R2.T * um))
        s1, s2 = R1 * b1, R2 * b2
        x2 = s1 - s2 - um * mp.mpf(float(delta))         # body 2's centre: s2 meets s1, then pushed in by delta
        point = (s1 + x2 + s2) / 2
        C = _curvature(ax1, *form1, b1, R1) + _curvature(ax2, *form2, b2, R2)
        Cf = np.array([[float(C[i, j]) for j in range(3)] for i in range(3)])
        return (q1, q2, np.zeros(3), np.array([float(t) for t in x2]), float(delta), np.array([float(t) for t in um]),
                np.array([float(t) for t in point]), hertz_radius(Cf))

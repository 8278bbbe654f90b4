"""Slow, independent references the tests compare dembench against (plain NumPy / Python)."""
from __future__ import annotations

import math

import numpy as np


def pairs_reference(x: np.ndarray, r: np.ndarray, n_owned: int | None = None) -> set[tuple[int, int]]:
    """All i < j with |x_i - x_j| <= r_i + r_j, not both >= n_owned, by full NumPy distance matrix."""
    n = x.shape[0]
    n_owned = n if n_owned is None else n_owned
    out = set()
    for a in range(0, n, 500):             # row blocks keep the distance matrix small
        d2 = ((x[a:a + 500, None, :] - x[None, :, :]) ** 2).sum(axis=2)
        s = r[a:a + 500, None] + r[None, :]
        i, j = np.nonzero(d2 <= s * s)
        i += a
        keep = (i < j) & ((i < n_owned) | (j < n_owned))
        out.update(zip(i[keep].tolist(), j[keep].tolist()))
    return out


def damped_hertz_impact(m_star, r_star, e_star, gamma, v0, steps=200_000):
    """Head-on impact of the damped Hertz law, m* d'' = -max(0, K d^1.5 + gamma sqrt(m* 2E* sqrt(R* d)) d'),
    integrated in SI units by classical RK4 with a fixed fine step. Returns (contact time s, restitution)."""
    k = 4.0 / 3.0 * e_star * math.sqrt(r_star)
    t_guess = 2.868 * (m_star ** 2 / (r_star * e_star ** 2 * v0)) ** 0.2
    h = 4.0 * t_guess / steps

    def acc(d, u):
        if d <= 0.0:
            return 0.0
        f = k * d ** 1.5 + gamma * math.sqrt(m_star * 2.0 * e_star * math.sqrt(r_star * d)) * u
        return -max(f, 0.0) / m_star

    d, u, t = 0.0, v0, 0.0
    while True:
        k1 = (u, acc(d, u))
        k2 = (u + 0.5 * h * k1[1], acc(d + 0.5 * h * k1[0], u + 0.5 * h * k1[1]))
        k3 = (u + 0.5 * h * k2[1], acc(d + 0.5 * h * k2[0], u + 0.5 * h * k2[1]))
        k4 = (u + h * k3[1], acc(d + h * k3[0], u + h * k3[1]))
        dn = d + h / 6.0 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        un = u + h / 6.0 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        if dn <= 0.0 and un < 0.0:
            frac = d / (d - dn)          # linear interpolation of the crossing
            return t + frac * h, -un / v0
        d, u, t = dn, un, t + h
        if t > 20 * t_guess:
            raise RuntimeError("reference impact did not end")


def hertz_elliptic_overlap(load, r1, r2, e_star):
    """Exact Hertz approach (m) of two bodies whose relative principal radii are r1, r2 (m) under a normal
    load (N), E* = effective modulus (Pa) (Johnson 1985, ch. 4): the contact ellipse's eccentricity e solves
    B/A = (E(e)/(1 - e^2) - K(e)) / (K(e) - E(e)) with A = 1/(2 max r), B = 1/(2 min r), then
    a^3 = 3 P (K - E) / (2 pi e^2 E* A) and delta = 3 P K / (2 pi a E*). mpmath, 30 digits."""
    import mpmath as mp

    mp.mp.dps = 30
    A = mp.mpf(1) / (2 * max(r1, r2))
    B = mp.mpf(1) / (2 * min(r1, r2))
    P, E = mp.mpf(load), mp.mpf(e_star)
    if abs(B / A - 1) < mp.mpf("1e-20"):
        R = 1 / (2 * A)
        return float((3 * P / (4 * E * mp.sqrt(R))) ** (mp.mpf(2) / 3))

    def g(m):
        K, Ee = mp.ellipk(m), mp.ellipe(m)
        return (Ee / (1 - m) - K) / (K - Ee) - B / A

    m = mp.findroot(g, (mp.mpf("1e-12"), 1 - mp.mpf("1e-12")), solver="anderson")
    K, Ee = mp.ellipk(m), mp.ellipe(m)
    a = (3 * P * (K - Ee) / (2 * mp.pi * m * E * A)) ** (mp.mpf(1) / 3)
    return float(3 * P * K / (2 * mp.pi * a * E))


def _rect_potential(x, y):
    """x asinh(y/|x|) + y asinh(x/|y|): the corner term of the integral of 1/r over a rectangle
    (the x ln|x| + y ln|y| parts cancel between the four corners)."""
    ax, ay = np.abs(x), np.abs(y)
    t1 = np.where(ax > 0, x * np.arcsinh(y / np.where(ax > 0, ax, 1.0)), 0.0)
    t2 = np.where(ay > 0, y * np.arcsinh(x / np.where(ay > 0, ay, 1.0)), 0.0)
    return t1 + t2


def half_space_approach(gap, h, load, e_star, max_iter=100):
    """Approach (m) of a rigid-flat-against-elastic-half-space contact with initial gap profile gap (nx, ny)
    (m) on square cells of side h (m), under a normal load (N), E* (Pa): a boundary-element solve with
    uniform pressure per cell (Love 1929 influence coefficients) and an active-set iteration for
    p >= 0, gap + u - delta >= 0, complementarity, sum p h^2 = load (Johnson 1985, ch. 5; Kalker 1990).
    Returns (delta, pressure (nx, ny) Pa)."""
    nx, ny = gap.shape
    ox = np.arange(-(nx - 1), nx) * h
    oy = np.arange(-(ny - 1), ny) * h
    X, Y = np.meshgrid(ox, oy, indexing="ij")
    a = 0.5 * h
    kernel = (_rect_potential(X + a, Y + a) - _rect_potential(X - a, Y + a) - _rect_potential(X + a, Y - a)
              + _rect_potential(X - a, Y - a)) / (math.pi * e_star)
    ii, jj = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    ii, jj = ii.ravel(), jj.ravel()
    K = kernel[ii[:, None] - ii[None, :] + nx - 1, jj[:, None] - jj[None, :] + ny - 1]
    g = gap.ravel()
    active = g <= np.quantile(g, 0.2)
    for _ in range(max_iter):
        idx = np.flatnonzero(active)
        m = len(idx)
        A = np.zeros((m + 1, m + 1))
        A[:m, :m] = K[np.ix_(idx, idx)]
        A[:m, m] = -1.0
        A[m, :m] = h * h
        sol = np.linalg.solve(A, np.concatenate([-g[idx], [load]]))
        p = np.zeros_like(g)
        p[idx] = sol[:m]
        delta = sol[m]
        separation = g + K @ p - delta
        leave = active & (p < 0)
        enter = ~active & (separation < 0)
        if not leave.any() and not enter.any():
            return float(delta), p.reshape(nx, ny)
        active = (active & ~leave) | enter
    raise RuntimeError("half_space_approach: active set did not settle")


def quadrant_profile_approach(kx, ky, load, e_star, cells=45):
    """Approach (m) of a piecewise-parabolic gap 0.5 (kx(x) x^2 + ky(y) y^2) with curvatures
    kx = (k for x >= 0, k for x < 0), ky alike (1/m), on an elastic half-space, by half_space_approach on a
    cells x cells grid sized to the contact."""
    k_min = min(*kx, *ky)
    r = 1.0 / k_min
    reach = math.sqrt(r * (3 * load / (4 * e_star * math.sqrt(r))) ** (2 / 3))   # Hertz radius at k_min
    h = 2.6 * reach / cells
    c = (np.arange(cells) - 0.5 * (cells - 1)) * h
    X, Y = np.meshgrid(c, c, indexing="ij")
    gap = 0.5 * (np.where(X >= 0, kx[0], kx[1]) * X ** 2 + np.where(Y >= 0, ky[0], ky[1]) * Y ** 2)
    return half_space_approach(gap, h, load, e_star)[0]

"""Slow, independent references the tests compare dembench against (plain NumPy / Python)."""
from __future__ import annotations

import math

import numpy as np


def pairs_reference(x: np.ndarray, r: np.ndarray, n_owned: int | None = None) -> set[tuple[int, int]]:
    """All i < j with |x_i - x_j| <= r_i + r_j, not both >= n_owned, by full NumPy distance matrix."""
    n = x.shape[0]
    n_owned = n if n_owned is None else n_owned
    if n < 2:
        return set()
    d2 = ((x[:, None, :] - x[None, :, :]) ** 2).sum(axis=2)
    s = r[:, None] + r[None, :]
    i, j = np.nonzero(np.triu(d2 <= s * s, k=1))
    keep = (i < n_owned) | (j < n_owned)
    return set(zip(i[keep].tolist(), j[keep].tolist()))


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

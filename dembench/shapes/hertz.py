"""Effective radius of an elliptical Hertz contact from the two relative principal curvatures.

For relative principal curvatures k1 >= k2 (1/m) of the gap h = (k1 x^2 + k2 y^2) / 2, Hertz's solution
(Johnson 1985, ch. 4) gives P = 4/3 E* sqrt(R*) delta^1.5 exactly with
    R* = (pi^2 / 4) (K - E) / (K^3 e^2 A),   A = k2 / 2,
where K(e), E(e) are complete elliptic integrals of the contact ellipse's eccentricity e, found from
    k1 / k2 = (E / (1 - e^2) - K) / (K - E).
R* / sqrt(1 / (k1 k2)) depends on rho = k1 / k2 only; it is tabulated once (AGM elliptic integrals,
bisection for e) on log rho in [0, 16] and interpolated. It is 1 for spheres and 1.072 at rho = 3.7
(an ellipsoid 1:0.8:0.6 resting on its b axis), where the Gaussian mean alone errs by 1.4% in overlap;
the table reproduces the exact elliptic-integral solution to ~2e-6 in overlap up to rho = 10^6.
"""
import math

import numpy as np
from numba import njit

_LOG_RHO_MAX = 16.0
_N = 801


@njit(cache=True)
def _elliptic_ke(m, t):
    """Complete elliptic integrals K(m), E(m) of parameter m = e^2 (t = 1 - m, given separately for
    accuracy near m = 1) by the arithmetic-geometric mean."""
    a, b = 1.0, math.sqrt(t)
    c2 = m
    total = 0.5 * c2
    power = 0.5
    for _ in range(40):
        an = 0.5 * (a + b)
        c = 0.5 * (a - b)
        b = math.sqrt(a * b)
        a = an
        power *= 2.0
        total += power * c * c
        if abs(c) < 1e-17 * a:
            break
    k = math.pi / (2.0 * a)
    return k, k * (1.0 - total)


@njit(cache=True)
def _correction(rho):
    """R* sqrt(k1 k2) for curvature ratio rho = k1/k2 >= 1."""
    if rho <= 1.0 + 1e-9:
        return 1.0
    lo, hi = -80.0, math.log(1.0 - 1e-8)      # log(1 - m)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        t = math.exp(mid)
        m = -math.expm1(mid)
        k, e = _elliptic_ke(m, t)
        g = (e / t - k) / (k - e) if k > e else 1.0
        if g > rho:
            lo = mid
        else:
            hi = mid
    mid = 0.5 * (lo + hi)
    m = -math.expm1(mid)
    k, e = _elliptic_ke(m, math.exp(mid))
    # R* = (pi^2/4)(K - E)/(K^3 m A), A = k2/2; times sqrt(k1 k2) = k2 sqrt(rho)
    return (math.pi ** 2 / 2.0) * (k - e) / (k ** 3 * m) * math.sqrt(rho)


@njit(cache=True)
def _table():
    t = np.empty(_N)
    for i in range(_N):
        t[i] = _correction(math.exp(_LOG_RHO_MAX * i / (_N - 1)))
    return t


TABLE = _table()


@njit(cache=True, inline="always")
def hertz_radius(k1, k2, table):
    """R* (m) of an elliptical Hertz contact with relative principal curvatures k1, k2 (1/m), both > 0;
    inf when the gap is not curved both ways."""
    if not (k1 > 0.0 and k2 > 0.0):
        return math.inf
    if k1 < k2:
        k1, k2 = k2, k1
    u = math.log(k1 / k2) / _LOG_RHO_MAX * (table.shape[0] - 1)
    if u >= table.shape[0] - 1:
        c = table[table.shape[0] - 1]
    else:
        i = int(u)
        f = u - i
        c = table[i] * (1.0 - f) + table[i + 1] * f
    return c / math.sqrt(k1 * k2)

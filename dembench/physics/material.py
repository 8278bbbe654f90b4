"""Contact-law constants from a material, damping from a restitution coefficient, critical time step.

Identical bodies of Young's modulus E and Poisson ratio nu, and walls of the same material:
    E* = E / (2 (1 - nu^2)),  G* = G / (2 (2 - nu)),  G = E / (2 (1 + nu))
Hertz:     F_n = 4/3 E* sqrt(R*) delta^1.5,   normal stiffness S_n = dF/ddelta = 2 E* sqrt(R* delta)
Mindlin:   k_t = S_t = 8 G* sqrt(R* delta)
Damping:   eta = gamma sqrt(m* S) on both normal and tangential relative velocity (the LIGGGHTS form),
           with gamma chosen so the Hertz contact returns exactly the requested restitution (see
           `damping_for_restitution`); the normal force is never attractive.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass

from numba import njit


@dataclass(frozen=True)
class ContactLaw:
    """Constants the force kernels take: E*, G* (Pa), damping factor gamma (-), friction mu (-)."""

    e_star: float
    g_star: float
    gamma: float
    friction: float

    @classmethod
    def from_material(cls, m) -> "ContactLaw":
        """The constants of a config.Material: E* = E / 2(1 - nu^2), G* = G / 2(2 - nu), gamma from the
        restitution coefficient (damping_for_restitution)."""
        g = m.youngs_modulus / (2.0 * (1.0 + m.poisson_ratio))
        return cls(e_star=m.youngs_modulus / (2.0 * (1.0 - m.poisson_ratio ** 2)),
                   g_star=g / (2.0 * (2.0 - m.poisson_ratio)),
                   gamma=damping_for_restitution(m.restitution), friction=m.friction)


@njit(cache=True)
def _damped_hertz_acc(y, u, c):
    if y <= 0.0:
        return 0.0
    a = y ** 1.5 + c * y ** 0.25 * u
    return -a if a > 0.0 else 0.0


@njit(cache=True)
def _hertz_restitution(gamma, h):
    """Restitution of the damped Hertz impact in units where m* = K = v0 = 1:
    xi'' = -max(0, xi^1.5 + c xi^0.25 xi'), c = gamma sqrt(1.5); RK4 with step h until xi returns to 0
    (0 if it has not after 10^6 steps: over-damped)."""
    c = gamma * math.sqrt(1.5)
    y, u = 0.0, 1.0
    for _ in range(1_000_000):
        k1y, k1u = u, _damped_hertz_acc(y, u, c)
        k2y, k2u = u + 0.5 * h * k1u, _damped_hertz_acc(y + 0.5 * h * k1y, u + 0.5 * h * k1u, c)
        k3y, k3u = u + 0.5 * h * k2u, _damped_hertz_acc(y + 0.5 * h * k2y, u + 0.5 * h * k2u, c)
        k4y, k4u = u + h * k3u, _damped_hertz_acc(y + h * k3y, u + h * k3u, c)
        y += h / 6.0 * (k1y + 2 * k2y + 2 * k3y + k4y)
        u += h / 6.0 * (k1u + 2 * k2u + 2 * k3u + k4u)
        if y <= 0.0 and u < 0.0:
            return -u
    return 0.0


@functools.lru_cache(maxsize=64)      # a bisection over RK4 impacts: seconds for e near 0, the same each time
def damping_for_restitution(e: float, tol: float = 1e-10) -> float:
    """The damping factor gamma for which a Hertz contact with eta = gamma sqrt(m* S_n) rebounds with
    restitution e (independent of speed, mass, radius and stiffness for this damping form)."""
    if e >= 1.0:
        return 0.0
    if not 0.0 < e < 1.0:
        raise ValueError(f"restitution = {e}: must be in (0, 1]")
    lo, hi = 0.0, 1.0
    while _hertz_restitution(hi, 1e-3) > e:
        hi *= 2.0
    while hi - lo > tol * max(1.0, hi):
        mid = 0.5 * (lo + hi)
        if _hertz_restitution(mid, 1e-3) > e:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def rayleigh_time(radius: float, density: float, youngs_modulus: float, poisson_ratio: float) -> float:
    """Rayleigh time step (s) of a particle of this radius (m): pi r sqrt(rho/G) / (0.1631 nu + 0.8766)."""
    g = youngs_modulus / (2.0 * (1.0 + poisson_ratio))
    return math.pi * radius * math.sqrt(density / g) / (0.1631 * poisson_ratio + 0.8766)


def hertz_max_overlap(m_star: float, r_star: float, e_star: float, speed: float) -> float:
    """Largest overlap (m) of an undamped Hertz impact at relative normal speed `speed` (m/s)."""
    return (15.0 * m_star * speed ** 2 / (16.0 * e_star * math.sqrt(r_star))) ** 0.4


def hertz_contact_time(m_star: float, r_star: float, e_star: float, speed: float) -> float:
    """Duration (s) of an undamped Hertz impact: 2.868 (m*^2 / (R* E*^2 v))^(1/5)."""
    return 2.868 * (m_star ** 2 / (r_star * e_star ** 2 * speed)) ** 0.2


def damped_step_factor(gamma: float) -> float:
    """omega dt at the stability limit of the explicit dashpot, over the undamped limit 2: sqrt(1 + z^2) - z
    with the damping ratio z = gamma / 2 (eta = gamma sqrt(m* S) is z times the critical 2 sqrt(m* S)).

    Velocity Verlet evaluates the dashpot at the half-kicked velocity, so a contact of stiffness S, mass m*
    and damping eta steps as the leapfrog x+ - 2x + x- = -h^2 x - 2 z h (x - x-), h = omega dt, omega =
    sqrt(S/m*). Its characteristic polynomial z^2 + (h^2 + 2 z h - 2) z + (1 - 2 z h) has both roots in the
    unit circle (Jury) iff z h <= 1 and h^2 + 4 z h <= 4, i.e. h <= 2 (sqrt(1 + z^2) - z), which is the
    tighter of the two for every z >= 0 (docs/physics.md). Undamped (z = 0): h <= 2."""
    z = 0.5 * gamma
    return math.sqrt(1.0 + z * z) - z


@dataclass(frozen=True)
class CriticalStep:
    """The critical time step and its two ingredients (s)."""

    dt: float          # min(rayleigh, hertz)
    rayleigh: float    # Rayleigh time of the smallest particle
    hertz: float       # the damped central-difference limit 2 sqrt(m*/S_n) damped_step_factor(gamma) at
                       # the largest expected impact overlap
    speed: float       # impact speed assumed for the Hertz limit (m/s)
    damping: float = 1.0   # damped_step_factor(gamma): the Hertz limit over the undamped one


def critical_time_step(r_min: float, m_min: float, material, law: ContactLaw, speed: float) -> CriticalStep:
    """Critical step for the smallest particle (radius r_min, mass m_min) of a scene whose largest
    relative impact speed is `speed` (m/s): a time step above it is unstable or cannot resolve contacts. The
    Hertz limit counts the dashpot the restitution implies (damped_step_factor: 0.895 of the undamped limit
    at e = 0.7, 0.0037 at e = 1e-6)."""
    t_r = rayleigh_time(r_min, material.density, material.youngs_modulus, material.poisson_ratio)
    speed = max(speed, 1e-3)
    # a wall contact (m* = m, R* = r) is stiffer per unit mass than a pair of equal spheres
    delta = hertz_max_overlap(m_min, r_min, law.e_star, speed)
    s_n = 2.0 * law.e_star * math.sqrt(r_min * delta)
    factor = damped_step_factor(law.gamma)
    t_h = 2.0 * math.sqrt(m_min / s_n) * factor
    return CriticalStep(dt=min(t_r, t_h), rayleigh=t_r, hertz=t_h, speed=speed, damping=factor)

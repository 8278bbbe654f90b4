"""Motion update: central difference in velocity-Verlet form (kick, drift, forces, kick), so that
velocities are known at whole steps:  v += F/m dt/2;  x += v dt;  (forces);  v += F/m dt/2.

Rotation. Spheres (kind 0): w += T/I dt/2, orientation not integrated (it changes nothing).
Other bodies: the kick adds the torque to the angular momentum, L += T dt/2, in the world frame; the
drift is the free rigid rotor over dt by the symplectic splitting of its kinetic energy into rotations
about the three body axes, R1(dt/2) R2(dt/2) R3(dt) R2(dt/2) R1(dt/2) (Dullweber, Leimkuhler &
McLachlan 1997; NO_SQUISH, Miller et al. 2002): |L| is kept exactly, the energy error stays bounded, and
Euler's equations (with the gyroscopic term) hold; q is renormalised after each step.
Angular velocity w (world) is the stored state: L_body = I * (R^T w), w = R (L_body / I).
"""
import math

import numpy as np
from numba import njit

from ..quaternion import rotate_body_axis, to_matrix


@njit(cache=True)
def reset_forces(f, t, mass, g, n_owned):
    """f = m g (gravity), t = 0 for rows < n_owned. f, t (n,3) N and N m; mass (n,) kg; g (3,) m/s^2."""
    for i in range(n_owned):
        for d in range(3):
            f[i, d] = mass[i] * g[d]
            t[i, d] = 0.0


@njit(cache=True)
def kick(v, w, f, t, mass, inertia, q, kind, h, n_owned, alpha):
    """v += f/m h and the torque impulse t h on the angular momentum, rows < n_owned (h in s).

    alpha > 0 applies Cundall's local damping, f_d - alpha |f_d| sign(v_d) per component (likewise for
    torques against w): a preparation tool for quasi-static packing, off (0) in dynamic runs."""
    R = np.empty((3, 3))
    td = np.empty(3)
    wb = np.empty(3)
    for i in range(n_owned):
        a = h / mass[i]
        for d in range(3):
            fd, td[d] = f[i, d], t[i, d]
            if alpha > 0.0:
                fd -= alpha * abs(fd) * np.sign(v[i, d])
                td[d] -= alpha * abs(td[d]) * np.sign(w[i, d])
            v[i, d] += fd * a
        if kind[i] == 0:
            b = h / inertia[i, 0]
            for d in range(3):
                w[i, d] += td[d] * b
            continue
        to_matrix(q[i], R)
        for k in range(3):   # body frame: L_k += (R^T t)_k h, then w = R (L / I)
            lk = inertia[i, k] * (R[0, k] * w[i, 0] + R[1, k] * w[i, 1] + R[2, k] * w[i, 2])
            lk += (R[0, k] * td[0] + R[1, k] * td[1] + R[2, k] * td[2]) * h
            wb[k] = lk / inertia[i, k]
        for d in range(3):
            w[i, d] = R[d, 0] * wb[0] + R[d, 1] * wb[1] + R[d, 2] * wb[2]


@njit(cache=True, inline="always")
def _rotor_substep(q, L, inertia, k, h):
    """Free rotation about body axis k for time h: q <- q exp(theta/2 e_k), L_body <- R_k(-theta) L_body."""
    theta = h * L[k] / inertia[k]
    rotate_body_axis(q, k, theta)
    c, s = math.cos(theta), math.sin(theta)
    a, b = (k + 1) % 3, (k + 2) % 3
    la, lb = L[a], L[b]
    L[a] = c * la + s * lb
    L[b] = -s * la + c * lb


@njit(cache=True)
def drift(x, v, w, q, inertia, kind, dt, n_owned):
    """x += v dt; non-spheres rotate freely for dt (see module docstring). Rows < n_owned.
    Returns the first row whose new position or orientation is not finite, else -1."""
    bad = -1
    R = np.empty((3, 3))
    L = np.empty(3)
    for i in range(n_owned):
        for d in range(3):
            x[i, d] += v[i, d] * dt
        if kind[i] != 0:
            to_matrix(q[i], R)
            for k in range(3):
                L[k] = inertia[i, k] * (R[0, k] * w[i, 0] + R[1, k] * w[i, 1] + R[2, k] * w[i, 2])
            qi = q[i]
            _rotor_substep(qi, L, inertia[i], 0, 0.5 * dt)
            _rotor_substep(qi, L, inertia[i], 1, 0.5 * dt)
            _rotor_substep(qi, L, inertia[i], 2, dt)
            _rotor_substep(qi, L, inertia[i], 1, 0.5 * dt)
            _rotor_substep(qi, L, inertia[i], 0, 0.5 * dt)
            norm = math.sqrt(qi[0] ** 2 + qi[1] ** 2 + qi[2] ** 2 + qi[3] ** 2)
            for k in range(4):
                qi[k] /= norm
            to_matrix(qi, R)
            for d in range(3):
                w[i, d] = (R[d, 0] * L[0] / inertia[i, 0] + R[d, 1] * L[1] / inertia[i, 1]
                           + R[d, 2] * L[2] / inertia[i, 2])
            if bad < 0 and not math.isfinite(norm):
                bad = i
        if bad < 0 and not (math.isfinite(x[i, 0]) and math.isfinite(x[i, 1]) and math.isfinite(x[i, 2])):
            bad = i
    return bad

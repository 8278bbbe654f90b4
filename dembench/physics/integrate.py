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

from ..particles import SPHERE



@njit(cache=True)
def reset_forces(f, t, mass, g, n_owned):
    """f = m g (gravity), t = 0 for rows < n_owned. f, t (n,3) N and N m; mass (n,) kg; g (3,) m/s^2."""
    for i in range(n_owned):
        for d in range(3):
            f[i, d] = mass[i] * g[d]
            t[i, d] = 0.0


@njit(cache=True, inline="always")
def _matrix(w, x, y, z):
    """The rotation matrix of unit quaternion (w, x, y, z) as nine scalars, row-major. (Scalars, not a
    (3,3) scratch array: passing array views to helpers costs two atomic reference counts each.)"""
    return (1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y),
            2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x),
            2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y))


@njit(cache=True, inline="always")
def _rotor_substep(w, x, y, z, l0, l1, l2, i0, i1, i2, k, h):
    """Free rotation about body axis k for time h: q <- q exp(theta/2 e_k), L_body <- R_k(-theta) L_body,
    theta = h L_k / I_k. Returns the new (w, x, y, z, l0, l1, l2)."""
    lk = l0 if k == 0 else (l1 if k == 1 else l2)
    ik = i0 if k == 0 else (i1 if k == 1 else i2)
    theta = h * lk / ik
    c, s = math.cos(0.5 * theta), math.sin(0.5 * theta)
    cf, sf = c * c - s * s, 2.0 * s * c          # cos, sin of theta from the half angle
    if k == 0:
        return c * w - s * x, c * x + s * w, c * y + s * z, c * z - s * y, l0, cf * l1 + sf * l2, -sf * l1 + cf * l2
    if k == 1:
        return c * w - s * y, c * x - s * z, c * y + s * w, c * z + s * x, -sf * l2 + cf * l0, l1, cf * l2 + sf * l0
    return c * w - s * z, c * x + s * y, c * y - s * x, c * z + s * w, cf * l0 + sf * l1, -sf * l0 + cf * l1, l2


@njit(cache=True)
def _advance(x, v, w, q, f, t, mass, inertia, kind, g, h, dt, n_owned, alpha):
    """Rows < n_owned: the half-kick v += f/m h, L += t h (Cundall local damping alpha > 0 on each
    component); with positions x (not None), then the drift over dt and f = m g, t = 0 for the next force
    phase (x and g None: the kick alone; numba compiles the two apart). One pass over the rows; returns the
    first row whose state is not finite, else -1."""
    bad = -1
    for i in range(n_owned):
        a = h / mass[i]
        t0, t1, t2 = t[i, 0], t[i, 1], t[i, 2]
        f0, f1, f2 = f[i, 0], f[i, 1], f[i, 2]
        if alpha > 0.0:
            f0 -= alpha * abs(f0) * np.sign(v[i, 0])
            f1 -= alpha * abs(f1) * np.sign(v[i, 1])
            f2 -= alpha * abs(f2) * np.sign(v[i, 2])
            t0 -= alpha * abs(t0) * np.sign(w[i, 0])
            t1 -= alpha * abs(t1) * np.sign(w[i, 1])
            t2 -= alpha * abs(t2) * np.sign(w[i, 2])
        v0, v1, v2 = v[i, 0] + f0 * a, v[i, 1] + f1 * a, v[i, 2] + f2 * a
        v[i, 0], v[i, 1], v[i, 2] = v0, v1, v2
        w0, w1, w2 = w[i, 0], w[i, 1], w[i, 2]
        if kind[i] == SPHERE:
            b = h / inertia[i, 0]
            w[i, 0], w[i, 1], w[i, 2] = w0 + t0 * b, w1 + t1 * b, w2 + t2 * b
        else:
            # angular momentum in the body frame, L_k = I_k (R^T w)_k + (R^T t)_k h
            qw, qx, qy, qz = q[i, 0], q[i, 1], q[i, 2], q[i, 3]
            r00, r01, r02, r10, r11, r12, r20, r21, r22 = _matrix(qw, qx, qy, qz)
            i0, i1, i2 = inertia[i, 0], inertia[i, 1], inertia[i, 2]
            l0 = i0 * (r00 * w0 + r10 * w1 + r20 * w2) + (r00 * t0 + r10 * t1 + r20 * t2) * h
            l1 = i1 * (r01 * w0 + r11 * w1 + r21 * w2) + (r01 * t0 + r11 * t1 + r21 * t2) * h
            l2 = i2 * (r02 * w0 + r12 * w1 + r22 * w2) + (r02 * t0 + r12 * t1 + r22 * t2) * h
            if x is not None:
                qw, qx, qy, qz, l0, l1, l2 = _rotor_substep(qw, qx, qy, qz, l0, l1, l2, i0, i1, i2, 0, 0.5 * dt)
                qw, qx, qy, qz, l0, l1, l2 = _rotor_substep(qw, qx, qy, qz, l0, l1, l2, i0, i1, i2, 1, 0.5 * dt)
                qw, qx, qy, qz, l0, l1, l2 = _rotor_substep(qw, qx, qy, qz, l0, l1, l2, i0, i1, i2, 2, dt)
                qw, qx, qy, qz, l0, l1, l2 = _rotor_substep(qw, qx, qy, qz, l0, l1, l2, i0, i1, i2, 1, 0.5 * dt)
                qw, qx, qy, qz, l0, l1, l2 = _rotor_substep(qw, qx, qy, qz, l0, l1, l2, i0, i1, i2, 0, 0.5 * dt)
                norm = math.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
                qw, qx, qy, qz = qw / norm, qx / norm, qy / norm, qz / norm
                q[i, 0], q[i, 1], q[i, 2], q[i, 3] = qw, qx, qy, qz
                r00, r01, r02, r10, r11, r12, r20, r21, r22 = _matrix(qw, qx, qy, qz)
                if bad < 0 and not math.isfinite(norm):
                    bad = i
            b0, b1, b2 = l0 / i0, l1 / i1, l2 / i2       # w = R (L / I)
            w[i, 0] = r00 * b0 + r01 * b1 + r02 * b2
            w[i, 1] = r10 * b0 + r11 * b1 + r12 * b2
            w[i, 2] = r20 * b0 + r21 * b1 + r22 * b2
        if x is not None:
            x0, x1, x2 = x[i, 0] + v0 * dt, x[i, 1] + v1 * dt, x[i, 2] + v2 * dt
            x[i, 0], x[i, 1], x[i, 2] = x0, x1, x2
            if bad < 0 and not (math.isfinite(x0) and math.isfinite(x1) and math.isfinite(x2)):
                bad = i
            m = mass[i]
            f[i, 0], f[i, 1], f[i, 2] = m * g[0], m * g[1], m * g[2]
            t[i, 0] = 0.0
            t[i, 1] = 0.0
            t[i, 2] = 0.0
    return bad


def kick(v, w, f, t, mass, inertia, q, kind, h, n_owned, alpha):
    """v += f/m h and the torque impulse t h on the angular momentum, rows < n_owned (h in s).

    alpha > 0 applies Cundall's local damping, f_d - alpha |f_d| sign(v_d) per component (likewise for
    torques against w): a preparation tool for quasi-static packing, off (0) in dynamic runs."""
    _advance(None, v, w, q, f, t, mass, inertia, kind, None, h, 0.0, n_owned, alpha)


def kick_drift(x, v, w, q, f, t, mass, inertia, kind, g, h, dt, n_owned, alpha):
    """The start of a step in one pass over the rows < n_owned: kick(h), the drift over dt (x += v dt,
    non-spheres rotate freely: see the module docstring), then f = m g, t = 0 for the force phase to
    accumulate into. Returns the first row whose position or orientation is not finite, else -1."""
    return _advance(x, v, w, q, f, t, mass, inertia, kind, g, h, dt, n_owned, alpha)


@njit(cache=True, fastmath=True)
def largest_travel(v, w, r_bound, inv_smallest2, n_owned):
    """The largest sqrt(|v|^2 + (|w| r_bound)^2) / smallest over rows < n_owned (1/s): a body's speed,
    translation and the turn of its bounding sphere's surface, in smallest radii per second (times dt: the
    travel of one step). inv_smallest2 (n,): 1 / smallest radius^2 (m^-2). A separate pass (fastmath: a
    guard, not the state) keeps the motion update's loop vectorised."""
    worst = 0.0
    for i in range(n_owned):
        rb = r_bound[i]
        t = (v[i, 0] * v[i, 0] + v[i, 1] * v[i, 1] + v[i, 2] * v[i, 2]
             + (w[i, 0] * w[i, 0] + w[i, 1] * w[i, 1] + w[i, 2] * w[i, 2]) * rb * rb) * inv_smallest2[i]
        worst = max(worst, t)
    return math.sqrt(worst)

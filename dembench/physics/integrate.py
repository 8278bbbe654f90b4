"""Motion update: central difference (leapfrog) in its velocity-Verlet form, kick-drift-kick, so that
velocities are known at whole steps:  v += F/m dt/2;  x += v dt;  (forces);  v += F/m dt/2.
Spheres rotate with w += T/I dt/2 (isotropic inertia; a sphere's orientation changes nothing and is
not integrated)."""
import math

import numpy as np
from numba import njit


@njit(cache=True)
def reset_forces(f, t, mass, g, n_owned):
    """f = m g (gravity), t = 0 for rows < n_owned. f, t (n,3) N and N m; mass (n,) kg; g (3,) m/s^2."""
    for i in range(n_owned):
        for d in range(3):
            f[i, d] = mass[i] * g[d]
            t[i, d] = 0.0


@njit(cache=True)
def kick_spheres(v, w, f, t, mass, inertia, h, n_owned, alpha):
    """v += f/m h, w += t/I h for rows < n_owned (h in s; inertia (n,3), isotropic for spheres).

    alpha > 0 applies Cundall's local damping, f_d - alpha |f_d| sign(v_d) per component (and likewise
    for torques): a preparation tool for quasi-static packing, off (0) in dynamic runs."""
    for i in range(n_owned):
        a = h / mass[i]
        b = h / inertia[i, 0]
        for d in range(3):
            fd, td = f[i, d], t[i, d]
            if alpha > 0.0:
                fd -= alpha * abs(fd) * np.sign(v[i, d])
                td -= alpha * abs(td) * np.sign(w[i, d])
            v[i, d] += fd * a
            w[i, d] += td * b


@njit(cache=True)
def drift(x, v, dt, n_owned):
    """x += v dt for rows < n_owned; returns the first row whose new position is not finite, else -1."""
    bad = -1
    for i in range(n_owned):
        for d in range(3):
            x[i, d] += v[i, d] * dt
        if bad < 0 and not (math.isfinite(x[i, 0]) and math.isfinite(x[i, 1]) and math.isfinite(x[i, 2])):
            bad = i
    return bad

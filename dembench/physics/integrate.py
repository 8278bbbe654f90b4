"""Motion update: central difference (leapfrog) in its velocity-Verlet form, kick-drift-kick, so that
velocities are known at whole steps:  v += F/m dt/2;  x += v dt;  (forces);  v += F/m dt/2.
Spheres rotate with w += T/I dt/2 (isotropic inertia; a sphere's orientation changes nothing and is
not integrated)."""
import math

from numba import njit


@njit(cache=True)
def reset_forces(f, t, mass, g, n_owned):
    """f = m g (gravity), t = 0 for rows < n_owned. f, t (n,3) N and N m; mass (n,) kg; g (3,) m/s^2."""
    for i in range(n_owned):
        for d in range(3):
            f[i, d] = mass[i] * g[d]
            t[i, d] = 0.0


@njit(cache=True)
def kick_spheres(v, w, f, t, mass, inertia, h, n_owned):
    """v += f/m h, w += t/I h for rows < n_owned (h in s; inertia (n,3), isotropic for spheres)."""
    for i in range(n_owned):
        a = h / mass[i]
        b = h / inertia[i, 0]
        for d in range(3):
            v[i, d] += f[i, d] * a
            w[i, d] += t[i, d] * b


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

"""Sphere-sphere contact: analytic. Overlap delta = r_i + r_j - |x_j - x_i|, normal along the centre line,
contact point midway through the overlap, R* = r_i r_j / (r_i + r_j). Cost: a few ns per pair."""
import math

import numpy as np
from numba import njit

from ..kinds import SPHERE
from .shape import SPHERES, Shape


@njit(cache=True, inline="always")
def sphere_gap(dx, dy, dz, ri, rj):
    """(depth, nx, ny, nz, R*) for spheres of radii ri, rj with centre j - centre i = (dx, dy, dz); depth <= 0
    when apart (then the normal is undefined). Scalars only: row views of arrays cost a reference count
    each in a hot loop."""
    d = math.sqrt(dx * dx + dy * dy + dz * dz)
    depth = ri + rj - d
    if depth <= 0.0 or d == 0.0:
        return depth, 0.0, 0.0, 0.0, 0.0
    return depth, dx / d, dy / d, dz / d, ri * rj / (ri + rj)


@njit(cache=True, inline="always")
def sphere_rows(x, r, i, j):
    """(depth, nx, ny, nz, px, py, pz, R*) of spheres i, j of centres x (n,3) and radii r (n,): the contact
    point midway through the overlap; depth <= 0 or R* = 0 when they do not touch."""
    dep, nx, ny, nz, rs = sphere_gap(x[j, 0] - x[i, 0], x[j, 1] - x[i, 1], x[j, 2] - x[i, 2], r[i], r[j])
    s = r[i] - 0.5 * dep
    return dep, nx, ny, nz, x[i, 0] + s * nx, x[i, 1] + s * ny, x[i, 2] + s * nz, rs


@njit(cache=True)
def sphere_pair(xi, ri, xj, rj):
    """(depth, nx, ny, nz, R*) for two spheres of centres xi, xj (3,) and radii ri, rj (m)."""
    return sphere_gap(xj[0] - xi[0], xj[1] - xi[1], xj[2] - xi[2], ri, rj)


@njit(cache=True)
def _resolve_spheres(x, r, pairs, ci, cj, depth, normal, point, radius):
    """Resolve candidate pairs (m,2) of spheres with centres x (n,3), radii r (n,); writes touching ones
    into the contact arrays (capacity >= m) and returns their count."""
    c = 0
    for k in range(pairs.shape[0]):
        i, j = pairs[k, 0], pairs[k, 1]
        dep, nx, ny, nz, rs = sphere_gap(x[j, 0] - x[i, 0], x[j, 1] - x[i, 1], x[j, 2] - x[i, 2], r[i], r[j])
        if dep <= 0.0 or rs == 0.0:
            continue
        ci[c] = i
        cj[c] = j
        depth[c] = dep
        normal[c, 0] = nx
        normal[c, 1] = ny
        normal[c, 2] = nz
        s = r[i] - 0.5 * dep
        point[c, 0] = x[i, 0] + s * nx
        point[c, 1] = x[i, 1] + s * ny
        point[c, 2] = x[i, 2] + s * nz
        radius[c] = rs
        c += 1
    return c


@njit(cache=True, inline="always")
def support(ax6, form, inv, vx, vy, vz):
    """The Shape contract's support map of a sphere (radius ax6[0]): h = r |v|, s = r v / |v|,
    Hess h = r (I - v v^T / |v|^2) / |v|."""
    n = math.sqrt(vx * vx + vy * vy + vz * vz)
    r = ax6[0] * inv
    ux, uy, uz, k = vx / n, vy / n, vz / n, r / n
    return (r * n, r * ux, r * uy, r * uz, k * (1.0 - ux * ux), -k * ux * uy, -k * ux * uz, k * (1.0 - uy * uy),
            -k * uy * uz, k * (1.0 - uz * uz))


def mass_properties(axes, form, members, density):
    """The Shape contract's mass properties of solid spheres: m = 4/3 pi r^3 rho, I = 2/5 m r^2."""
    r = axes[:, 0]
    mass = density * 4.0 / 3.0 * np.pi * r ** 3
    m = r.shape[0]
    return (mass, np.repeat((0.4 * mass * r * r)[:, None], 3, axis=1), r.copy(), np.zeros((m, 3)),
            np.tile([1.0, 0.0, 0.0, 0.0], (m, 1)))


def octant_surface(p, rows, u, M, o):
    """World points (k, V, U, 3) m of bodies `rows` drawn from unit-sphere directions u (V, U, 3), each octant
    of u scaled by that octant's semi-axes (a+ where the shape-frame coordinate is >= 0, else a-) and
    placed by the shape frames M (n,3,3) and origins o (n,3); and the body of each (k,)."""
    plus, minus = p.axes[rows, 0::2], p.axes[rows, 1::2]
    s = u[None] * np.where(u[None] >= 0.0, plus[:, None, None, :], minus[:, None, None, :])
    return o[rows, None, None, :] + np.einsum("nij,nvuj->nvui", M[rows], s), rows


SHAPE = Shape(name="sphere", code=SPHERE, about="sphere of radius `axes` = [r]", axes=(1,), path=SPHERES,
              resolvers=("analytic", "yan2010", "support", "support-cold", "support-few", "support-plain",
                         "yan2010-f32", "yan2010-f32-world"),
              mass_properties=mass_properties, surface=octant_surface, support=support, bed_axes=(1.2e-3,),
              color="#1f77b4", sweep_steps=1_000_000)

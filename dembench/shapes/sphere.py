"""Sphere-sphere contact: analytic. Overlap delta = r_i + r_j - |x_j - x_i|, normal along the centre line,
contact point midway through the overlap, R* = r_i r_j / (r_i + r_j). Cost: a few ns per pair."""
import math

from numba import njit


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

"""Contact forces: Hertz normal, Mindlin tangential spring with history and Coulomb cap, viscous damping.

One contact law (`contact_force`) serves particle-particle and particle-wall contacts; see
`material.py` for the constants. Per contact, with normal n from body i to body j and v the velocity of
j's contact point relative to i's:
    F_n   = max(0, 4/3 E* sqrt(R*) d^1.5 - eta_n (v . n))             (never attractive)
    xi    = rotated into the current tangent plane (length kept), then xi += v_t dt
    F_t   = -k_t xi - eta_t v_t,  capped at mu F_n (then xi = -F_t / k_t: the spring holds the cap)
The force on j is F_n n + F_t, on i its opposite; torques are (point - x) x F.

The Hertz radius R* over a contact's life (`law`, the scene's `hertz_radius`):
    FIRST_TOUCH  R* fixed when the contact began: F = -dU/dd of one potential U = 8/15 E* sqrt(R*) d^2.5,
                 energy-conserving, but as the contact rolls R* drifts from the curvature under it;
    TRACKED      R* the local one every step, the stored elastic energy re-expressed at the new R*: the
                 law runs on an elastic depth d_e = d + s whose offset s (history) is reset whenever R*
                 changes so that U(d_e, R*) is unchanged, d_e^2.5 sqrt(R*) = const; between changes
                 dd_e = dd, so F = dU/dd still and no energy is made. At the load F the stiffness is Hertz's
                 for the local curvature, (6 F E*^2 R*)^(1/3). A contact that ends with s > 0 (R* fell while
                 it lived) takes U(s, R*) with it: the law can lose energy, never gain it;
    LOCAL        R* the local one every step at the geometric depth (the paper code's): U jumps by
                 8/15 E* d^2.5 dsqrt(R*) at each change, so elastic contacts gain or lose energy.
"""
import math

import numpy as np
from numba import njit

from ..particles import MAX_MEMBERS
from .history import SUB_STRIDE

FIRST_TOUCH, TRACKED, LOCAL = 0, 1, 2
HERTZ_RADIUS_LAWS = {"first-touch": FIRST_TOUCH, "tracked": TRACKED, "local": LOCAL}   # scene key hertz_radius


@njit(cache=True, inline="always")
def elastic_offset(depth, offset, held, local):
    """TRACKED: the offset s (m) that keeps U = 8/15 E* sqrt(R*) (depth + s)^2.5 when R* goes from `held`
    to `local` (m) at this geometric depth (m); unchanged when R* is or when no elastic energy is stored."""
    d_e = depth + offset
    if held == local or d_e <= 0.0:
        return offset
    return d_e * (held / local) ** 0.2 - depth


@njit(cache=True, inline="always")
def contact_force(depth, nx, ny, nz, r_star, m_star, vx, vy, vz, xi, e_star, g_star, gamma, mu, dt,
                  tangential):
    """Force on body j (fx, fy, fz), its normal part fn (N), and the elastic energy (J) of one contact.
    xi (3,) is the tangential spring (m), updated in place when `tangential`.
    Square roots are shared where the law allows (a = sqrt(R* d): F_el = 4/3 E* a d, S_n = 2 E* a,
    k_t = 8 G* a, both dampers scale with sqrt(m* a)): three per sticking contact instead of eight.
    depth <= 0 (an elastic depth, TRACKED, that has run out): no force, the spring let go."""
    if depth <= 0.0:
        xi[0] = xi[1] = xi[2] = 0.0
        return 0.0, 0.0, 0.0, 0.0, 0.0
    a = math.sqrt(r_star * depth)
    sm = math.sqrt(m_star * a)
    vn = vx * nx + vy * ny + vz * nz
    f_el = 4.0 / 3.0 * e_star * a * depth
    fn = f_el - gamma * math.sqrt(2.0 * e_star) * sm * vn
    if fn < 0.0:
        fn = 0.0
    energy = 0.4 * f_el * depth
    fx, fy, fz = fn * nx, fn * ny, fn * nz
    if not tangential:
        return fx, fy, fz, fn, energy
    # keep the stored spring in the current tangent plane, at its length
    old2 = xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2]
    p = xi[0] * nx + xi[1] * ny + xi[2] * nz
    sx, sy, sz = xi[0] - p * nx, xi[1] - p * ny, xi[2] - p * nz
    new2 = sx * sx + sy * sy + sz * sz
    if new2 > 0.0 and new2 != old2:
        scale = math.sqrt(old2 / new2)
        sx, sy, sz = sx * scale, sy * scale, sz * scale
    tx, ty, tz = vx - vn * nx, vy - vn * ny, vz - vn * nz
    sx += tx * dt
    sy += ty * dt
    sz += tz * dt
    k_t = 8.0 * g_star * a
    eta_t = gamma * math.sqrt(8.0 * g_star) * sm
    ftx = -k_t * sx - eta_t * tx
    fty = -k_t * sy - eta_t * ty
    ftz = -k_t * sz - eta_t * tz
    ft2 = ftx * ftx + fty * fty + ftz * ftz
    cap = mu * fn
    if ft2 > cap * cap:
        r = cap / math.sqrt(ft2)
        ftx, fty, ftz = ftx * r, fty * r, ftz * r
        sx, sy, sz = -ftx / k_t, -fty / k_t, -ftz / k_t
    xi[0], xi[1], xi[2] = sx, sy, sz
    energy += 0.5 * k_t * (sx * sx + sy * sy + sz * sz)
    return fx + ftx, fy + fty, fz + ftz, fn, energy


@njit(cache=True, inline="always")
def _apply(f, t, i, sign, fx, fy, fz, px, py, pz, x):
    """Add sign * F at point p to body i's force and torque."""
    fx, fy, fz = sign * fx, sign * fy, sign * fz
    f[i, 0] += fx
    f[i, 1] += fy
    f[i, 2] += fz
    rx, ry, rz = px - x[i, 0], py - x[i, 1], pz - x[i, 2]
    t[i, 0] += ry * fz - rz * fy
    t[i, 1] += rz * fx - rx * fz
    t[i, 2] += rx * fy - ry * fx


@njit(cache=True)
def pair_forces(ids, x, v, w, mass, r_bound, n_owned, ci, cj, sub, depth, normal, point, radius, count,
                e_star, g_star, gamma, mu, dt, tangential, track, law,
                h_count, h_partner, h_spring, h_radius, h_offset, n_count, n_partner, n_spring, n_radius, n_offset,
                f, t, fn_out, ft_out):
    """Accumulate the forces of `count` particle-particle contacts into f, t (n,3) for owned rows;
    sub: the touching members of clumps (contacts.py), part of the history key.

    With `track`, history is read from (h_count, h_partner, h_spring, h_radius, h_offset) and written to
    the n_ arrays (see history.py): a contact that existed last step keeps its spring and, by `law` (the
    module's docstring), its R* (FIRST_TOUCH: radius[c] is overwritten with it) or its elastic energy
    (TRACKED: the offset re-expressed at the resolver's R*). Returns (elastic energy J, slots needed,
    largest overlap / smaller radius, its contact)."""
    slots = n_partner.shape[1]
    for k in range(n_count.shape[0]):
        n_count[k] = 0
    need = 0
    energy = 0.0
    worst, worst_k = 0.0, -1
    xi = np.zeros(3)
    for c in range(count):
        i, j = ci[c], cj[c]
        nx, ny, nz = normal[c, 0], normal[c, 1], normal[c, 2]
        px, py, pz = point[c, 0], point[c, 1], point[c, 2]
        # contact-point velocity of j relative to i
        rix, riy, riz = px - x[i, 0], py - x[i, 1], pz - x[i, 2]
        rjx, rjy, rjz = px - x[j, 0], py - x[j, 1], pz - x[j, 2]
        vx = (v[j, 0] + w[j, 1] * rjz - w[j, 2] * rjy) - (v[i, 0] + w[i, 1] * riz - w[i, 2] * riy)
        vy = (v[j, 1] + w[j, 2] * rjx - w[j, 0] * rjz) - (v[i, 1] + w[i, 2] * rix - w[i, 0] * riz)
        vz = (v[j, 2] + w[j, 0] * rjy - w[j, 1] * rjx) - (v[i, 2] + w[i, 0] * riy - w[i, 1] * rix)
        m_star = mass[i] * mass[j] / (mass[i] + mass[j])
        low, high = (i, j) if ids[i] < ids[j] else (j, i)
        sign = 1.0 if low == i else -1.0     # springs are stored as higher-id relative to lower-id
        # stored with the lower-id body, or with the other when that one is a halo copy (MPI): every rank
        # keeps the spring of each contact of its own particles
        owner = low if low < n_owned else high
        pair = sub[c] if low == i else (sub[c] % MAX_MEMBERS) * MAX_MEMBERS + sub[c] // MAX_MEMBERS    # members in (low, high) order
        other = (ids[high] if owner == low else ids[low]) * SUB_STRIDE + pair
        xi[0] = xi[1] = xi[2] = 0.0
        offset = 0.0
        if track:
            for s in range(h_count[owner]):
                if h_partner[owner, s] == other:
                    xi[0] = sign * h_spring[owner, s, 0]
                    xi[1] = sign * h_spring[owner, s, 1]
                    xi[2] = sign * h_spring[owner, s, 2]
                    if law == FIRST_TOUCH:
                        radius[c] = h_radius[owner, s]
                    elif law == TRACKED:
                        offset = elastic_offset(depth[c], h_offset[owner, s], h_radius[owner, s], radius[c])
                    break
        fx, fy, fz, fn, e = contact_force(depth[c] + offset, nx, ny, nz, radius[c], m_star, vx, vy, vz, xi,
                                          e_star, g_star, gamma, mu, dt, tangential)
        energy += e if (i < n_owned and j < n_owned) else 0.5 * e    # a halo pair is also counted next door
        if track:
            s = n_count[owner]
            n_count[owner] = s + 1
            if s + 1 > need:
                need = s + 1
            if s < slots:
                n_partner[owner, s] = other
                n_spring[owner, s, 0] = sign * xi[0]
                n_spring[owner, s, 1] = sign * xi[1]
                n_spring[owner, s, 2] = sign * xi[2]
                n_radius[owner, s] = radius[c]
                n_offset[owner, s] = offset
        fn_out[c] = fn
        ft_out[c, 0] = fx - fn * nx
        ft_out[c, 1] = fy - fn * ny
        ft_out[c, 2] = fz - fn * nz
        if i < n_owned:
            _apply(f, t, i, -1.0, fx, fy, fz, px, py, pz, x)
        if j < n_owned:
            _apply(f, t, j, 1.0, fx, fy, fz, px, py, pz, x)
        r_min = min(r_bound[i], r_bound[j])
        if depth[c] > worst * r_min:           # no division per contact
            worst, worst_k = depth[c] / r_min, c
    return energy, need, worst, worst_k


@njit(cache=True)
def wall_forces(x, v, w, mass, r_bound, ci, cj, sub, members, depth, normal, point, radius, count,
                e_star, g_star, gamma, mu, dt, tangential, law, step, wall_spring, wall_radius, wall_offset,
                wall_step, f, t, fn_out, ft_out):
    """Accumulate the forces of `count` particle-wall contacts (cj = wall index, sub = a clump's member)
    into f, t; history slot wall * members + sub (members: the most a body has, 1 without clumps).
    The wall is body j, at rest; a contact that existed last step keeps its spring and, by `law`, its R*
    or its elastic energy (pair_forces).
    Returns (elastic energy J, largest overlap / radius, its contact)."""
    energy = 0.0
    worst, worst_k = 0.0, -1
    xi = np.zeros(3)
    for c in range(count):
        i, wall = ci[c], cj[c] * members + sub[c]
        nx, ny, nz = normal[c, 0], normal[c, 1], normal[c, 2]
        px, py, pz = point[c, 0], point[c, 1], point[c, 2]
        rx, ry, rz = px - x[i, 0], py - x[i, 1], pz - x[i, 2]
        vx = -(v[i, 0] + w[i, 1] * rz - w[i, 2] * ry)
        vy = -(v[i, 1] + w[i, 2] * rx - w[i, 0] * rz)
        vz = -(v[i, 2] + w[i, 0] * ry - w[i, 1] * rx)
        offset = 0.0
        if wall_step[i, wall] == step - 1:
            xi[0], xi[1], xi[2] = wall_spring[i, wall, 0], wall_spring[i, wall, 1], wall_spring[i, wall, 2]
            if law == FIRST_TOUCH:
                radius[c] = wall_radius[i, wall]
            elif law == TRACKED:
                offset = elastic_offset(depth[c], wall_offset[i, wall], wall_radius[i, wall], radius[c])
        else:
            xi[0] = xi[1] = xi[2] = 0.0
        fx, fy, fz, fn, e = contact_force(depth[c] + offset, nx, ny, nz, radius[c], mass[i], vx, vy, vz, xi,
                                          e_star, g_star, gamma, mu, dt, tangential)
        energy += e
        wall_spring[i, wall, 0], wall_spring[i, wall, 1], wall_spring[i, wall, 2] = xi[0], xi[1], xi[2]
        wall_radius[i, wall] = radius[c]
        wall_offset[i, wall] = offset
        wall_step[i, wall] = step
        fn_out[c] = fn
        ft_out[c, 0] = fx - fn * nx
        ft_out[c, 1] = fy - fn * ny
        ft_out[c, 2] = fz - fn * nz
        _apply(f, t, i, -1.0, fx, fy, fz, px, py, pz, x)
        if depth[c] > worst * r_bound[i]:
            worst, worst_k = depth[c] / r_bound[i], c
    return energy, worst, worst_k

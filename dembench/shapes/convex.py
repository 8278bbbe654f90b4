"""The support resolver for any convex shape given by its support map (the CONVEX path of shapes/shape.py):
what a run with a superquadric resolves all its pairs and walls with (private: shapes/driver.py runs it).

As in support.py, the penetration depth is the least over unit u of
    overlap(u) = h1(u) + h2(-u) - u . (o2 - o1),
each h that of a body's shape about its shape origin o, read through the registry's `support_of` (each
shape's `support`: h, its gradient s (the support point) and Hessian H in the shape frame). On the unit
sphere the gradient is s1(u) - s2(-u) - d and the Hessian H1(u) + H2(-u) - overlap I, both projected on the
tangent plane (h is 1-homogeneous). Unlike an ellipsoid's, a blocky body's h is only C^1 at its face
normals (H grows like |v_k|^(p-2), p < 2), where plain Newton overshoots and diverges: every step here is
line-searched (halved until the overlap decreases), which converges at such a minimum too (linearly).

Curvature: the tangent block of H_k is body k's radius-of-curvature tensor at its support point; its
inverse, summed over the two bodies, has the relative principal curvatures k1, k2 that give R* as for
ellipsoids (hertz.py). Flat faces give a vanishing curvature: R* is capped at RADIUS_LIMIT times the
bounding spheres' r1 r2 / (r1 + r2) (LIGGGHTS' curvatureLimitFactor, which its users set to about this).
"""
import math

import numpy as np
from numba import njit

from ..kinds import SPHERE
from .hertz import TABLE, hertz_radius
from .registry import support_of
from .resolve import _warm_normal
from .sphere import sphere_rows
from .ellipsoid import _pow2_scale
from .support import sphere_step, tangent_basis

CONVEX_NEWTON = 60       # line-searched Newton steps per start (linear convergence at a flat face)
FEW = 3                  # support-few: steps per start, the last iterate accepted
HALVINGS = 30            # line-search halvings before a step is declared converged (no decrease left)
STARTS = 2 + 12          # the warm start, the centre line, then the two bodies' six axes, both senses
RADIUS_LIMIT = 10.0      # R* at most this times the bounding spheres' (an ellipsoid's never comes close: 1:0.1)


@njit(cache=True, inline="always")
def _world_support(kind, ax6, form, inv, M, ux, uy, uz):
    """h, the support point s (3, from the shape origin) and Hess h (6: xx, xy, xz, yy, yz, zz) of one body
    in world direction u, M: world <- shape frame; lengths times inv."""
    vx = M[0, 0] * ux + M[1, 0] * uy + M[2, 0] * uz
    vy = M[0, 1] * ux + M[1, 1] * uy + M[2, 1] * uz
    vz = M[0, 2] * ux + M[1, 2] * uy + M[2, 2] * uz
    h, sx, sy, sz, a00, a01, a02, a11, a12, a22 = support_of(kind, ax6, form, inv, vx, vy, vz)
    wx = M[0, 0] * sx + M[0, 1] * sy + M[0, 2] * sz
    wy = M[1, 0] * sx + M[1, 1] * sy + M[1, 2] * sz
    wz = M[2, 0] * sx + M[2, 1] * sy + M[2, 2] * sz
    # M H M^T: rows t_i = (M H)_i, then t_i . M_j
    t00 = M[0, 0] * a00 + M[0, 1] * a01 + M[0, 2] * a02
    t01 = M[0, 0] * a01 + M[0, 1] * a11 + M[0, 2] * a12
    t02 = M[0, 0] * a02 + M[0, 1] * a12 + M[0, 2] * a22
    t10 = M[1, 0] * a00 + M[1, 1] * a01 + M[1, 2] * a02
    t11 = M[1, 0] * a01 + M[1, 1] * a11 + M[1, 2] * a12
    t12 = M[1, 0] * a02 + M[1, 1] * a12 + M[1, 2] * a22
    t20 = M[2, 0] * a00 + M[2, 1] * a01 + M[2, 2] * a02
    t21 = M[2, 0] * a01 + M[2, 1] * a11 + M[2, 2] * a12
    t22 = M[2, 0] * a02 + M[2, 1] * a12 + M[2, 2] * a22
    return (h, wx, wy, wz, t00 * M[0, 0] + t01 * M[0, 1] + t02 * M[0, 2], t00 * M[1, 0] + t01 * M[1, 1] + t02 * M[1, 2],
            t00 * M[2, 0] + t01 * M[2, 1] + t02 * M[2, 2], t10 * M[1, 0] + t11 * M[1, 1] + t12 * M[1, 2],
            t10 * M[2, 0] + t11 * M[2, 1] + t12 * M[2, 2], t20 * M[2, 0] + t21 * M[2, 1] + t22 * M[2, 2])


@njit(cache=True, inline="always")
def _quad(H, ax, ay, az, bx, by, bz):
    """a^T H b for H given as (xx, xy, xz, yy, yz, zz)."""
    return (ax * (H[0] * bx + H[1] * by + H[2] * bz) + ay * (H[1] * bx + H[3] * by + H[4] * bz)
            + az * (H[2] * bx + H[4] * by + H[5] * bz))


@njit(cache=True, inline="always")
def _overlap(b1, b2, d, inv, ux, uy, uz):
    """overlap(u), its gradient g (3) and Hessian H1 + H2 (6) for bodies b = (kind, ax6, form, M)."""
    r1 = _world_support(b1[0], b1[1], b1[2], inv, b1[3], ux, uy, uz)
    r2 = _world_support(b2[0], b2[1], b2[2], inv, b2[3], -ux, -uy, -uz)
    val = r1[0] + r2[0] - (ux * d[0] + uy * d[1] + uz * d[2])
    g = (r1[1] - r2[1] - d[0], r1[2] - r2[2] - d[1], r1[3] - r2[3] - d[2])
    H = (r1[4] + r2[4], r1[5] + r2[5], r1[6] + r2[6], r1[7] + r2[7], r1[8] + r2[8], r1[9] + r2[9])
    return val, g, H


@njit(cache=True)
def least_overlap(b1, b2, d, inv, ux, uy, uz, max_iter):
    """Line-searched Newton on the unit sphere from unit u (scaled units). Returns (overlap, ux, uy, uz,
    converged, separated): separated as soon as an evaluated overlap is negative (a separating axis)."""
    val, g, H = _overlap(b1, b2, d, inv, ux, uy, uz)
    for _ in range(max_iter):
        if val < 0.0:
            return val, ux, uy, uz, True, True
        ex, ey, ez, fx, fy, fz = tangent_basis(ux, uy, uz)
        ge = g[0] * ex + g[1] * ey + g[2] * ez
        gf = g[0] * fx + g[1] * fy + g[2] * fz
        hee = _quad(H, ex, ey, ez, ex, ey, ez) - val
        hef = _quad(H, ex, ey, ez, fx, fy, fz)
        hff = _quad(H, fx, fy, fz, fx, fy, fz) - val
        s1, s2, step = sphere_step(hee, hef, hff, ge, gf)
        if step < 1e-9:
            return val, ux, uy, uz, True, False
        for _ in range(HALVINGS):
            tx, ty, tz = ux + s1 * ex + s2 * fx, uy + s1 * ey + s2 * fy, uz + s1 * ez + s2 * fz
            nt = 1.0 / math.sqrt(tx * tx + ty * ty + tz * tz)
            tx, ty, tz = tx * nt, ty * nt, tz * nt
            tval, tg, tH = _overlap(b1, b2, d, inv, tx, ty, tz)
            if tval <= val or tval < 0.0:
                break
            s1 *= 0.5
            s2 *= 0.5
            step *= 0.5
        else:                                      # no decrease along the step: at the minimum to rounding
            return val, ux, uy, uz, True, False
        ux, uy, uz, val, g, H = tx, ty, tz, tval, tg, tH
        if step < 1e-9:
            return val, ux, uy, uz, True, val < 0.0
    return val, ux, uy, uz, max_iter < CONVEX_NEWTON, val < 0.0   # a capped variant takes its last iterate


@njit(cache=True, inline="always")
def _curvature(H, ex, ey, ez, fx, fy, fz):
    """The curvature tensor (2x2 in e, f: kee, kef, kff) at a support point whose Hess h is H: the inverse
    of H's tangent block (its radius-of-curvature tensor); a singular block gives zero curvature there."""
    ree = _quad(H, ex, ey, ez, ex, ey, ez)
    ref = _quad(H, ex, ey, ez, fx, fy, fz)
    rff = _quad(H, fx, fy, fz, fx, fy, fz)
    det = ree * rff - ref * ref
    if not det > 0.0 or not math.isfinite(det):
        return 0.0, 0.0, 0.0
    return rff / det, -ref / det, ree / det


@njit(cache=True, inline="always")
def _radius(kee, kef, kff, limit):
    """R* (scaled) from the relative curvature (kee, kef, kff), at most `limit`."""
    mean = 0.5 * (kee + kff)
    disc = math.sqrt(max(0.25 * (kee - kff) ** 2 + kef * kef, 0.0))
    return min(hertz_radius(mean + disc, mean - disc, TABLE), limit)


@njit(cache=True)
def convex_pair(b1, o1, r1, b2, o2, r2, warm, few):
    """Resolve two convex bodies b = (kind, ax6 (6,), form (2,), M (3,3) world <- shape frame), shape origins
    o (3,) and bounding radii r (m); warm (3,): a unit normal to start from (zeros: none).
    Returns (depth m, nx, ny, nz, px, py, pz, R* m, ok); depth <= 0 when apart (ok False: no start converged)."""
    scale = _pow2_scale(max(r1, r2))
    inv = 1.0 / scale
    d = ((o2[0] - o1[0]) * inv, (o2[1] - o1[1]) * inv, (o2[2] - o1[2]) * inv)
    dn = math.sqrt(d[0] ** 2 + d[1] ** 2 + d[2] ** 2)
    iters = FEW if few else CONVEX_NEWTON
    best, ok = math.inf, False
    nx = ny = nz = 0.0
    has_warm = not (warm[0] == 0.0 and warm[1] == 0.0 and warm[2] == 0.0)
    for start in range(STARTS):
        if start == 0:
            if not has_warm:
                continue
            ux, uy, uz = warm[0], warm[1], warm[2]
        elif start == 1:
            if dn == 0.0:
                continue
            ux, uy, uz = d[0] / dn, d[1] / dn, d[2] / dn
        else:
            k = start - 2
            M = b1[3] if k < 6 else b2[3]
            col = (k % 6) // 2
            sg = 1.0 if k % 2 == 0 else -1.0
            ux, uy, uz = sg * M[0, col], sg * M[1, col], sg * M[2, col]
        val, ux, uy, uz, conv, sep = least_overlap(b1, b2, d, inv, ux, uy, uz, iters)
        if sep:
            return val * scale, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, True
        if conv and val < best:
            best, ok = val, True
            nx, ny, nz = ux, uy, uz
        if conv and start <= 1:
            break
    if not ok:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, False
    s1 = _world_support(b1[0], b1[1], b1[2], inv, b1[3], nx, ny, nz)
    s2 = _world_support(b2[0], b2[1], b2[2], inv, b2[3], -nx, -ny, -nz)
    ex, ey, ez, fx, fy, fz = tangent_basis(nx, ny, nz)
    a = _curvature((s1[4], s1[5], s1[6], s1[7], s1[8], s1[9]), ex, ey, ez, fx, fy, fz)
    b = _curvature((s2[4], s2[5], s2[6], s2[7], s2[8], s2[9]), ex, ey, ez, fx, fy, fz)
    rs = _radius(a[0] + b[0], a[1] + b[1], a[2] + b[2], RADIUS_LIMIT * r1 * r2 / (r1 + r2) * inv) * scale
    px = 0.5 * (o1[0] + o2[0] + (s1[1] + s2[1]) * scale)
    py = 0.5 * (o1[1] + o2[1] + (s1[2] + s2[2]) * scale)
    pz = 0.5 * (o1[2] + o2[2] + (s1[3] + s2[3]) * scale)
    return best * scale, nx, ny, nz, px, py, pz, rs, True


@njit(cache=True)
def convex_plane(b, o, r, nx, ny, nz, offset):
    """A convex body (as convex_pair's) against the plane n . p = offset (n unit, into the space): (depth m,
    deepest point (3) m, R* m); depth <= 0 when apart."""
    scale = _pow2_scale(r)
    inv = 1.0 / scale
    s = _world_support(b[0], b[1], b[2], inv, b[3], -nx, -ny, -nz)
    sx, sy, sz = o[0] + s[1] * scale, o[1] + s[2] * scale, o[2] + s[3] * scale
    dep = offset - (nx * sx + ny * sy + nz * sz)
    if dep <= 0.0:
        return dep, sx, sy, sz, 0.0
    ex, ey, ez, fx, fy, fz = tangent_basis(nx, ny, nz)
    k = _curvature((s[4], s[5], s[6], s[7], s[8], s[9]), ex, ey, ez, fx, fy, fz)
    return dep, sx, sy, sz, _radius(k[0], k[1], k[2], RADIUS_LIMIT * r * inv) * scale


@njit(cache=True)
def _resolve_convex(x, kind, axes, form, r_bound, M, o, pairs, few, warm_start, prev_i, prev_j, prev_n, prev_count,
                    ci, cj, depth, normal, point, radius, octant):
    """Resolve candidate pairs (m,2) sorted by (i, j) as _resolve_bodies does (shapes/resolve.py), every pair
    but sphere-sphere by convex_pair, warm-started from the previous step's contacts when warm_start.
    Returns (their count, 0 fallbacks, dropped: pairs no start converged for)."""
    warm = np.zeros(3)
    c = p = dropped = 0
    for k in range(pairs.shape[0]):
        i, j = pairs[k, 0], pairs[k, 1]
        if kind[i] == SPHERE and kind[j] == SPHERE:       # two spheres: closed form
            dep, nx, ny, nz, px, py, pz, rs = sphere_rows(x, r_bound, i, j)
            if dep <= 0.0 or rs == 0.0:
                continue
        else:
            p = _warm_normal(prev_i, prev_j, prev_n, prev_count if warm_start else 0, p, i, j, warm)
            dep, nx, ny, nz, px, py, pz, rs, ok = convex_pair((kind[i], axes[i], form[i], M[i]), o[i], r_bound[i],
                                                              (kind[j], axes[j], form[j], M[j]), o[j], r_bound[j],
                                                              warm, few)
            if not ok:
                dropped += 1
                continue
            if dep <= 0.0 or not math.isfinite(rs):
                continue
        ci[c], cj[c], depth[c], radius[c], octant[c] = i, j, dep, rs, 0
        normal[c, 0], normal[c, 1], normal[c, 2] = nx, ny, nz
        point[c, 0], point[c, 1], point[c, 2] = px, py, pz
        c += 1
    return c, 0, dropped


@njit(cache=True)
def _resolve_convex_walls(x, kind, axes, form, r_bound, M, o, rows, n_rows, wn, wd, ci, cj, depth, normal, point,
                          radius, octant):
    """Contacts of bodies rows[:n_rows] with the walls (inward normals wn (k,3), offsets wd (k,)) by each
    body's support point facing the wall. Returns the count."""
    c = 0
    for k in range(n_rows):
        i = rows[k]
        for w in range(wn.shape[0]):
            nx, ny, nz = wn[w, 0], wn[w, 1], wn[w, 2]
            if nx * x[i, 0] + ny * x[i, 1] + nz * x[i, 2] - wd[w] >= r_bound[i]:
                continue
            dep, sx, sy, sz, rs = convex_plane((kind[i], axes[i], form[i], M[i]), o[i], r_bound[i], nx, ny, nz,
                                               wd[w])
            if dep <= 0.0:
                continue
            ci[c], cj[c], depth[c], radius[c], octant[c] = i, w, dep, rs, 0
            normal[c, 0], normal[c, 1], normal[c, 2] = -nx, -ny, -nz
            point[c, 0], point[c, 1], point[c, 2] = sx + 0.5 * dep * nx, sy + 0.5 * dep * ny, sz + 0.5 * dep * nz
            c += 1
    return c

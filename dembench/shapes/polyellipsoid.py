"""Poly-ellipsoid contact (Peters et al. 2009): eight octant ellipsoids sharing principal axes, six
semi-axes (a+, a-, b+, b-, c+, c-), one smooth (G^1) convex surface whose curvature jumps across the
octant planes.

The support function in a world direction u is that of the octant facing u: with v = M^T u in the octant
frame M (world <- octant), h(u) = o.u + sqrt(sum_k (a_k(sign v_k) v_k)^2), o the octants' common origin.
It is C^1 in u, so the common-normal resolver of support.py carries over unchanged with the octants'
quadrics rebuilt at every Newton iterate (min_overlap(poly=True)); the octant holding each support
point is reported, and the Hertz radius comes from the curvature of those octants. Cost: about one
ellipsoid pair plus a quadric per iterate (no octant-pair enumeration: the paper's code may solve up
to 64 octant pairs).
"""
import math

from numba import njit

from .ellipsoid import _add_curvature, _pow2_scale, contact_radius, quadric
from .support import least_overlap, octant_quadric, support_overlap_compensated


@njit(cache=True, inline="always")
def octant_semi_axes(ax6, code, out):
    """The semi-axes (3,) of octant `code` (bit k: negative along axis k) into out."""
    out[0] = ax6[1] if code & 1 else ax6[0]
    out[1] = ax6[3] if code & 2 else ax6[2]
    out[2] = ax6[5] if code & 4 else ax6[4]


@njit(cache=True)
def poly_support_pair(o1, M1, ax1, o2, M2, ax2, scale, warm, u_out, ws):
    """Resolve two bodies given by octant origins o (3,) (m), octant frames M (3,3) (world <- octant) and
    six semi-axes ax (6,) (m) each (an ellipsoid has equal pairs, a sphere six equal values); scale (m):
    the pair's size. warm (3,): a unit normal to start from (zeros: none). Writes the normal to u_out.
    Returns (depth m, nx, ny, nz, px, py, pz, R* m, octant 1, octant 2, ok); depth <= 0 when apart."""
    Q1, Q2, d, s1, y1, y2, u, C = ws[12], ws[13], ws[14], ws[15], ws[16], ws[17], ws[18], ws[19]
    s2, A1, A2 = ws[20], ws[22], ws[23]
    scale = _pow2_scale(scale)
    inv2 = 1.0 / (scale * scale)
    for i in range(3):
        d[i] = (o2[i] - o1[i]) / scale
    best, ok, sep = least_overlap(Q1, Q2, d, u, u_out, warm, True, M1, ax1, M2, ax2, inv2, 40)
    if sep:
        return best * scale, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1, -1, True
    if not ok:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1, -1, False
    nx, ny, nz = u_out[0], u_out[1], u_out[2]
    oct1 = octant_quadric(M1, ax1, nx, ny, nz, 1.0, inv2, Q1)
    oct2 = octant_quadric(M2, ax2, nx, ny, nz, -1.0, inv2, Q2)
    octant_semi_axes(ax1, oct1, s1)
    octant_semi_axes(ax2, oct2, s2)
    if best < 1e-5:
        for k in range(3):
            s1[k] /= scale
            s2[k] /= scale
        best = support_overlap_compensated(M1, s1, M2, s2, d, u_out)
        if best <= 0.0:
            return best * scale, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1, -1, True
        for k in range(3):
            s1[k] *= scale
            s2[k] *= scale
    for i in range(3):
        y1[i] = Q1[i, 0] * nx + Q1[i, 1] * ny + Q1[i, 2] * nz
        y2[i] = Q2[i, 0] * nx + Q2[i, 1] * ny + Q2[i, 2] * nz
    h1 = math.sqrt(nx * y1[0] + ny * y1[1] + nz * y1[2])
    h2 = math.sqrt(nx * y2[0] + ny * y2[1] + nz * y2[2])
    for i in range(3):
        y1[i] = y1[i] / h1
        y2[i] = d[i] - y2[i] / h2
        for j in range(3):
            C[i, j] = 0.0
    quadric(M1, s1[0] / scale, s1[1] / scale, s1[2] / scale, A1)
    quadric(M2, s2[0] / scale, s2[1] / scale, s2[2] / scale, A2)
    _add_curvature(C, A1, y1, 0.0, 0.0, 0.0, nx, ny, nz)
    _add_curvature(C, A2, y2, d[0], d[1], d[2], nx, ny, nz)
    rstar = contact_radius(C) * scale
    px = o1[0] + 0.5 * (y1[0] + y2[0]) * scale
    py = o1[1] + 0.5 * (y1[1] + y2[1]) * scale
    pz = o1[2] + 0.5 * (y1[2] + y2[2]) * scale
    return best * scale, nx, ny, nz, px, py, pz, rstar, oct1, oct2, True


@njit(cache=True, inline="always")
def poly_plane_support(o, M, ax6, nx, ny, nz, wd, ws):
    """Deepest point of a poly-ellipsoid (octant origin o, frame M, six semi-axes) against the plane
    n . p = wd (n pointing away from the wall): the support point in -n of the octant facing -n.
    Returns (depth, sx, sy, sz, R*, octant)."""
    Q, s, sp, C, A = ws[13], ws[15], ws[18], ws[19], ws[22]
    code = octant_quadric(M, ax6, nx, ny, nz, -1.0, 1.0, Q)
    qx = Q[0, 0] * nx + Q[0, 1] * ny + Q[0, 2] * nz
    qy = Q[1, 0] * nx + Q[1, 1] * ny + Q[1, 2] * nz
    qz = Q[2, 0] * nx + Q[2, 1] * ny + Q[2, 2] * nz
    h = math.sqrt(nx * qx + ny * qy + nz * qz)
    sx, sy, sz = o[0] - qx / h, o[1] - qy / h, o[2] - qz / h
    depth = wd - (nx * sx + ny * sy + nz * sz)
    if depth <= 0.0:
        return depth, sx, sy, sz, 0.0, code
    octant_semi_axes(ax6, code, s)
    quadric(M, s[0], s[1], s[2], A)
    for i in range(3):
        for j in range(3):
            C[i, j] = 0.0
    sp[0], sp[1], sp[2] = sx, sy, sz
    _add_curvature(C, A, sp, o[0], o[1], o[2], nx, ny, nz)
    return depth, sx, sy, sz, contact_radius(C), code

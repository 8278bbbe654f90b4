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

Where the contact patch (half-width ~ sqrt(R* depth)) straddles an octant plane, the gap profile is
piecewise parabolic, curvature k+ on one side and k- on the other. Its elastic solution (a half-space
boundary-element solve, bench/reference_contact.py) is that of Hertz with the curvature whose inverse
square root is the mean of the sides' (the mean contact half-width): within 0.25% in static overlap for
k+/k- = 3, where the arithmetic mean of curvatures is 3.6% off. blended_curvature applies that rule as a
matrix mean over the straddled octants, weighted linearly by how far the patch reaches across each
plane, so R* is continuous as a contact crosses an octant plane.
"""
import math

import numpy as np
from numba import njit

from ..kinds import POLY_ELLIPSOID
from ..quaternion import from_matrix, principal_frame
from .ellipsoid import _add_curvature, _pow2_scale, contact_radius, quadric
from .shape import OCTANTS as OCTANTS_PATH, Shape
from .sphere import octant_surface
from .support import TINY_OVERLAP, least_overlap, octant_quadric, support_overlap_compensated

POLY_NEWTON = 40     # Newton steps per start (the octant quadrics change between iterates)


@njit(cache=True, inline="always")
def octant_semi_axes(ax6, code, out):
    """The semi-axes (3,) of octant `code` (bit k: negative along axis k) into out."""
    out[0] = ax6[1] if code & 1 else ax6[0]
    out[1] = ax6[3] if code & 2 else ax6[2]
    out[2] = ax6[5] if code & 4 else ax6[4]


@njit(cache=True)
def poly_support_pair(o1, M1, ax1, o2, M2, ax2, scale, warm, u_out, ws, few=False, compensated=True):
    """Resolve two bodies given by octant origins o (3,) (m), octant frames M (3,3) (world <- octant) and
    six semi-axes ax (6,) (m) each (an ellipsoid has equal pairs, a sphere six equal values); scale (m):
    the pair's size. warm (3,): a unit normal to start from (zeros: none). Writes the normal to u_out.
    few (3 Newton steps per start, the last iterate accepted) and compensated as support_pair's max_iter
    and compensated (weaker variants for the studies); the step count stays a compile-time constant in each
    branch (passed as a variable, the inlined Newton loop measured 1.6x slower per pair).
    Returns (depth m, nx, ny, nz, px, py, pz, R* m, octant 1, octant 2, ok); depth <= 0 when apart."""
    Q1, Q2, d, s1, y1, y2, u, C = ws.P, ws.Q, ws.d, ws.dm, ws.y1, ws.y2, ws.p1, ws.C
    s2, A1, A2 = ws.s1, ws.A1, ws.A2
    scale = _pow2_scale(scale)
    inv2 = 1.0 / (scale * scale)
    for i in range(3):
        d[i] = (o2[i] - o1[i]) / scale
    if few:
        best, ok, sep = least_overlap(Q1, Q2, d, u, u_out, warm, True, M1, ax1, M2, ax2, inv2, 3)
    else:
        best, ok, sep = least_overlap(Q1, Q2, d, u, u_out, warm, True, M1, ax1, M2, ax2, inv2, POLY_NEWTON)
    if sep:
        return best * scale, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1, -1, True
    if not ok:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1, -1, False
    nx, ny, nz = u_out[0], u_out[1], u_out[2]
    oct1 = octant_quadric(M1, ax1, nx, ny, nz, 1.0, inv2, Q1)
    oct2 = octant_quadric(M2, ax2, nx, ny, nz, -1.0, inv2, Q2)
    octant_semi_axes(ax1, oct1, s1)
    octant_semi_axes(ax2, oct2, s2)
    if best < TINY_OVERLAP and compensated:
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
    rstar = contact_radius(C)
    reach = math.sqrt(rstar * best)
    z = (0.0, 0.0, 0.0)
    if straddles(M1, ax1, z, y1, reach) or straddles(M2, ax2, (d[0], d[1], d[2]), y2, reach):
        for i in range(3):
            for j in range(3):
                C[i, j] = 0.0
        blended_curvature(C, M1, ax1, z, y1, nx, ny, nz, reach, 1.0 / scale, A1)
        blended_curvature(C, M2, ax2, (d[0], d[1], d[2]), y2, nx, ny, nz, reach, 1.0 / scale, A2)
        rstar = contact_radius(C)
    rstar *= scale
    px = o1[0] + 0.5 * (y1[0] + y2[0]) * scale
    py = o1[1] + 0.5 * (y1[1] + y2[1]) * scale
    pz = o1[2] + 0.5 * (y1[2] + y2[2]) * scale
    return best * scale, nx, ny, nz, px, py, pz, rstar, oct1, oct2, True


@njit(cache=True, inline="always")
def poly_plane_support(o, M, ax6, nx, ny, nz, wd, ws):
    """Deepest point of a poly-ellipsoid (octant origin o, frame M, six semi-axes) against the plane
    n . p = wd (n pointing away from the wall): the support point in -n of the octant facing -n.
    Returns (depth, sx, sy, sz, R*, octant)."""
    Q, s, sp, C, A = ws.Q, ws.dm, ws.p1, ws.C, ws.A1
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
    rstar = contact_radius(C)
    reach = math.sqrt(rstar * depth)
    oc = (o[0], o[1], o[2])
    if straddles(M, ax6, oc, sp, reach):
        for i in range(3):
            for j in range(3):
                C[i, j] = 0.0
        blended_curvature(C, M, ax6, oc, sp, nx, ny, nz, reach, 1.0, A)
        rstar = contact_radius(C)
    return depth, sx, sy, sz, rstar, code


@njit(cache=True, inline="always")
def _side_weight(M, ax6, o, x, k, reach):
    """The weight (0..1) of the + side of octant plane k in a patch of half-width reach about the
    support point x (3,) (1 or 0 when the patch lies on one side, or the two sides are alike)."""
    xk = M[0, k] * (x[0] - o[0]) + M[1, k] * (x[1] - o[1]) + M[2, k] * (x[2] - o[2])
    if ax6[2 * k] == ax6[2 * k + 1] or abs(xk) >= reach:
        return 1.0 if xk >= 0.0 else 0.0
    return 0.5 + 0.5 * xk / reach


@njit(cache=True, inline="always")
def straddles(M, ax6, o, x, reach):
    """True when a patch of half-width reach (m) about x (3,) crosses a plane between unlike octants
    of the body with origin o (3,), frame M (3,3) and six semi-axes ax6 (6,)."""
    for k in range(3):
        w = _side_weight(M, ax6, o, x, k, reach)
        if 0.0 < w < 1.0:
            return True
    return False


@njit(cache=True)
def blended_curvature(C, M, ax6, o, x, nx, ny, nz, reach, inv_scale, A):
    """C (3,3) += the effective curvature tensor, at its support point x (3,) with outward normal n, of
    a body whose contact patch of half-width reach straddles octant planes: K = (sum_s w_s K_s^-1/2)^-2
    over the octants s adjacent to x, K_s the tangent-plane curvature of octant s's quadric (semi-axes
    times inv_scale; A (3,3) scratch), w_s the product of the side weights. Lengths in x's units."""
    w0 = _side_weight(M, ax6, o, x, 0, reach)
    w1 = _side_weight(M, ax6, o, x, 1, reach)
    w2 = _side_weight(M, ax6, o, x, 2, reach)
    # a tangent basis t1, t2 of the plane normal to n
    if abs(nx) < 0.9:
        t1x, t1y, t1z = 0.0, nz, -ny
    else:
        t1x, t1y, t1z = -nz, 0.0, nx
    t = math.sqrt(t1x * t1x + t1y * t1y + t1z * t1z)
    t1x, t1y, t1z = t1x / t, t1y / t, t1z / t
    t2x, t2y, t2z = ny * t1z - nz * t1y, nz * t1x - nx * t1z, nx * t1y - ny * t1x
    s11, s12, s22 = 0.0, 0.0, 0.0
    for code in range(8):
        w = (w0 if code & 1 == 0 else 1.0 - w0) * (w1 if code & 2 == 0 else 1.0 - w1) * \
            (w2 if code & 4 == 0 else 1.0 - w2)
        if w == 0.0:
            continue
        a0 = (ax6[1] if code & 1 else ax6[0]) * inv_scale
        a1 = (ax6[3] if code & 2 else ax6[2]) * inv_scale
        a2 = (ax6[5] if code & 4 else ax6[4]) * inv_scale
        quadric(M, a0, a1, a2, A)
        gx = A[0, 0] * (x[0] - o[0]) + A[0, 1] * (x[1] - o[1]) + A[0, 2] * (x[2] - o[2])
        gy = A[1, 0] * (x[0] - o[0]) + A[1, 1] * (x[1] - o[1]) + A[1, 2] * (x[2] - o[2])
        gz = A[2, 0] * (x[0] - o[0]) + A[2, 1] * (x[1] - o[1]) + A[2, 2] * (x[2] - o[2])
        g = math.sqrt(gx * gx + gy * gy + gz * gz)
        k11, k12, k22 = 0.0, 0.0, 0.0
        for i in range(3):
            a1i = A[i, 0] * t1x + A[i, 1] * t1y + A[i, 2] * t1z
            a2i = A[i, 0] * t2x + A[i, 1] * t2y + A[i, 2] * t2z
            ti1 = t1x if i == 0 else (t1y if i == 1 else t1z)
            ti2 = t2x if i == 0 else (t2y if i == 1 else t2z)
            k11 += ti1 * a1i
            k12 += ti1 * a2i
            k22 += ti2 * a2i
        k11, k12, k22 = k11 / g, k12 / g, k22 / g
        # K^-1/2 = sqrt(K^-1), sqrt of a 2x2 SPD matrix N = (N + sqrt(det N) I) / sqrt(tr N + 2 sqrt(det N))
        det = k11 * k22 - k12 * k12
        n11, n12, n22 = k22 / det, -k12 / det, k11 / det
        sd = math.sqrt(n11 * n22 - n12 * n12)
        norm = w / math.sqrt(n11 + n22 + 2.0 * sd)
        s11 += (n11 + sd) * norm
        s12 += n12 * norm
        s22 += (n22 + sd) * norm
    # K = (S^-1)^2
    det = s11 * s22 - s12 * s12
    i11, i12, i22 = s22 / det, -s12 / det, s11 / det
    c11 = i11 * i11 + i12 * i12
    c12 = i11 * i12 + i12 * i22
    c22 = i12 * i12 + i22 * i22
    t1 = (t1x, t1y, t1z)
    t2 = (t2x, t2y, t2z)
    for i in range(3):
        for j in range(3):
            C[i, j] += c11 * t1[i] * t1[j] + c12 * (t1[i] * t2[j] + t2[i] * t1[j]) + c22 * t2[i] * t2[j]


OCTANTS = np.array([(sx, sy, sz) for sx in (1, -1) for sy in (1, -1) for sz in (1, -1)], dtype=np.float64)


def octant_axes(axes6: np.ndarray, signs) -> tuple:
    """Semi-axes (A, B, C) of the octant with signs (sx, sy, sz) of a (6,) poly-ellipsoid (a+, a-, b+, b-, c+, c-)."""
    return (axes6[0] if signs[0] > 0 else axes6[1], axes6[2] if signs[1] > 0 else axes6[3],
            axes6[4] if signs[2] > 0 else axes6[5])


def poly_moments(axes6: np.ndarray):
    """Volume (m^3), centroid d (3,) and second moments M_ij = integral x_i x_j dV (3,3) of a
    poly-ellipsoid in its octant frame (Peters et al. 2009: eight octant ellipsoids sharing axes).
    Per octant of semi-axes A, B, C and signs s: V = pi ABC/6, integral x = s_x pi A^2 BC/16,
    integral x^2 = pi A^3 BC/30, integral xy = s_x s_y A^2 B^2 C/15 (and cyclic)."""
    V = 0.0
    S = np.zeros(3)
    M = np.zeros((3, 3))
    for s in OCTANTS:
        ax = np.array(octant_axes(axes6, s))
        abc = ax.prod()
        V += np.pi * abc / 6.0
        S += s * np.pi * abc * ax / 16.0
        M += np.diag(np.pi * abc * ax ** 2 / 30.0)
        for i, j in ((0, 1), (0, 2), (1, 2)):
            v = s[i] * s[j] * abc * ax[i] * ax[j] / 15.0
            M[i, j] += v
            M[j, i] += v
    return V, S / V, M


def poly_bounding_radius(axes6: np.ndarray, centre: np.ndarray, samples: int = 200) -> float:
    """Bounding radius (m) of a poly-ellipsoid about `centre` (octant frame): the largest distance over a
    dense parametric sampling of each octant's surface patch, with a 1e-3 margin, never above the
    rigorous bound |centre| + largest semi-axis."""
    t = np.linspace(0.0, np.pi / 2, samples)
    th, ph = np.meshgrid(t, t, indexing="ij")
    unit = np.stack([np.cos(th) * np.cos(ph), np.cos(th) * np.sin(ph), np.sin(th)], axis=-1).reshape(-1, 3)
    best = 0.0
    for s in OCTANTS:
        pts = unit * s * np.array(octant_axes(axes6, s))
        best = max(best, float(np.sqrt(((pts - centre) ** 2).sum(axis=1)).max()))
    return min(best * (1.0 + 1e-3), float(np.linalg.norm(centre) + axes6.max()))


def mass_properties(axes, form, members, density):
    """The Shape contract's mass properties of solid poly-ellipsoids, from their octant moments:
    I_cm = rho (tr M 1 - M) - m (|d|^2 1 - d d^T), diagonalised; the body frame is the principal frame
    about the centre of mass, reached from the octant frame by shape_offset and shape_q (particles.py).
    Bodies alike up to scale share one computation: V ~ s^3, I ~ s^5, d, r ~ s."""
    m = axes.shape[0]
    mass, inertia, r_bound = np.empty(m), np.empty((m, 3)), np.empty(m)
    offset, shape_q = np.zeros((m, 3)), np.empty((m, 4))
    unit_shapes = {}
    for i in range(m):
        scale = float(axes[i].max())
        key = tuple(np.round(axes[i] / scale, 12))
        if key not in unit_shapes:
            unit = axes[i] / scale
            V, d, M = poly_moments(unit)
            I_cm = (np.trace(M) * np.eye(3) - M) - V * (d @ d * np.eye(3) - np.outer(d, d))
            moments, P = principal_frame(I_cm)
            unit_shapes[key] = (V, moments, poly_bounding_radius(unit, d), -P.T @ d, from_matrix(P.T))
        V, moments, r, off, q = unit_shapes[key]
        mass[i] = density * V * scale ** 3
        inertia[i] = density * moments * scale ** 5
        r_bound[i] = r * scale
        offset[i] = off * scale            # x_body = P^T (x_octant - d)
        shape_q[i] = q
    return mass, inertia, r_bound, offset, shape_q


@njit(cache=True, inline="always")
def support(ax6, form, inv, vx, vy, vz):
    """The Shape contract's support map of a poly-ellipsoid in its octant frame: the ellipsoid one of the
    octant facing v (a+ where v_k >= 0, else a-)."""
    a = (ax6[0] if vx >= 0.0 else ax6[1]) * inv
    b = (ax6[2] if vy >= 0.0 else ax6[3]) * inv
    c = (ax6[4] if vz >= 0.0 else ax6[5]) * inv
    a2, b2, c2 = a * a, b * b, c * c
    sx, sy, sz = a2 * vx, b2 * vy, c2 * vz
    h = math.sqrt(vx * sx + vy * sy + vz * sz)
    sx, sy, sz = sx / h, sy / h, sz / h
    return (h, sx, sy, sz, (a2 - sx * sx) / h, -sx * sy / h, -sx * sz / h, (b2 - sy * sy) / h, -sy * sz / h,
            (c2 - sz * sz) / h)


SHAPE = Shape(name="poly-ellipsoid", code=POLY_ELLIPSOID,
              about="poly-ellipsoid (Peters et al. 2009) of semi-axes `axes` = [a+, a-, b+, b-, c+, c-]",
              axes=(6,), path=OCTANTS_PATH, resolvers=("yan2010", "support", "support-cold", "support-few",
                                                        "support-plain"),
              mass_properties=mass_properties, surface=octant_surface, support=support,
              bed_axes=(1.2e-3, 0.96e-3, 0.96e-3, 0.72e-3, 0.72e-3, 0.6e-3), color="#2ca02c")

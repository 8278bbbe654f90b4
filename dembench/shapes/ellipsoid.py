"""Ellipsoid geometry shared by the resolvers: quadrics, curvature and the Hertz radius,
exact-arithmetic helpers and the per-call scratch space.

An ellipsoid of semi-axes (a, b, c) about centre c with orientation R is f(x) = (x-c)^T A (x-c) - 1 <= 0,
A = R diag(a^-2, b^-2, c^-2) R^T; its support function is h(u) = c.u + sqrt(u^T Q u), Q = A^-1.

Effective Hertz radius: the sum of the two surfaces' curvature tensors P A P / |A (x - c)| (P the
projector on the contact plane) has eigenvalues k1, k2 in that plane (the relative principal curvatures);
R* is the radius for which 4/3 E* sqrt(R*) delta^1.5 is the exact elliptical Hertz force (hertz.py):
the Gaussian mean 1/sqrt(k1 k2) times a factor of k1/k2 (r1 r2 / (r1 + r2) for spheres).

Resolvers: yan2010.py (the paper's sextic) and support.py (common-normal depth).
"""
import math
from collections import namedtuple

import numpy as np
from numba import njit

from ..kinds import ELLIPSOID
from .hertz import TABLE, hertz_radius
from .shape import QUADRIC, Shape
from .sphere import octant_surface


@njit(cache=True, inline="always")
def quadric(R, a, b, c, A):
    """A (3,3) = R diag(a^-2, b^-2, c^-2) R^T."""
    ia, ib, ic = 1.0 / (a * a), 1.0 / (b * b), 1.0 / (c * c)
    for i in range(3):
        for j in range(i, 3):
            v = R[i, 0] * R[j, 0] * ia + R[i, 1] * R[j, 1] * ib + R[i, 2] * R[j, 2] * ic
            A[i, j] = v
            A[j, i] = v


@njit(cache=True, inline="always")
def _two_sum(a, b):
    """s + e == a + b exactly (Knuth)."""
    s = a + b
    bb = s - a
    return s, (a - (s - bb)) + (b - bb)


@njit(cache=True, inline="always")
def _two_prod(a, b):
    """p + e == a * b exactly (Dekker's splitting; no FMA needed)."""
    p = a * b
    c = 134217729.0 * a
    ah = c - (c - a)
    al = a - ah
    c = 134217729.0 * b
    bh = c - (c - b)
    bl = b - bh
    return p, ((ah * bh - p) + ah * bl + al * bh) + al * bl


@njit(cache=True, inline="always")
def _pow2_scale(size):
    """The power of two at or above `size` (m): scaling by it is exact in binary floating point."""
    return 2.0 ** math.ceil(math.log2(size))


# Scratch arrays for the ellipsoid kernels, allocated once per kernel call (never per pair). The names are
# yan2010's; support and the poly-ellipsoid kernels reuse the same arrays under names of their own.
Workspace = namedtuple("Workspace", [
    "coef", "adj", "D", "G", "roots", "work", "wr", "wi", "J", "r", "step", "yt",   # deepest_point (7), (3,3,3) ...
    "P", "Q", "d", "dm", "y1", "y2", "p1", "C",                                    # (3,3) (3,3) (3) x5 (3,3)
    "s1", "s2", "A1", "A2",                                                        # (3) (3) (3,3) (3,3)
    "coef32", "roots32", "work32", "wr32", "wi32",      # deepest_point in float32 (the low-precision variant)
    "x1w", "x2w", "ax1w", "ax2w"])                      # the bodies as a float32 world-frame code sees them


@njit(cache=True)
def make_workspace():
    """A Workspace of fresh arrays (float64 unless named ...32)."""
    f4 = np.float32
    return Workspace(np.empty(7), np.empty((3, 3, 3)), np.empty(4), np.empty((3, 4)), np.empty(6),
                     np.empty((6, 6)), np.empty(6), np.empty(6), np.empty((4, 4)), np.empty(4), np.empty(4),
                     np.empty(3),
                     np.empty((3, 3)), np.empty((3, 3)), np.empty(3), np.empty(3), np.empty(3), np.empty(3),
                     np.empty(3), np.empty((3, 3)),
                     np.empty(3), np.empty(3), np.empty((3, 3)), np.empty((3, 3)),
                     np.empty(7, f4), np.empty(6, f4), np.empty((6, 6), f4), np.empty(6, f4), np.empty(6, f4),
                     np.empty(3), np.empty(3), np.empty(3), np.empty(3))


@njit(cache=True, inline="always")
def _add_curvature(C, A, x, cx, cy, cz, nx, ny, nz):
    """C += P A P / |A (x - c)| with P = I - n n^T: the curvature tensor of surface f = 0 at x."""
    gx = A[0, 0] * (x[0] - cx) + A[0, 1] * (x[1] - cy) + A[0, 2] * (x[2] - cz)
    gy = A[1, 0] * (x[0] - cx) + A[1, 1] * (x[1] - cy) + A[1, 2] * (x[2] - cz)
    gz = A[2, 0] * (x[0] - cx) + A[2, 1] * (x[1] - cy) + A[2, 2] * (x[2] - cz)
    g = math.sqrt(gx * gx + gy * gy + gz * gz)
    # P A P = A - n (n^T A) - (A n) n^T + (n^T A n) n n^T
    an0 = A[0, 0] * nx + A[0, 1] * ny + A[0, 2] * nz
    an1 = A[1, 0] * nx + A[1, 1] * ny + A[1, 2] * nz
    an2 = A[2, 0] * nx + A[2, 1] * ny + A[2, 2] * nz
    nan = nx * an0 + ny * an1 + nz * an2
    n = (nx, ny, nz)
    an = (an0, an1, an2)
    for i in range(3):
        for j in range(3):
            C[i, j] += (A[i, j] - n[i] * an[j] - an[i] * n[j] + nan * n[i] * n[j]) / g


@njit(cache=True, inline="always")
def contact_radius(C):
    """Hertz R* (hertz.py) from the tangent-plane eigenvalues k1, k2 of the curvature tensor C (3,3):
    k1 + k2 = tr C, k1 k2 = ((tr C)^2 - tr C^2) / 2 (the third eigenvalue, along the normal, is 0)."""
    tr = C[0, 0] + C[1, 1] + C[2, 2]
    tr2 = 0.0
    for i in range(3):
        for j in range(3):
            tr2 += C[i, j] * C[j, i]
    prod = 0.5 * (tr * tr - tr2)
    disc = math.sqrt(max(0.25 * tr * tr - prod, 0.0))
    return hertz_radius(0.5 * tr + disc, 0.5 * tr - disc, TABLE)


@njit(cache=True, inline="always")
def support(ax6, form, inv, vx, vy, vz):
    """The Shape contract's support map of an ellipsoid (semi-axes ax6[0::2]): with D = diag(a, b, c),
    h = |D v|, s = D^2 v / h, Hess h = (D^2 - s s^T) / h."""
    a2, b2, c2 = (ax6[0] * inv) ** 2, (ax6[2] * inv) ** 2, (ax6[4] * inv) ** 2
    sx, sy, sz = a2 * vx, b2 * vy, c2 * vz
    h = math.sqrt(vx * sx + vy * sy + vz * sz)
    sx, sy, sz = sx / h, sy / h, sz / h
    return (h, sx, sy, sz, (a2 - sx * sx) / h, -sx * sy / h, -sx * sz / h, (b2 - sy * sy) / h, -sy * sz / h,
            (c2 - sz * sz) / h)


def mass_properties(axes, form, members, density):
    """The Shape contract's mass properties of solid ellipsoids: m = 4/3 pi abc rho,
    I = m/5 (b^2+c^2, a^2+c^2, a^2+b^2), bounding radius the largest semi-axis."""
    a, b, c = axes[:, 0], axes[:, 2], axes[:, 4]
    mass = density * 4.0 / 3.0 * np.pi * a * b * c
    inertia = np.stack([b * b + c * c, a * a + c * c, a * a + b * b], axis=1) * (mass / 5.0)[:, None]
    m = a.shape[0]
    return mass, inertia, axes.max(axis=1), np.zeros((m, 3)), np.tile([1.0, 0.0, 0.0, 0.0], (m, 1))


SHAPE = Shape(name="ellipsoid", code=ELLIPSOID, about="ellipsoid of semi-axes `axes` = [a, b, c]", axes=(3,),
              path=QUADRIC, resolvers=("yan2010", "support", "yan2010-f32", "yan2010-f32-world", "support-cold",
                                       "support-few", "support-plain"),
              mass_properties=mass_properties, surface=octant_surface, support=support,
              bed_axes=(1.2e-3, 0.96e-3, 0.72e-3), color="#d62728")

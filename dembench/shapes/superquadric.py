"""Superquadrics (LIGGGHTS' parameterisation): semi-axes a, b, c and blockiness n1, n2 >= 2,

    F(x) = (|x/a|^n2 + |y/b|^n2)^(n1/n2) + |z/c|^n1 <= 1,

an ellipsoid at n1 = n2 = 2, a cylinder with rounded rims as n1 grows, a cube with rounded edges as both do.

Support map (analytic): the body is the unit ball of a nested norm of (x/a, y/b, z/c), the inner an n2-norm
of (x, y), the outer an n1-norm; its support function is the dual norm of (a vx, b vy, c vz),

    h(v) = (r^p1 + |c vz|^p1)^(1/p1),   r = (|a vx|^p2 + |b vy|^p2)^(1/p2),   p = n / (n - 1),

with the support point s = grad h and the radius-of-curvature tensor Hess h. For n > 2 (p < 2) Hess h
grows like |v_k|^(p-2) near the face normals (the faces are flat there): it is floored at FLOOR of the
norm, and the resolver (shapes/convex.py) takes line-searched Newton steps.

Mass properties are closed form (Jaklic, Leonardis and Solina 2000, "Segmentation and Recovery of
Superquadrics", ch. 2, with eps = 2/n): V = 2abc e1 e2 B(e1/2, e1+1) B(e2/2, e2/2+1) and the moments below;
tests/test_superquadric.py checks them against Monte Carlo integration of F.
"""
import math

import numpy as np
from numba import njit

from .shape import CONVEX, Key, Shape

CODE = 4
BLOCKINESS_MAX = 10.0    # larger n: faces so flat that the Newton line search needs more than its steps
FLOOR = 1e-12            # |v_k| below this fraction of the norm counts as this much in Hess h


def _beta(x: float, y: float) -> float:
    return math.exp(math.lgamma(x) + math.lgamma(y) - math.lgamma(x + y))


def volume(a: float, b: float, c: float, n1: float, n2: float) -> float:
    """The volume (m^3) of the superquadric of semi-axes a, b, c (m) and blockiness n1, n2."""
    e1, e2 = 2.0 / n1, 2.0 / n2
    return 2.0 * a * b * c * e1 * e2 * _beta(e1 / 2, e1 + 1) * _beta(e2 / 2, e2 / 2 + 1)


def unit_inertia(a: float, b: float, c: float, n1: float, n2: float) -> np.ndarray:
    """Principal moments (3,) of inertia per unit density (m^5) about the centre, along x, y, z."""
    e1, e2 = 2.0 / n1, 2.0 / n2
    k = 0.5 * a * b * c * e1 * e2
    xy = _beta(1.5 * e2, 0.5 * e2) * _beta(0.5 * e1, 2 * e1 + 1)      # the x^2 (with a^2) and y^2 (b^2) parts
    zz = 4.0 * _beta(0.5 * e2, 0.5 * e2 + 1) * _beta(1.5 * e1, e1 + 1)  # the z^2 part (with c^2)
    return k * np.array([b * b * xy + c * c * zz, a * a * xy + c * c * zz, (a * a + b * b) * xy])


def surface(p, rows, u, M, o):
    """World points (k, V, U, 3) m of superquadrics `rows` from unit-sphere directions u (V, U, 3): each
    direction scaled onto the surface (F is homogeneous, F(t u) = t^n1 F(u), so t = F(u)^(-1/n1)) and
    placed by the shape frames M (n,3,3) and origins o (n,3); and the body of each (k,)."""
    ax, form = p.axes[rows][:, 0::2][:, None, None, :], p.form[rows][:, None, None, :]
    n1, n2 = form[..., 0], form[..., 1]
    v = np.abs(u[None] / ax)
    F = (v[..., 0] ** n2 + v[..., 1] ** n2) ** (n1 / n2) + v[..., 2] ** n1
    s = u[None] * (F ** (-1.0 / n1))[..., None]
    return o[rows, None, None, :] + np.einsum("nij,nvuj->nvui", M[rows], s), rows


def bounding_radius(a: float, b: float, c: float, n1: float, n2: float, samples: int = 400) -> float:
    """The largest distance (m) of the surface from the centre: a dense parametric sampling of one octant
    with a 1e-3 margin, never above the box corner sqrt(a^2 + b^2 + c^2)."""
    e1, e2 = 2.0 / n1, 2.0 / n2
    t, w = np.meshgrid(np.linspace(0.0, np.pi / 2, samples), np.linspace(0.0, np.pi / 2, samples), indexing="ij")
    ct, cw = np.cos(t) ** e1, np.cos(w) ** e2
    x, y, z = a * ct * cw, b * ct * np.sin(w) ** e2, c * np.sin(t) ** e1
    best = float(np.sqrt(x * x + y * y + z * z).max())
    return min(best * (1.0 + 1e-3), math.sqrt(a * a + b * b + c * c))


def mass_properties(axes, form, members, density):
    """The Shape contract's mass properties (shapes/shape.py) of superquadrics: principal frame = the axes."""
    m = axes.shape[0]
    mass, inertia, r_bound = np.empty(m), np.empty((m, 3)), np.empty(m)
    unit_shapes = {}       # bodies alike up to scale share one computation: V ~ s^3, I ~ s^5, r ~ s
    for i in range(m):
        scale = float(axes[i, 0])
        key = (round(axes[i, 2] / scale, 12), round(axes[i, 4] / scale, 12), float(form[i, 0]), float(form[i, 1]))
        if key not in unit_shapes:
            unit = (1.0, key[0], key[1], key[2], key[3])
            unit_shapes[key] = (volume(*unit), unit_inertia(*unit), bounding_radius(*unit))
        V, I, r = unit_shapes[key]
        mass[i] = density * V * scale ** 3
        inertia[i] = density * I * scale ** 5
        r_bound[i] = r * scale
    return mass, inertia, r_bound, np.zeros((m, 3)), np.tile([1.0, 0.0, 0.0, 0.0], (m, 1))


@njit(cache=True, inline="always")
def _pnorm2(x, y, p):
    """(|x|^p + |y|^p)^(1/p), its gradient (gx, gy) and Hess = (p-1)/g [diag(|x/g|^(p-2), |y/g|^(p-2))
    - grad grad^T] as (g, gx, gy, hxx, hxy, hyy); x, y not both zero."""
    ax, ay = abs(x), abs(y)
    top = max(ax, ay)
    g = top * ((ax / top) ** p + (ay / top) ** p) ** (1.0 / p)     # scaled: no overflow of |x|^p
    rx, ry = ax / g, ay / g
    gx = math.copysign(rx ** (p - 1.0), x)
    gy = math.copysign(ry ** (p - 1.0), y)
    k = (p - 1.0) / g
    return g, gx, gy, k * (rx ** (p - 2.0) - gx * gx), -k * gx * gy, k * (ry ** (p - 2.0) - gy * gy)


@njit(cache=True, inline="always")
def support(ax6, form, inv, vx, vy, vz):
    """h, the support point s (3) and Hess h (6: xx, xy, xz, yy, yz, zz) at unit v, shape frame, lengths
    times inv: the nested dual norm of the module docstring, by the chain rule through r."""
    a, b, c = ax6[0] * inv, ax6[2] * inv, ax6[4] * inv
    p1, p2 = form[0] / (form[0] - 1.0), form[1] / (form[1] - 1.0)
    w1, w2, w3 = a * vx, b * vy, c * vz
    top = FLOOR * max(abs(w1), abs(w2), abs(w3))   # no component zero: |w_k|^(p-2) stays finite, r > 0
    w1, w2, w3 = math.copysign(max(abs(w1), top), w1), math.copysign(max(abs(w2), top), w2), \
        math.copysign(max(abs(w3), top), w3)
    r, r1, r2, r11, r12, r22 = _pnorm2(w1, w2, p2)
    h, hr, h3, hrr, hr3, h33 = _pnorm2(r, w3, p1)
    # grad_w h = (hr r1, hr r2, h3); Hess_w h = J^T Hess_g J + hr Hess_r, J = d(r, w3)/dw
    g11 = hrr * r1 * r1 + hr * r11
    g12 = hrr * r1 * r2 + hr * r12
    g22 = hrr * r2 * r2 + hr * r22
    g13, g23 = hr3 * r1, hr3 * r2
    return (h, a * hr * r1, b * hr * r2, c * h3,
            a * a * g11, a * b * g12, a * c * g13, b * b * g22, b * c * g23, c * c * h33)


def _form(values: dict) -> tuple:
    return tuple(float(v) for v in values["blockiness"])


SHAPE = Shape(
    name="superquadric", code=CODE,
    about="superquadric (LIGGGHTS' shape superquadric): semi-axes a, b, c and blockiness n1, n2",
    axes=(3,), path=CONVEX, resolvers=("support", "support-cold", "support-few"),
    mass_properties=mass_properties, surface=surface, support=support,
    bed_axes=(1.2e-3, 0.96e-3, 0.72e-3), bed_keys=(("blockiness", [4.0, 4.0]),), color="#9467bd",
    keys=(Key("blockiness", 2, 2.0, BLOCKINESS_MAX, (2.0, 2.0),
              "n1, n2: the exponents of LIGGGHTS' superquadric (2, 2: the ellipsoid; larger: blockier)"),),
    form=_form, fields=("axes", "form"), reach=lambda ax6, form: bounding_radius(ax6[0], ax6[2], ax6[4], *form),
)

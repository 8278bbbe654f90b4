"""What the code asks of a shape: the contract every shape module declares once, as its `SHAPE`, and the
shape registry (shapes/registry.py) lists. Nothing outside a shape's module branches on what it is: scene
parsing reads its keys, `Particles.build` its mass properties, the contact model its path and support
map, the resolver table the resolvers it names, snapshots its fields, beds its bed axes, pictures its
surface and figures its colour.

Paths (how a run's pairs of this shape are resolved, shapes/driver.py):
    SPHERES   analytic (spheres: closed form)
    QUADRIC   the ellipsoid kernels (yan2010's sextic, the support Newton on quadrics)
    OCTANTS   the poly-ellipsoid kernels (octant pairs under yan2010, octant quadrics under support)
    MEMBERS   clumps: their member spheres, analytic
    CONVEX    any convex body given by its support map alone (shapes/convex.py: the support Newton
              with a line search, for support maps that are C^1 but not C^2, and curvature from the
              support map's Hessian); a run with one such body resolves all its pairs this way
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

SPHERES, QUADRIC, OCTANTS, MEMBERS, CONVEX = range(5)


@dataclass(frozen=True)
class Key:
    """A scene key of one shape, beyond its semi-axes (in `[generate]` and `[[particle]]`): `size` numbers,
    each in [lo, hi], `default` when the scene omits it (None: required)."""
    name: str
    size: int
    lo: float
    hi: float
    default: tuple | None
    about: str
    integer: bool = False


@dataclass(frozen=True)
class Shape:
    """One shape (module docstring). Arrays: axes (m,6) semi-axes (a+, a-, b+, b-, c+, c-) in m, form (m,2)
    the form exponents (a superquadric's blockiness; 2, 2 where a shape has none), members (m,) int64."""
    name: str
    code: int                      # the integer a Particles' `kind` column holds (stored in beds, snapshots)
    about: str
    axes: tuple                    # how many semi-axes a scene may give (1: sphere, 3, 6)
    path: int                      # SPHERES, QUADRIC, OCTANTS, MEMBERS or CONVEX
    resolvers: tuple               # the names of the RESOLVERS entries (shapes/resolvers.py) that handle it
    mass_properties: Callable      # (axes, form, members, density kg/m^3) -> mass (m,) kg, inertia (m,3)
    #                                kg m^2 principal, r_bound (m,) m, shape offset (m,3) m, shape rotation (m,4)
    surface: Callable              # (axes (6,), form (2,), k) -> (k, k, 3) points of its surface, body frame, m
    bed_axes: tuple                # semi-axes (m) of the study beds of this shape (bench/beds.py); (): none
    color: str                     # its colour in figures
    keys: tuple = ()               # Key, ...: its scene keys beyond `axes`
    form: Callable | None = None   # {key: values} -> (n1, n2): its form exponents from its keys
    support: Callable | None = None  # CONVEX: numba (ax6 (6,), form (2,), inv 1/m, vx, vy, vz) -> (h, sx, sy,
    #                                sz, H00, H01, H02, H11, H12, H22): support function, support point and
    #                                Hessian of h at unit v in its shape frame, lengths times inv
    reach: Callable | None = None  # (axes (6,), form (2,)) -> m: how far from its centre a body may reach (a
    #                                lattice site keeps that clear); None: its largest semi-axis
    fields: tuple = ("axes",)      # the Particles fields that hold its geometry (a restart must match them)
    bed_keys: tuple = ()           # (key, value), ...: its own scene keys in its study beds
    sweep_steps: int = 50_000      # particle-steps a sweep point of this shape times when told `--steps auto`

    def form_of(self, values: dict) -> tuple:
        """Its form exponents (n1, n2) from the values of its scene keys; 2, 2 for a shape without them."""
        return tuple(float(v) for v in self.form(values)) if self.form else (2.0, 2.0)

    def reach_of(self, axes6, form) -> float:
        """How far (m) from its centre a body of semi-axes axes6 (6,) and form exponents (2,) reaches: its
        `reach`, else its largest semi-axis."""
        return float(self.reach(axes6, np.asarray(form, dtype=float))) if self.reach else float(np.max(axes6))

"""The resolvers: one table, read by the Python side (scene validation, contact()) and, as scalars, by the
kernels (shapes/resolve.py).

Each entry says how its family's kernel is run (the shapes it handles are those whose Shape names it,
shapes/registry.py):
    family       ANALYTIC (spheres, clumps of spheres: closed form), YAN2010 (the paper's sextic),
                 SUPPORT (common-normal depth by Newton on the support functions)
    precision    yan2010's arithmetic: DOUBLE, F32 (the sextic in float32, no polish), F32_WORLD (that, with
                 the bodies as a float32 code in world coordinates sees them)
    few          support: 3 Newton steps per start, the last iterate accepted unconverged (else 30)
    compensated  support: the tiny-overlap recomputation in compensated arithmetic
    warm         support: start each pair from its last step's normal
Sphere-sphere pairs are analytic whatever the resolver; a poly-ellipsoid pair goes through yan2010's octant
pairs (shapes/octant_pairs.py) under yan2010 and through the poly-ellipsoid support kernel under the
support variants; the low-precision yan2010 variants take no poly-ellipsoids.
"""
from __future__ import annotations

from dataclasses import dataclass

from ..kinds import CLUMP, SPHERE
from .registry import SHAPES
from .yan2010 import DOUBLE, F32, F32_WORLD

ANALYTIC, YAN2010, SUPPORT = 0, 1, 2


@dataclass(frozen=True)
class Resolver:
    """One resolver of the table (module docstring): its name, the kinds it handles and its kernel's mode."""
    name: str
    family: int               # ANALYTIC, YAN2010 or SUPPORT
    about: str
    precision: int = DOUBLE
    few: bool = False
    compensated: bool = True
    warm: bool = True
    tolerance: float | None = None   # the relative error tests hold its depth to against the common-normal depth at
    #                                  overlaps of 1e-6 .. 1e-3 of the size (tests/test_registry.py); None: not that
    #                                  depth (yan2010's deepest points differ from it by a few %: its own 50-digit
    #                                  reference holds it, tests/test_ellipsoid_contact.py) or inexact by design

    @property
    def kinds(self) -> tuple:
        """The kind codes it handles: the shapes that name it (shapes/registry.py)."""
        return tuple(s.code for s in SHAPES if self.name in s.resolvers)

    def kernel_args(self) -> tuple:
        """(family, precision, few, compensated, warm): what the kernels are given."""
        return self.family, self.precision, self.few, self.compensated, self.warm


RESOLVERS = {r.name: r for r in (
    Resolver("analytic", ANALYTIC, "spheres and clumps of spheres: closed form, member by member", tolerance=1e-9),
    Resolver("yan2010", YAN2010,
             "Yan et al. 2010: deepest points from a sextic solved by companion-matrix eigenvalues "
             "(poly-ellipsoids: the paper code's octant pairs, pruned by bounding boxes)"),
    Resolver("support", SUPPORT,
             "penetration depth along the common normal: Newton on the support functions' overlap", tolerance=1e-6),
    # weaker variants, for the accuracy and stability studies (a scene may name them, to see what they do)
    Resolver("yan2010-f32", YAN2010,
             "yan2010 with the sextic rounded to float32, solved in float32, no Newton polish", precision=F32,
             tolerance=None),
    Resolver("yan2010-f32-world", YAN2010,
             "yan2010-f32 seeing the bodies through float32 quadric coefficients in world coordinates",
             precision=F32_WORLD),
    Resolver("support-cold", SUPPORT,
             "support without warm starts (every pair from the centre line and the axes)", warm=False,
             tolerance=1e-6),
    Resolver("support-few", SUPPORT,
             "support with 3 Newton steps per start, the last iterate taken as converged", few=True),
    Resolver("support-plain", SUPPORT,
             "support without the compensated recomputation of tiny overlaps", compensated=False,
             tolerance=1e-6),
)}


def default_resolver(kinds) -> str:
    """The resolver a scene gets when it names none: analytic for spheres only, else `support` (as
    accurate as yan2010 against the 50-digit references, for tiny overlaps, disks and needles, ~10x
    cheaper, and energy-conserving; tests/test_ellipsoid_contact.py, test_ellipsoid_physics.py).
    Paper-style sweeps name `yan2010` themselves."""
    return "analytic" if set(kinds) <= {SPHERE, CLUMP} else "support"

"""Contact resolution: the geometry of one pair of bodies (depth, normal, point, effective radius).

`RESOLVERS[name]` maps a resolver name to the kinds it resolves; the engine picks the kernel for the
scene's shapes. `contact(...)` resolves one pair from Python (tests, tools).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..particles import KIND_NAMES, SPHERE
from .contacts import Contacts
from .planes import Walls, resolve_sphere_walls
from .sphere import resolve_spheres, sphere_pair

RESOLVERS = {"analytic": (SPHERE,)}   # name -> kinds it can resolve


@dataclass(frozen=True)
class PairContact:
    depth: float          # m, > 0
    normal: np.ndarray    # (3,) unit, from a to b
    point: np.ndarray     # (3,) world, m
    radius: float         # effective Hertz radius R*, m


def contact(kind_a, axes_a, q_a, x_a, kind_b, axes_b, q_b, x_b, method=None) -> PairContact | None:
    """Resolve one pair: None when apart, else the PairContact. Orientations are (w,x,y,z) quaternions."""
    method = method or "analytic"
    if method not in RESOLVERS:
        raise ValueError(f"method = {method!r}: allowed: {', '.join(RESOLVERS)}")
    for k in (kind_a, kind_b):
        if k not in RESOLVERS[method]:
            allowed = ", ".join(KIND_NAMES[s] for s in RESOLVERS[method])
            raise ValueError(f"kind = {KIND_NAMES.get(k, k)}: resolver {method!r} handles {allowed}")
    xa, xb = np.asarray(x_a, float), np.asarray(x_b, float)
    ra, rb = float(np.max(axes_a)), float(np.max(axes_b))
    depth, nx, ny, nz, rs = sphere_pair(xa, ra, xb, rb)
    if depth <= 0.0 or rs == 0.0:
        return None
    n = np.array([nx, ny, nz])
    return PairContact(depth=depth, normal=n, point=xa + (ra - 0.5 * depth) * n, radius=rs)


__all__ = ["Contacts", "PairContact", "RESOLVERS", "Walls", "contact", "resolve_spheres",
           "resolve_sphere_walls"]

"""Contact resolution: the geometry of one pair of bodies (depth, normal, point, effective radius).

`RESOLVERS[name]` describes each resolver: the kinds it handles and its kernel code. Sphere-sphere pairs
are always analytic; `yan2010` is the paper's sextic method for any pair involving an ellipsoid.
`contact(...)` resolves one pair and `wall_contact(...)` one body against a plane, from Python (tests,
studies).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..particles import CLUMP, ELLIPSOID, KIND_NAMES, POLY_ELLIPSOID, SPHERE
from ..quaternion import to_matrix
from .contacts import Contacts
from .ellipsoid import make_workspace
from .support import support_pair
from .yan2010 import yan2010_pair
from .planes import WallList, Walls
from .polyellipsoid import poly_plane_support, poly_support_pair
from .resolve import (SUPPORT, SUPPORT_COLD, SUPPORT_FEW, SUPPORT_PLAIN, YAN2010, YAN2010_F32, YAN2010_F32_WORLD, _precision,
                      body_frames, body_frames_into, resolve_pairs, resolve_walls,
                      shape_frames, shape_frames_into)
from .sphere import resolve_spheres, sphere_pair


@dataclass(frozen=True)
class Resolver:
    name: str
    kinds: tuple          # body kinds it can resolve
    code: int             # kernel selector for resolve_pairs (0: spheres only)
    about: str


RESOLVERS = {r.name: r for r in (
    Resolver("analytic", (SPHERE, CLUMP), 0, "spheres and clumps of spheres: closed form, member by member"),
    Resolver("yan2010", (SPHERE, ELLIPSOID), YAN2010,
             "Yan et al. 2010: deepest points from a sextic solved by companion-matrix eigenvalues"),
    Resolver("support", (SPHERE, ELLIPSOID, POLY_ELLIPSOID), SUPPORT,
             "penetration depth along the common normal: Newton on the support functions' overlap"),
    # weaker variants, for the accuracy and stability studies (a scene may name them, to see what they do)
    Resolver("yan2010-f32", (SPHERE, ELLIPSOID), YAN2010_F32,
             "yan2010 with the sextic rounded to float32, solved in float32, no Newton polish"),
    Resolver("yan2010-f32-world", (SPHERE, ELLIPSOID), YAN2010_F32_WORLD,
             "yan2010-f32 seeing the bodies through float32 quadric coefficients in world coordinates"),
    Resolver("support-cold", (SPHERE, ELLIPSOID, POLY_ELLIPSOID), SUPPORT_COLD,
             "support without warm starts (every pair from the centre line and the axes)"),
    Resolver("support-few", (SPHERE, ELLIPSOID, POLY_ELLIPSOID), SUPPORT_FEW,
             "support with 3 Newton steps per start, the last iterate taken as converged"),
    Resolver("support-plain", (SPHERE, ELLIPSOID, POLY_ELLIPSOID), SUPPORT_PLAIN,
             "support without the compensated recomputation of tiny overlaps"),
)}
VARIANTS = ("yan2010-f32", "yan2010-f32-world", "support-cold", "support-few", "support-plain")


def default_resolver(kinds) -> str:
    """The resolver a scene gets when it names none: analytic for spheres only, else `support` (as
    accurate as yan2010 against the 50-digit references, for tiny overlaps, disks and needles, ~10x
    cheaper, and energy-conserving; tests/test_ellipsoid_contact.py, test_ellipsoid_physics.py).
    Paper-style sweeps name `yan2010` themselves."""
    return "analytic" if set(kinds) <= {SPHERE, CLUMP} else "support"


class UnresolvedPair(ArithmeticError):
    """The method could not resolve the pair (no Newton start converged, or the root finder failed): the
    answer is unknown, not "apart". The engine falls back to the other method and counts the pair
    (resolve_pairs: fallbacks, dropped)."""


@dataclass(frozen=True)
class PairContact:
    depth: float          # m, > 0
    normal: np.ndarray    # (3,) unit, from a to b
    point: np.ndarray     # (3,) world, m
    radius: float         # effective Hertz radius R*, m
    octants: tuple = None  # poly-ellipsoids: the octant (0-7, bit k: negative along axis k) of each body


def contact(kind_a, axes_a, q_a, x_a, kind_b, axes_b, q_b, x_b, method=None,
            paper_thresholds: bool = False) -> PairContact | None:
    """Resolve one pair: None when apart, else the PairContact. axes: 1, 3 or 6 semi-axes (m);
    q: (w,x,y,z) shape frame -> world (for a poly-ellipsoid its octant frame); x: centre of mass (m).
    paper_thresholds applies the paper code's absolute tolerances, minimum relative overlap and 1e-8 m
    overlap quantum (yan2010 only). Raises UnresolvedPair when the method cannot resolve the pair."""
    from ..particles import expand_axes, poly_moments

    method = method or default_resolver((kind_a, kind_b))
    if method not in RESOLVERS:
        raise ValueError(f"method = {method!r}: allowed: {', '.join(RESOLVERS)}")
    res = RESOLVERS[method]
    for k in (kind_a, kind_b):
        if k not in res.kinds:
            allowed = ", ".join(KIND_NAMES[s] for s in res.kinds)
            raise ValueError(f"kind = {KIND_NAMES.get(k, k)}: resolver {method!r} handles {allowed}")
    xa, xb = np.asarray(x_a, float), np.asarray(x_b, float)
    ea, eb = expand_axes(axes_a), expand_axes(axes_b)
    if res.code == 0:
        ra, rb = float(ea[0]), float(eb[0])
        depth, nx, ny, nz, rs = sphere_pair(xa, ra, xb, rb)
        if depth <= 0.0 or rs == 0.0:
            return None
        n = np.array([nx, ny, nz])
        return PairContact(depth=depth, normal=n, point=xa + (ra - 0.5 * depth) * n, radius=rs)
    if POLY_ELLIPSOID in (kind_a, kind_b):
        frames = []
        for q, e, x, k in ((q_a, ea, xa, kind_a), (q_b, eb, xb, kind_b)):
            R = np.empty((3, 3))
            to_matrix(np.asarray(q, float) / np.linalg.norm(q), R)
            centroid = poly_moments(e)[1] if k == POLY_ELLIPSOID else np.zeros(3)
            frames.append((x - R @ centroid, R))
        (oa, Ma), (ob, Mb) = frames
        out = poly_support_pair(oa, Ma, ea, ob, Mb, eb, float(max(ea.max(), eb.max())), np.zeros(3), np.empty(3),
                                make_workspace(), res.code == SUPPORT_FEW,
                                res.code != SUPPORT_PLAIN)
        if not out[10]:
            raise UnresolvedPair(f"{method}: no Newton start converged for this poly-ellipsoid pair")
        if out[0] <= 0.0:
            return None
        return PairContact(depth=out[0], normal=np.array(out[1:4]), point=np.array(out[4:7]), radius=out[7],
                           octants=(int(out[8]), int(out[9])))
    rots = []
    for q in (q_a, q_b):
        R = np.empty((3, 3))
        to_matrix(np.asarray(q, float) / np.linalg.norm(q), R)
        rots.append(R)
    scale = float(max(ea.max(), eb.max()))
    ws = make_workspace()
    if res.code in (SUPPORT, SUPPORT_COLD, SUPPORT_FEW, SUPPORT_PLAIN):     # one pair: never a warm start
        frames = [body_frames(np.asarray(q, float)[None, :] / np.linalg.norm(q), e[None, :])
                  for q, e in ((q_a, ea), (q_b, eb))]
        (Ra, Aa, Qa), (Rb, Ab, Qb) = frames
        out = support_pair(xa, Ra[0], ea[::2].copy(), Qa[0], Aa[0], xb, Rb[0], eb[::2].copy(), Qb[0], Ab[0], scale,
                           np.zeros(3), np.empty(3), ws, 3 if res.code == SUPPORT_FEW else 30,
                           res.code != SUPPORT_PLAIN)
        if not out[8]:
            raise UnresolvedPair(f"{method}: no Newton start converged for this pair")
    else:
        out = yan2010_pair(xa, rots[0], ea[::2].copy(), xb, rots[1], eb[::2].copy(), scale, ws, paper_thresholds,
                           _precision(res.code))
        if not out[8]:
            raise UnresolvedPair(f"{method}: the sextic's root finder did not converge for this pair")
    if out[0] <= 0.0:
        return None
    return PairContact(depth=out[0], normal=np.array(out[1:4]), point=np.array(out[4:7]), radius=out[7])


def wall_contact(kind, axes, q, x, normal, offset) -> PairContact | None:
    """One body against the plane normal . p = offset (normal (3,) unit, pointing out of the wall into the
    space): None when apart, else the PairContact (normal into the wall; octants: the body's octant)."""
    from ..particles import expand_axes, poly_moments

    e = expand_axes(axes)
    x = np.asarray(x, float)
    n = np.asarray(normal, float)
    if kind == SPHERE:
        depth = float(e[0] - (n @ x - offset))
        if depth <= 0.0:
            return None
        return PairContact(depth=depth, normal=-n, point=x - (e[0] - 0.5 * depth) * n, radius=float(e[0]))
    R = np.empty((3, 3))
    to_matrix(np.asarray(q, float) / np.linalg.norm(q), R)
    o = x - R @ (poly_moments(e)[1] if kind == POLY_ELLIPSOID else np.zeros(3))
    depth, sx, sy, sz, rs, code = poly_plane_support(o, R, e, n[0], n[1], n[2], float(offset), make_workspace())
    if depth <= 0.0:
        return None
    return PairContact(depth=depth, normal=-n, point=np.array([sx, sy, sz]) + 0.5 * depth * n, radius=rs,
                       octants=(int(code),))


__all__ = ["Contacts", "PairContact", "UnresolvedPair", "RESOLVERS", "WallList", "Walls", "body_frames", "contact", "default_resolver",
           "body_frames_into", "shape_frames", "shape_frames_into", "sphere_pair",
           "resolve_pairs", "resolve_spheres", "resolve_walls", "wall_contact"]

"""Contact resolution: the geometry of one pair of bodies (depth, normal, point, effective radius).

`RESOLVERS[name]` (shapes/resolvers.py) describes each resolver: the kinds it handles and how its kernel
runs. Sphere-sphere pairs are always analytic; `yan2010` is the paper's sextic method for any pair
involving an ellipsoid. `ContactModel` (shapes/driver.py) resolves a run's candidate pairs and walls;
`contact(...)` resolves one pair and `wall_contact(...)` one body against a plane through it, from Python
(tests, studies): what they report is what the engine computes.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..particles import CLUMP, POLY_ELLIPSOID, Particles, expand_axes
from .contacts import Contacts
from .driver import ContactModel
from .planes import WallList, Walls
from .resolve import body_frames, body_frames_into, shape_frames, shape_frames_into
from .registry import NAMES as KIND_NAMES
from .resolvers import RESOLVERS, Resolver, default_resolver
from .sphere import sphere_pair


class UnresolvedPair(ArithmeticError):
    """Neither the resolver nor the other method resolved the pair (no Newton start converged, the root
    finder failed): the answer is unknown, not "apart". The engine drops such a pair and counts it
    (ContactModel.dropped)."""


@dataclass(frozen=True)
class PairContact:
    """The contact of one pair (or one body and a wall) as contact() and wall_contact() report it."""
    depth: float          # m, > 0
    normal: np.ndarray    # (3,) unit, from a to b
    point: np.ndarray     # (3,) world, m
    radius: float         # effective Hertz radius R*, m
    octants: tuple = None  # poly-ellipsoids: the octant (0-7, bit k: negative along axis k) of each body


def _two_bodies(kinds, axes, qs, xs, names=("a", "b"), forms=None) -> Particles:
    """Particles of the given bodies, density 1, each input checked as a scene's (validate: semi-axes of
    1, 3 or 6 lengths in the physical range, q any finite non-zero 4-vector, normalised here, x a finite
    position; lists, tuples, arrays and numpy scalars alike): InputError, one line, naming the argument."""
    from ..validate import quaternion, vector

    label = (lambda what, n: f"{what}_{n}" if n else what)
    ax = [vector(label("axes", n), a, (1, 3, 6), kind="length") for n, a in zip(names, axes)]
    q = np.array([quaternion(label("q", n), v) for n, v in zip(names, qs)])
    x = np.array([vector(label("x", n), v, (3,), kind="coordinate") for n, v in zip(names, xs)])
    forms = [(2.0, 2.0) if f is None else f for f in (forms or [None] * len(kinds))]
    return Particles.build(np.arange(len(kinds)), np.array([expand_axes(a) for a in ax]), x, 1.0, q=q,
                           kind=_kinds(kinds, ax), form=np.array(forms, dtype=float))


def _kinds(kinds, axes):
    """The kind codes of bodies given as (kind, axes): a kind whose shape the axes cannot express exactly
    (a superquadric) as given; the others the simplest kind the axes allow, as a scene's [[particle]]."""
    from ..particles import kind_of_axes
    from .registry import shape_of

    return [int(k) if shape_of(k).form else kind_of_axes(expand_axes(a)) for k, a in zip(kinds, axes)]


def _pair_contact(con: Contacts, k: int, poly: bool, wall: bool = False) -> PairContact:
    octant = int(con.octant[k])
    octants = ((octant,) if wall else (octant // 8, octant % 8)) if poly else None
    return PairContact(depth=float(con.depth[k]), normal=con.normal[k].copy(), point=con.point[k].copy(),
                       radius=float(con.radius[k]), octants=octants)


def contact(kind_a, axes_a, q_a, x_a, kind_b, axes_b, q_b, x_b, method=None,
            paper_thresholds: bool = False, form_a=None, form_b=None) -> PairContact | None:
    """Resolve one pair as the engine does (ContactModel): None when apart, else the PairContact.
    axes: 1, 3 or 6 semi-axes (m); q: (w,x,y,z) shape frame -> world (for a poly-ellipsoid its octant
    frame); x: centre of mass (m). paper_thresholds applies the paper code's absolute tolerances, minimum
    relative overlap and 1e-8 m overlap quantum (yan2010 only). Raises UnresolvedPair when no method
    resolves the pair (the engine drops it); a pair the resolver cannot resolve but the other method can is
    resolved by the other, as in the engine. form: a superquadric's blockiness (n1, n2)."""
    method = method or default_resolver((kind_a, kind_b))
    if method not in RESOLVERS:
        raise ValueError(f"method = {method!r}: allowed: {', '.join(RESOLVERS)}")
    res = RESOLVERS[method]
    for k in (kind_a, kind_b):
        if k not in res.kinds:
            allowed = ", ".join(KIND_NAMES[s] for s in res.kinds)
            raise ValueError(f"kind = {KIND_NAMES.get(k, k)}: resolver {method!r} handles {allowed}")
        if k == CLUMP:
            raise ValueError("kind = clump: one pair of clumps needs their template; run them in a Simulation")
    p = _two_bodies((kind_a, kind_b), (axes_a, axes_b), (q_a, q_b), (x_a, x_b), forms=(form_a, form_b))
    model = ContactModel(p.kind.tolist(), res, paper_thresholds=paper_thresholds, capacity=1)
    con = model.resolve(p, np.array([[0, 1]], dtype=np.int64))
    if model.dropped:
        raise UnresolvedPair(f"{method}: neither it nor the other method resolves this pair")
    if con.count == 0:
        return None
    return _pair_contact(con, 0, POLY_ELLIPSOID in p.kind)


def wall_contact(kind, axes, q, x, normal, offset, form=None) -> PairContact | None:
    """One body against the plane normal . p = offset (normal (3,) unit, pointing out of the wall into the
    space), as the engine resolves it: None when apart, else the PairContact (normal into the wall;
    octants: the body's octant; form: a superquadric's blockiness)."""
    p = _two_bodies((kind,), (axes,), (q,), (x,), names=("",), forms=(form,))
    model = ContactModel(p.kind.tolist(), RESOLVERS[default_resolver(p.kind.tolist())], capacity=1)
    model.resolve(p, np.zeros((0, 2), dtype=np.int64))          # the body's frames
    out = model.resolve_walls(p, np.array([0]), 1, np.asarray(normal, float)[None, :],
                              np.array([float(offset)]), Contacts(1))
    if out.count == 0:
        return None
    return _pair_contact(out, 0, POLY_ELLIPSOID in p.kind, wall=True)


__all__ = ["Contacts", "ContactModel", "PairContact", "UnresolvedPair", "RESOLVERS", "Resolver", "WallList", "Walls",
           "body_frames", "body_frames_into", "contact", "default_resolver", "shape_frames", "shape_frames_into",
           "sphere_pair", "wall_contact"]

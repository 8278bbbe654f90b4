"""The one way contacts are resolved: the engine, the studies and `contact()` all go through ContactModel.

A run's contact model is chosen once, from the kinds of all its bodies (every MPI rank alike, whatever it
holds at a moment):
    SPHERES   every body a sphere: analytic, no frames
    CLUMPS    clumps of one template (with spheres): member spheres, analytic
    BODIES    ellipsoids and poly-ellipsoids (with spheres): the resolver's kernel, warm-started from the
              previous step's contacts
    CONVEX    a shape of the CONVEX path among them (a superquadric; shapes/shape.py): every pair by the
              support map of its shapes (shapes/convex.py), warm-started likewise
It owns this step's contacts and the last step's (the warm starts), the per-body frames of the bodies (R,
A, Q: rotation, quadric and its inverse (n,3,3); M, o: octant frames (n,3,3) and their origins (n,3)),
grows the contact buffers and checks what it is given. The kernels it runs are private to shapes/.
"""
from __future__ import annotations

from collections import namedtuple

import numpy as np

from ..particles import CLUMP, SPHERE, Particles
from .clump import _resolve_clump_pairs, _resolve_clump_walls
from .contacts import Contacts
from .convex import _resolve_convex, _resolve_convex_walls
from .registry import convex
from .resolve import _resolve_bodies, _resolve_walls, body_frames_into, shape_frames_into
from .resolvers import Resolver
from .sphere import _resolve_spheres

SPHERES, CLUMPS, BODIES, CONVEX = "spheres", "clumps", "bodies", "convex"
Frames = namedtuple("Frames", "R A Q M o")


def _frames(n: int) -> Frames:
    return Frames(*(np.zeros((n, 3, 3)) for _ in range(4)), np.zeros((n, 3)))


class ContactModel:
    """How one run resolves contacts. kinds: the kinds of all its bodies; resolver: a RESOLVERS entry that
    handles them; clump: the scene's ClumpTemplate (shapes/clump.py) when it has clumps; paper_thresholds:
    the paper code's tolerances (yan2010). capacity: contact rows to start with (grown as needed)."""

    def __init__(self, kinds, resolver: Resolver, clump=None, paper_thresholds: bool = False, capacity: int = 256):
        kinds = set(kinds)
        self.mode = (CLUMPS if CLUMP in kinds else SPHERES if kinds <= {SPHERE} else CONVEX if convex(kinds)
                     else BODIES)
        if self.mode == CLUMPS and clump is None:
            raise ValueError("a scene with clumps needs its clump template")
        self.resolver, self.clump, self.paper_thresholds = resolver, clump, bool(paper_thresholds)
        self.contacts = Contacts(capacity)       # this step's
        self.previous = Contacts(capacity)       # the last step's: the warm starts (BODIES)
        self.frames = _frames(0)
        self._scale = np.zeros(0)                # clumps: a clump's major semi-axis, a sphere's radius (m)
        self.fallbacks = self.dropped = 0        # of the last resolve()

    def _check(self, p: Particles, pairs: np.ndarray):
        if pairs.dtype != np.int64 or pairs.ndim != 2 or pairs.shape[1] != 2:
            raise TypeError(f"pairs: {pairs.dtype} {pairs.shape}; expected int64 (m, 2)")
        if p.x.dtype != np.float64 or p.x.shape != (p.n, 3):
            raise TypeError(f"particles.x: {p.x.dtype} {p.x.shape}; expected float64 ({p.n}, 3)")
        if self.mode != SPHERES and self.frames.R.shape[0] != p.n:
            self.frames = _frames(p.n)

    def resolve(self, p: Particles, pairs: np.ndarray) -> Contacts:
        """Resolve candidate pairs (m,2) of bodies p into self.contacts (returned); self.fallbacks and
        self.dropped count the pairs the other method resolved and those none did (shapes/resolve.py)."""
        self._check(p, pairs)
        self.fallbacks = self.dropped = 0
        con = self.contacts
        if self.mode == SPHERES:
            con.reserve(pairs.shape[0])
            con.count = _resolve_spheres(p.x, p.r_bound, pairs, con.i, con.j, con.depth, con.normal, con.point,
                                         con.radius)
        elif self.mode == CLUMPS:
            R, A, Q, _, _ = self.frames
            body_frames_into(p.q, p.axes, R, A, Q)
            tpl = self.clump
            scale = self._scale = np.where(p.kind == CLUMP, p.axes[:, 0], p.r_bound)
            con.reserve(pairs.shape[0])
            while True:                  # members may touch at several places: grow and resolve again
                con.count = _resolve_clump_pairs(p.x, p.kind, scale, R, tpl.pos, tpl.r, pairs, con.i, con.j,
                                                 con.sub, con.depth, con.normal, con.point, con.radius)
                if con.count <= con.capacity:
                    break
                con.reserve(con.count)
        else:
            prev, con = con, self.previous
            self.contacts, self.previous = con, prev
            con.reserve(pairs.shape[0])
            R, A, Q, M, o = self.frames
            body_frames_into(p.q, p.axes, R, A, Q)
            shape_frames_into(p.x, R, p.shape_q, p.shape_offset, M, o)
            if self.mode == CONVEX:
                _, _, few, _, warm = self.resolver.kernel_args()
                con.count, self.fallbacks, self.dropped = _resolve_convex(
                    p.x, p.kind, p.axes, p.form, p.r_bound, M, o, pairs, few, warm, prev.i, prev.j, prev.normal,
                    prev.count, con.i, con.j, con.depth, con.normal, con.point, con.radius, con.octant)
                return con
            con.count, self.fallbacks, self.dropped = _resolve_bodies(
                p.x, p.kind, p.axes, p.r_bound, R, A, Q, M, o, pairs, *self.resolver.kernel_args(),
                self.paper_thresholds, prev.i, prev.j, prev.normal, prev.count, con.i, con.j, con.depth, con.normal,
                con.point, con.radius, con.octant)
        return con

    def resolve_walls(self, p: Particles, rows: np.ndarray, n_rows: int, normals: np.ndarray, offsets: np.ndarray,
                      out: Contacts) -> Contacts:
        """Contacts of bodies rows[:n_rows] with the planes normals (k,3) . x = offsets (k,) (normals into the
        space) into `out` (returned; grown as needed). Uses the frames of the last resolve()."""
        if self.mode == CLUMPS:
            R, tpl, scale = self.frames.R, self.clump, self._scale
            while True:
                out.count = _resolve_clump_walls(p.x, p.kind, scale, R, tpl.pos, tpl.r, rows, n_rows, normals,
                                                 offsets, out.i, out.j, out.sub, out.depth, out.normal, out.point,
                                                 out.radius)
                if out.count <= out.capacity:
                    break
                out.reserve(out.count)
        elif self.mode == CONVEX:
            out.count = _resolve_convex_walls(p.x, p.kind, p.axes, p.form, p.r_bound, self.frames.M, self.frames.o,
                                              rows, n_rows, normals, offsets, out.i, out.j, out.depth, out.normal,
                                              out.point, out.radius, out.octant)
        else:
            out.count = _resolve_walls(p.x, p.kind, p.axes, p.r_bound, self.frames.M, self.frames.o, rows, n_rows,
                                       normals, offsets, out.i, out.j, out.depth, out.normal, out.point, out.radius,
                                       out.octant)
        return out

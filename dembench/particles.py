"""Particles: the structure-of-arrays container every kernel reads.

All arrays are SI float64 unless stated. Row k of every array is one particle; the order of rows is
the engine's (it may change, e.g. on MPI migration); `id` is the stable global identity.

Fields (n particles):
    id       (n,)   int64    global id, stable over a run
    kind     (n,)   int64    the shape's code (shapes/registry.py: 0 sphere, 1 ellipsoid, 2 poly-ellipsoid,
                             3 clump, 4 superquadric)
    axes     (n,6)  float64  body-frame semi-axes (a+, a-, b+, b-, c+, c-) in m; a sphere has six
                             equal values, an ellipsoid pairs them; a clump: the ellipsoid its members
                             were fitted in (shapes/clump.py; its members sit in the principal frame)
    x, v, w  (n,3)  float64  position (m), velocity (m/s), angular velocity (rad/s), world frame
    q        (n,4)  float64  unit quaternion body -> world, (w, x, y, z)
    mass     (n,)   float64  kg
    inertia  (n,3)  float64  principal moments of inertia (kg m^2), body frame
    r_bound  (n,)   float64  bounding-sphere radius about the centre of mass (m)
    shape_offset (n,3) float64  where the shape's own frame (a poly-ellipsoid's octant frame) has its
                             origin, in the body frame (m); zero for spheres and ellipsoids
    shape_q  (n,4)  float64  rotation shape frame -> body frame (w, x, y, z); identity unless poly
    members  (n,)   int64    a clump's number of member spheres; 0 for every other kind
    form     (n,2)  float64  form exponents (a superquadric's blockiness n1, n2); 2, 2 for every shape
                             without them (an ellipsoid is the superquadric of blockiness 2, 2)

What each kind is (its code, scene keys, mass properties, contact path) is its shape's module's, read
through the shape registry (shapes/registry.py).

The body frame is the principal frame with its origin at the centre of mass: x and q are the centre of
mass and the principal axes. A poly-ellipsoid's centre of mass is not its octants' common origin and its
principal axes tilt away from the octant axes, so its geometry is carried by shape_offset and shape_q.
"""
from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from .kinds import CLUMP, ELLIPSOID, MAX_MEMBERS, POLY_ELLIPSOID, SPHERE     # noqa: F401  (read from here)
from .quaternion import conjugate, multiply


def expand_axes(axes) -> np.ndarray:
    """Semi-axes given as 1 (sphere), 3 (ellipsoid a, b, c) or 6 values -> (6,) (a+, a-, b+, b-, c+, c-)."""
    a = np.asarray(axes, dtype=np.float64).ravel()
    if a.size == 1:
        return np.repeat(a, 6)
    if a.size == 3:
        return np.repeat(a, 2)
    if a.size == 6:
        return a.copy()
    raise ValueError(f"axes has {a.size} values; allowed: 1 (sphere), 3 (ellipsoid) or 6 (poly-ellipsoid)")


def kind_of_axes(axes6: np.ndarray) -> int:
    """The simplest kind that represents these (6,) semi-axes exactly: equal axes are a sphere."""
    if np.all(axes6 == axes6[0]):
        return SPHERE
    if axes6[0] == axes6[1] and axes6[2] == axes6[3] and axes6[4] == axes6[5]:
        return ELLIPSOID
    return POLY_ELLIPSOID


@dataclass
class Particles:
    """Structure of arrays for n rigid bodies; see the module docstring for shapes and units."""

    id: np.ndarray
    kind: np.ndarray
    axes: np.ndarray
    x: np.ndarray
    v: np.ndarray
    w: np.ndarray
    q: np.ndarray
    mass: np.ndarray
    inertia: np.ndarray
    r_bound: np.ndarray
    shape_offset: np.ndarray = None
    shape_q: np.ndarray = None
    members: np.ndarray = None
    form: np.ndarray = None

    def __post_init__(self):
        n = self.id.shape[0]
        if self.shape_offset is None:
            self.shape_offset = np.zeros((n, 3))
        if self.shape_q is None:
            self.shape_q = np.tile([1.0, 0.0, 0.0, 0.0], (n, 1))
        if self.members is None:
            self.members = np.zeros(n, dtype=np.int64)
        if self.form is None:
            self.form = np.full((n, 2), 2.0)
        expect = {"id": (n,), "kind": (n,), "axes": (n, 6), "x": (n, 3), "v": (n, 3), "w": (n, 3),
                  "q": (n, 4), "mass": (n,), "inertia": (n, 3), "r_bound": (n,), "shape_offset": (n, 3),
                  "shape_q": (n, 4), "members": (n,), "form": (n, 2)}
        for name, shape in expect.items():
            arr = getattr(self, name)
            dtype = np.int64 if name in ("id", "kind", "members") else np.float64
            arr = np.ascontiguousarray(arr, dtype=dtype)
            if arr.shape != shape:
                raise ValueError(f"Particles.{name}: shape {arr.shape}, expected {shape}")
            setattr(self, name, arr)

    @property
    def n(self) -> int:
        """The number of bodies."""
        return self.id.shape[0]

    def __len__(self) -> int:
        return self.n

    @classmethod
    def build(cls, ids, axes, x, density, v=None, w=None, q=None, members=None, kind=None, form=None) -> "Particles":
        """Particles from ids (n,), semi-axes (n,6), centres of mass (n,3) and a density (kg/m^3); q (n,4):
        orientations of the shape frames (a poly-ellipsoid's octant frame), turned into the principal
        body frame's (a clump's q orients its principal frame). kind (n,): the shapes' codes
        (shapes/registry.py); None: the simplest kind the axes allow (equal axes make a sphere), or a
        clump where members (n,) is above 0. form (n,2): the form exponents (None: 2, 2). Mass properties
        are each shape's (registry.mass_properties).
        """
        from .shapes.registry import mass_properties

        ids = np.asarray(ids, dtype=np.int64)
        n = ids.shape[0]
        axes = np.asarray(axes, dtype=np.float64).reshape(n, 6)
        members = np.zeros(n, dtype=np.int64) if members is None else np.asarray(members, dtype=np.int64)
        form = np.full((n, 2), 2.0) if form is None else np.asarray(form, dtype=np.float64).reshape(n, 2)
        if kind is None:
            kind = [CLUMP if k > 0 else kind_of_axes(a) for a, k in zip(axes, members)]
        kind = np.asarray(kind, dtype=np.int64).reshape(n)
        mass, inertia, r_bound, offset, shape_q = mass_properties(kind, axes, form, members, density)
        zeros = np.zeros((n, 3))
        if q is None:
            q = np.zeros((n, 4))
            q[:, 0] = 1.0
        q = np.array(q, dtype=np.float64).reshape(n, 4)
        turned = np.any(shape_q != [1.0, 0.0, 0.0, 0.0], axis=1)
        if np.any(turned):
            q[turned] = multiply(q[turned], conjugate(shape_q[turned]))     # R_body = R_shape S^T
        return cls(id=ids, kind=kind, axes=axes, x=x, v=zeros.copy() if v is None else v,
                   w=zeros.copy() if w is None else w, q=q, mass=mass, inertia=inertia, r_bound=r_bound,
                   shape_offset=offset, shape_q=shape_q, members=members, form=form)

    def copy(self) -> "Particles":
        """A copy, every array copied."""
        return Particles(**{f.name: getattr(self, f.name).copy() for f in fields(self)})

    def take(self, index) -> "Particles":
        """A new Particles holding rows `index` (int array or slice), copied."""
        return Particles(**{f.name: getattr(self, f.name)[index].copy() for f in fields(self)})

    @classmethod
    def concat(cls, parts) -> "Particles":
        """One Particles holding the rows of `parts` in order (None entries skipped)."""
        parts = [p for p in parts if p is not None]
        return cls(**{f.name: np.concatenate([getattr(p, f.name) for p in parts]) for f in fields(cls)})

    def sorted_by_id(self) -> "Particles":
        """A copy with the rows in ascending id order (stable)."""
        return self.take(np.argsort(self.id, kind="stable"))

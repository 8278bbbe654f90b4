"""Particles: the structure-of-arrays container every kernel reads.

All arrays are SI float64 unless stated. Row k of every array is one particle; the order of rows is
the engine's (it may change, e.g. on MPI migration); `id` is the stable global identity.

Fields (n particles):
    id       (n,)   int64    global id, stable over a run
    kind     (n,)   int64    0 sphere, 1 ellipsoid, 2 poly-ellipsoid
    axes     (n,6)  float64  body-frame semi-axes (a+, a-, b+, b-, c+, c-) in m; a sphere has six
                             equal values, an ellipsoid pairs them
    x, v, w  (n,3)  float64  position (m), velocity (m/s), angular velocity (rad/s), world frame
    q        (n,4)  float64  unit quaternion body -> world, (w, x, y, z)
    mass     (n,)   float64  kg
    inertia  (n,3)  float64  principal moments of inertia (kg m^2), body frame
    r_bound  (n,)   float64  bounding-sphere radius about the centre of mass (m)
"""
from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

SPHERE, ELLIPSOID, POLY_ELLIPSOID = 0, 1, 2
KIND_NAMES = {SPHERE: "sphere", ELLIPSOID: "ellipsoid", POLY_ELLIPSOID: "poly-ellipsoid"}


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


def mass_properties(kind: np.ndarray, axes: np.ndarray, density: float):
    """Mass (n,) in kg and principal inertia (n,3) in kg m^2 of solid bodies of uniform density (kg/m^3).

    Spheres and ellipsoids are closed-form (I = m/5 (b^2+c^2, a^2+c^2, a^2+b^2)); poly-ellipsoids are not
    supported yet and raise.
    """
    kind = np.asarray(kind)
    if np.any(kind == POLY_ELLIPSOID):
        raise ValueError("kind: poly-ellipsoid mass properties are not implemented yet (allowed: sphere, ellipsoid)")
    a, b, c = axes[:, 0], axes[:, 2], axes[:, 4]
    mass = density * 4.0 / 3.0 * np.pi * a * b * c
    inertia = np.stack([b * b + c * c, a * a + c * c, a * a + b * b], axis=1) * (mass / 5.0)[:, None]
    return mass, inertia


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

    def __post_init__(self):
        n = self.id.shape[0]
        expect = {"id": (n,), "kind": (n,), "axes": (n, 6), "x": (n, 3), "v": (n, 3), "w": (n, 3),
                  "q": (n, 4), "mass": (n,), "inertia": (n, 3), "r_bound": (n,)}
        for name, shape in expect.items():
            arr = getattr(self, name)
            dtype = np.int64 if name in ("id", "kind") else np.float64
            arr = np.ascontiguousarray(arr, dtype=dtype)
            if arr.shape != shape:
                raise ValueError(f"Particles.{name}: shape {arr.shape}, expected {shape}")
            setattr(self, name, arr)

    @property
    def n(self) -> int:
        return self.id.shape[0]

    def __len__(self) -> int:
        return self.n

    @classmethod
    def build(cls, ids, axes, x, density, v=None, w=None, q=None) -> "Particles":
        """Particles from ids (n,), semi-axes (n,6), positions (n,3) and a density (kg/m^3).

        The kind of each body is the simplest one its axes allow (equal axes make a sphere).
        """
        ids = np.asarray(ids, dtype=np.int64)
        n = ids.shape[0]
        axes = np.asarray(axes, dtype=np.float64).reshape(n, 6)
        kind = np.array([kind_of_axes(a) for a in axes], dtype=np.int64)
        mass, inertia = mass_properties(kind, axes, density)
        zeros = np.zeros((n, 3))
        if q is None:
            q = np.zeros((n, 4))
            q[:, 0] = 1.0
        return cls(id=ids, kind=kind, axes=axes, x=x, v=zeros.copy() if v is None else v,
                   w=zeros.copy() if w is None else w, q=q, mass=mass, inertia=inertia,
                   r_bound=axes.max(axis=1))

    def copy(self) -> "Particles":
        return Particles(**{f.name: getattr(self, f.name).copy() for f in fields(self)})

    def take(self, index) -> "Particles":
        """A new Particles holding rows `index` (int array or slice), copied."""
        return Particles(**{f.name: getattr(self, f.name)[index].copy() for f in fields(self)})

    def sorted_by_id(self) -> "Particles":
        return self.take(np.argsort(self.id, kind="stable"))

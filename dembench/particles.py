"""Particles: the structure-of-arrays container every kernel reads.

All arrays are SI float64 unless stated. Row k of every array is one particle; the order of rows is
the engine's (it may change, e.g. on MPI migration); `id` is the stable global identity.

Fields (n particles):
    id       (n,)   int64    global id, stable over a run
    kind     (n,)   int64    0 sphere, 1 ellipsoid, 2 poly-ellipsoid, 3 clump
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

The body frame is the principal frame with its origin at the centre of mass: x and q are the centre of
mass and the principal axes. A poly-ellipsoid's centre of mass is not its octants' common origin and its
principal axes tilt away from the octant axes, so its geometry is carried by shape_offset and shape_q.
"""
from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from .kinds import CLUMP, ELLIPSOID, KIND_NAMES, MAX_MEMBERS, POLY_ELLIPSOID, SPHERE     # noqa: F401  (read from here)
from .quaternion import conjugate, from_matrix, multiply, principal_frame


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


OCTANTS = np.array([(sx, sy, sz) for sx in (1, -1) for sy in (1, -1) for sz in (1, -1)], dtype=np.float64)


def octant_axes(axes6: np.ndarray, signs) -> tuple:
    """Semi-axes (A, B, C) of the octant with signs (sx, sy, sz) of a (6,) poly-ellipsoid (a+, a-, b+, b-, c+, c-)."""
    return (axes6[0] if signs[0] > 0 else axes6[1], axes6[2] if signs[1] > 0 else axes6[3],
            axes6[4] if signs[2] > 0 else axes6[5])


def poly_moments(axes6: np.ndarray):
    """Volume (m^3), centroid d (3,) and second moments M_ij = integral x_i x_j dV (3,3) of a
    poly-ellipsoid in its octant frame (Peters et al. 2009: eight octant ellipsoids sharing axes).
    Per octant of semi-axes A, B, C and signs s: V = pi ABC/6, integral x = s_x pi A^2 BC/16,
    integral x^2 = pi A^3 BC/30, integral xy = s_x s_y A^2 B^2 C/15 (and cyclic)."""
    V = 0.0
    S = np.zeros(3)
    M = np.zeros((3, 3))
    for s in OCTANTS:
        ax = np.array(octant_axes(axes6, s))
        abc = ax.prod()
        V += np.pi * abc / 6.0
        S += s * np.pi * abc * ax / 16.0
        M += np.diag(np.pi * abc * ax ** 2 / 30.0)
        for i, j in ((0, 1), (0, 2), (1, 2)):
            v = s[i] * s[j] * abc * ax[i] * ax[j] / 15.0
            M[i, j] += v
            M[j, i] += v
    return V, S / V, M


def poly_bounding_radius(axes6: np.ndarray, centre: np.ndarray, samples: int = 200) -> float:
    """Bounding radius (m) of a poly-ellipsoid about `centre` (octant frame): the largest distance over a
    dense parametric sampling of each octant's surface patch, with a 1e-3 margin, never above the
    rigorous bound |centre| + largest semi-axis."""
    t = np.linspace(0.0, np.pi / 2, samples)
    th, ph = np.meshgrid(t, t, indexing="ij")
    unit = np.stack([np.cos(th) * np.cos(ph), np.cos(th) * np.sin(ph), np.sin(th)], axis=-1).reshape(-1, 3)
    best = 0.0
    for s in OCTANTS:
        pts = unit * s * np.array(octant_axes(axes6, s))
        best = max(best, float(np.sqrt(((pts - centre) ** 2).sum(axis=1)).max()))
    return min(best * (1.0 + 1e-3), float(np.linalg.norm(centre) + axes6.max()))


def clump_ratios(axes6: np.ndarray) -> tuple:
    """(b/a, c/a) of the ellipsoid a clump was fitted in, rounded so bodies alike up to scale share one
    template."""
    return (round(float(axes6[2] / axes6[0]), 12), round(float(axes6[4] / axes6[0]), 12))


def mass_properties(kind: np.ndarray, axes: np.ndarray, density: float, members=None):
    """Mass (n,) kg, principal inertia (n,3) kg m^2, bounding radius about the centre of mass (n,) m,
    shape offset (n,3) m and shape rotation (n,4) (see the module docstring) of solid bodies of uniform
    density (kg/m^3). Spheres and ellipsoids are closed form (I = m/5 (b^2+c^2, a^2+c^2, a^2+b^2));
    poly-ellipsoids from their octant moments: I_cm = rho (tr M 1 - M) - m (|d|^2 1 - d d^T),
    diagonalised; clumps (members (n,): their sphere counts) from their template (shapes/clump.py)."""
    kind = np.asarray(kind)
    n = kind.shape[0]
    a, b, c = axes[:, 0], axes[:, 2], axes[:, 4]
    mass = density * 4.0 / 3.0 * np.pi * a * b * c
    inertia = np.stack([b * b + c * c, a * a + c * c, a * a + b * b], axis=1) * (mass / 5.0)[:, None]
    r_bound = axes.max(axis=1)
    offset = np.zeros((n, 3))
    shape_q = np.tile([1.0, 0.0, 0.0, 0.0], (n, 1))
    unit_shapes = {}       # bodies alike up to scale share one computation: V ~ s^3, I ~ s^5, d, r ~ s
    for i in np.nonzero(kind == POLY_ELLIPSOID)[0]:
        scale = float(axes[i].max())
        key = tuple(np.round(axes[i] / scale, 12))
        if key not in unit_shapes:
            unit = axes[i] / scale
            V, d, M = poly_moments(unit)
            I_cm = (np.trace(M) * np.eye(3) - M) - V * (d @ d * np.eye(3) - np.outer(d, d))
            moments, P = principal_frame(I_cm)
            unit_shapes[key] = (V, moments, poly_bounding_radius(unit, d), -P.T @ d, from_matrix(P.T))
        V, moments, r, off, q = unit_shapes[key]
        mass[i] = density * V * scale ** 3
        inertia[i] = density * moments * scale ** 5
        r_bound[i] = r * scale
        offset[i] = off * scale            # x_body = P^T (x_octant - d)
        shape_q[i] = q
    if np.any(kind == CLUMP):
        from .shapes.clump import clump_template

        for i in np.nonzero(kind == CLUMP)[0]:
            t = clump_template(clump_ratios(axes[i]), int(members[i]))
            a = float(axes[i, 0])
            mass[i] = density * t.volume * a ** 3
            inertia[i] = density * t.inertia * a ** 5
            r_bound[i] = t.r_bound * a
    return mass, inertia, r_bound, offset, shape_q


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

    def __post_init__(self):
        n = self.id.shape[0]
        if self.shape_offset is None:
            self.shape_offset = np.zeros((n, 3))
        if self.shape_q is None:
            self.shape_q = np.tile([1.0, 0.0, 0.0, 0.0], (n, 1))
        if self.members is None:
            self.members = np.zeros(n, dtype=np.int64)
        expect = {"id": (n,), "kind": (n,), "axes": (n, 6), "x": (n, 3), "v": (n, 3), "w": (n, 3),
                  "q": (n, 4), "mass": (n,), "inertia": (n, 3), "r_bound": (n,), "shape_offset": (n, 3),
                  "shape_q": (n, 4), "members": (n,)}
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
    def build(cls, ids, axes, x, density, v=None, w=None, q=None, members=None) -> "Particles":
        """Particles from ids (n,), semi-axes (n,6), centres of mass (n,3) and a density (kg/m^3); q (n,4):
        orientations of the shape frames (a poly-ellipsoid's octant frame), turned into the principal
        body frame's (a clump's q orients its principal frame). The kind of each body is the simplest one
        its axes allow (equal axes make a sphere), or a clump where members (n,) is above 0.
        """
        ids = np.asarray(ids, dtype=np.int64)
        n = ids.shape[0]
        axes = np.asarray(axes, dtype=np.float64).reshape(n, 6)
        members = np.zeros(n, dtype=np.int64) if members is None else np.asarray(members, dtype=np.int64)
        kind = np.array([CLUMP if k > 0 else kind_of_axes(a) for a, k in zip(axes, members)], dtype=np.int64)
        mass, inertia, r_bound, offset, shape_q = mass_properties(kind, axes, density, members)
        zeros = np.zeros((n, 3))
        if q is None:
            q = np.zeros((n, 4))
            q[:, 0] = 1.0
        q = np.array(q, dtype=np.float64).reshape(n, 4)
        poly = kind == POLY_ELLIPSOID
        if np.any(poly):
            q[poly] = multiply(q[poly], conjugate(shape_q[poly]))     # R_body = R_shape S^T
        return cls(id=ids, kind=kind, axes=axes, x=x, v=zeros.copy() if v is None else v,
                   w=zeros.copy() if w is None else w, q=q, mass=mass, inertia=inertia, r_bound=r_bound,
                   shape_offset=offset, shape_q=shape_q, members=members)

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

"""The named records the numba kernels take: each a StructRef (numba.experimental.structref) holding the
arrays and scalars of one concept, built once in Python and passed as one argument, read by field name
inside the kernels (a kernel copies the fields it loops over into locals first, so its loops are what they
were with the arrays passed one by one). A StructRef crosses from Python into a kernel in about a
microsecond, whatever it holds (a namedtuple of arrays costs ~10 us: numba types it field by field).

    Bodies        the rows of a Particles (particles.py: its fields, units and shapes), the force and
                  torque accumulators f, t (n,3) N and N m, and `owned`: rows < owned are this rank's
                  own, the rest halo copies (MPI; serially owned = n)
    Frames        per-body frames (shapes/resolve.py): R, A, Q (n,3,3) rotation, quadric and its inverse,
                  M (n,3,3) and o (n,3) the octant frames and their origins
    ContactRows   a Contacts' arrays (shapes/contacts.py: i, j, sub, depth, normal, point, radius, octant,
                  fn, ft), `capacity` rows
    Springs       one side of a ContactHistory (physics/history.py): count (n,), partner (n,K),
                  spring (n,K,3), radius and offset (n,K)
    WallSprings   its wall slots: spring (n,W,3), radius and offset (n,W), step (n,W) int64
    ForceLaw      the contact law's constants (physics/material.ContactLaw): e_star, g_star (Pa), gamma,
                  mu, dt (s), tangential (a Mindlin spring), track (history kept), radius_law
                  (physics/forces.HERTZ_RADIUS_LAWS)
    ResolverMode  a resolver's kernel settings (shapes/resolvers.Resolver.kernel_args) and paper_thresholds
    Clumps        the clump template's members pos (k,3) and r (k,) (unit major semi-axis) and each body's
                  scale (n,) m
    Planes        walls: normals (k,3) into the space and offsets (k,) m (normal . x = offset)
Build them with the functions below (bodies(), contact_rows(), ...): each calls a cached kernel that makes the
record from a tuple of its fields in FIELDS order (one argument, typed by numba's fast path for tuples; a
record built by its class from Python compiles a constructor in every process). What the kernels return is
a namedtuple (ForceSums, Resolved), read by name.
"""
from __future__ import annotations

from collections import namedtuple

import numpy as np
from numba import njit, types
from numba.experimental import structref


class _Record(types.StructRef):
    """A record's numba type: its fields as given, literals widened to their types."""

    def preprocess_fields(self, fields):
        return tuple((name, types.unliteral(typ)) for name, typ in fields)


def _proxy(type_class, name: str, fields: str, doc: str):
    """The Python face of a record type: a class of `name` whose instances the kernels read by field."""
    cls = type(name, (structref.StructRefProxy,), {"__module__": __name__, "__doc__": doc,
                                                   "__slots__": (), "FIELDS": tuple(fields.split())})
    structref.define_proxy(cls, type_class, list(cls.FIELDS))
    return cls


@structref.register
class BodiesType(_Record):
    """numba's type of a Bodies record (its fields typed from the values it is built with)."""


@structref.register
class FramesType(_Record):
    """numba's type of a Frames record (its fields typed from the values it is built with)."""


@structref.register
class ContactRowsType(_Record):
    """numba's type of a ContactRows record (its fields typed from the values it is built with)."""


@structref.register
class SpringsType(_Record):
    """numba's type of a Springs record (its fields typed from the values it is built with)."""


@structref.register
class WallSpringsType(_Record):
    """numba's type of a WallSprings record (its fields typed from the values it is built with)."""


@structref.register
class ForceLawType(_Record):
    """numba's type of a ForceLaw record (its fields typed from the values it is built with)."""


@structref.register
class ResolverModeType(_Record):
    """numba's type of a ResolverMode record (its fields typed from the values it is built with)."""


@structref.register
class ClumpsType(_Record):
    """numba's type of a Clumps record (its fields typed from the values it is built with)."""


@structref.register
class PlanesType(_Record):
    """numba's type of a Planes record (its fields typed from the values it is built with)."""


Bodies = _proxy(BodiesType, "Bodies", "id kind axes x v w q mass inertia r_bound shape_offset shape_q members f t owned",
                "The bodies' rows, their force and torque accumulators and the own-row count.")
Frames = _proxy(FramesType, "Frames", "R A Q M o", "Per-body frames: rotation, quadric, its inverse, octant frames.")
ContactRows = _proxy(ContactRowsType, "ContactRows", "i j sub depth normal point radius octant fn ft",
                     "A Contacts' arrays.")
Springs = _proxy(SpringsType, "Springs", "count partner spring radius offset", "One side of the pair history.")
WallSprings = _proxy(WallSpringsType, "WallSprings", "spring radius offset step", "The wall history.")
ForceLaw = _proxy(ForceLawType, "ForceLaw", "e_star g_star gamma mu dt tangential track radius_law",
                  "The contact law's constants.")
ResolverMode = _proxy(ResolverModeType, "ResolverMode", "family precision few compensated warm paper_thresholds",
                      "A resolver's kernel settings.")
Clumps = _proxy(ClumpsType, "Clumps", "pos r scale", "The clump template's members and each body's scale.")
Planes = _proxy(PlanesType, "Planes", "normals offsets", "Walls as planes normal . x = offset.")

ForceSums = namedtuple("ForceSums", "energy slots_needed worst_overlap worst_contact")
ForceSums.__doc__ = ("Of a force pass: elastic energy (J), history slots a body needed (pairs), the largest "
                     "overlap over the smaller radius and its contact row (-1: none).")
Resolved = namedtuple("Resolved", "count fallbacks dropped")
Resolved.__doc__ = "Of a resolution: contacts written, pairs resolved by the other method, pairs left out."


# ---- constructors: a cached kernel per record, from its fields in FIELDS order --------------------------
@njit(cache=True)
def _bodies(a):
    return Bodies(a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7], a[8], a[9], a[10], a[11], a[12], a[13], a[14],
                  a[15])


@njit(cache=True)
def _frames(a):
    return Frames(a[0], a[1], a[2], a[3], a[4])


@njit(cache=True)
def _contact_rows(a):
    return ContactRows(a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7], a[8], a[9])


@njit(cache=True)
def _springs(a):
    return Springs(a[0], a[1], a[2], a[3], a[4])


@njit(cache=True)
def _wall_springs(a):
    return WallSprings(a[0], a[1], a[2], a[3])


@njit(cache=True)
def _force_law(a):
    return ForceLaw(a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7])


@njit(cache=True)
def _resolver_mode(a):
    return ResolverMode(a[0], a[1], a[2], a[3], a[4], a[5])


@njit(cache=True)
def _clumps(a):
    return Clumps(a[0], a[1], a[2])


@njit(cache=True)
def _planes(a):
    return Planes(a[0], a[1])


def bodies(p, f: np.ndarray, t: np.ndarray, owned: int):
    """The Bodies record of Particles p with accumulators f, t (n,3) and `owned` own rows."""
    return _bodies((p.id, p.kind, p.axes, p.x, p.v, p.w, p.q, p.mass, p.inertia, p.r_bound, p.shape_offset,
                    p.shape_q, p.members, f, t, np.int64(owned)))


def frames(R, A, Q, M, o):
    """The Frames record of these arrays (shapes/resolve.py's body_frames_into and shape_frames_into)."""
    return _frames((R, A, Q, M, o))


def contact_rows(c):
    """The ContactRows record of a Contacts (its arrays now; rebuilt when it grows)."""
    return _contact_rows((c.i, c.j, c.sub, c.depth, c.normal, c.point, c.radius, c.octant, c.fn, c.ft))


def springs(count, partner, spring, radius, offset):
    """A Springs record (one side of a ContactHistory)."""
    return _springs((count, partner, spring, radius, offset))


def wall_springs(spring, radius, offset, step):
    """A WallSprings record."""
    return _wall_springs((spring, radius, offset, step))


def force_law(e_star, g_star, gamma, mu, dt, tangential, track, radius_law):
    """A ForceLaw record (floats, two flags and an int)."""
    return _force_law((float(e_star), float(g_star), float(gamma), float(mu), float(dt), bool(tangential),
                       bool(track), np.int64(radius_law)))


def resolver_mode(family, precision, few, compensated, warm, paper_thresholds):
    """A ResolverMode record (ints and flags)."""
    return _resolver_mode((np.int64(family), np.int64(precision), bool(few), bool(compensated), bool(warm),
                           bool(paper_thresholds)))


def clumps(pos, r, scale):
    """A Clumps record: template members pos (k,3), r (k,), bodies' scale (n,) m."""
    return _clumps((pos, r, scale))


def planes(normals, offsets):
    """A Planes record: normals (k,3), offsets (k,)."""
    return _planes((normals, offsets))

"""Particle state in HDF5: one dataset per Particles field, attributes for provenance; written atomically.

Every dataset carries a checksum (attribute `sha256`: of its dtype, shape and bytes), verified on read, so
a flipped bit is found when the file is read rather than simulated; a dataset without one is refused unless
the caller passes legacy=True (the CLI's --legacy). What is read is then checked as the engine needs it
(check_particles: dtypes, finiteness, unique ids, unit quaternions). Read errors raise SnapshotError with
one line naming the file and the dataset.
"""
from __future__ import annotations

import hashlib
import json
from contextlib import contextmanager
from dataclasses import fields

import h5py
import numpy as np

from ..particles import Particles
from ..shapes.registry import NAMES as KIND_NAMES, SHAPES, shape_of
from ..validate import MAX_BODIES, InputError
from .atomic import atomic_path

OPTIONAL = ("shape_offset", "shape_q", "members", "form")     # Particles fields that older files lack


class SnapshotError(InputError):
    """An HDF5 file cannot be read as the particle file or snapshot asked for (message: one line)."""


def checksum(data: np.ndarray) -> str:
    """The SHA-256 (hex) of an array's dtype, shape and bytes: a dataset's `sha256` attribute."""
    a = np.ascontiguousarray(data)
    h = hashlib.sha256(f"{a.dtype.str}{a.shape}".encode())
    h.update(a.tobytes())
    return h.hexdigest()


def write_dataset(h, name: str, data, **options):
    """Dataset `name` (path inside h) holding data, with its checksum; options: h5py's (compression …)."""
    data = np.asarray(data)
    h.create_dataset(name, data=data, **options).attrs["sha256"] = checksum(data)


def read_dataset(h, name: str, path, legacy: bool = False) -> np.ndarray:
    """The dataset's values, checked against its checksum; one without a checksum (a file written before
    checksums, or by another program, or with the attribute deleted) only with `legacy`."""
    if name not in h:
        raise SnapshotError(f"{path}: no dataset /{name} (not a dembench particle file or snapshot, or "
                            "written by another program)")
    d = h[name]
    if not isinstance(d, h5py.Dataset):
        raise SnapshotError(f"{path}: /{name} is a group, not a dataset")
    try:
        data = np.array(d[()])
    except OSError as exc:
        raise SnapshotError(f"{path}: /{name} cannot be read ({exc}): the file is damaged") from None
    want = d.attrs.get("sha256")
    if want is None and not legacy:
        raise SnapshotError(f"{path}: /{name} has no checksum (sha256 attribute): written before checksums or by "
                            "another program; pass --legacy to read it unchecked")
    if want is not None and checksum(data) != (want.decode() if isinstance(want, bytes) else want):
        raise SnapshotError(f"{path}: /{name} does not match its checksum: the file is damaged")
    return data


@contextmanager
def open_h5(path):
    """h5py.File(path, "r"), with a file that is not HDF5 (or cannot be opened) refused in one line."""
    try:
        h = h5py.File(path, "r")
    except OSError as exc:
        why = "not an HDF5 file" if "signature" in str(exc) else " ".join(str(exc).split())
        raise SnapshotError(f"{path}: cannot be read as HDF5 ({why})") from None
    with h:
        yield h


H5_OVERHEAD = 1 << 20      # bytes an HDF5 file holds beyond its datasets' data (headers, attributes), at most


def check_file_size(nbytes: int):
    """Refuse (OSError EFBIG, before anything is written) a file of about `nbytes` that this process's file-size
    limit (ulimit -f) would cut: HDF5 fails mid-write there in ways it does not recover from."""
    import errno
    import resource

    soft = resource.getrlimit(resource.RLIMIT_FSIZE)[0]
    if soft != resource.RLIM_INFINITY and nbytes + H5_OVERHEAD > soft:
        raise OSError(errno.EFBIG, f"a file of about {nbytes + H5_OVERHEAD:,} bytes is past the file-size limit "
                                   f"of {soft:,} bytes")


@contextmanager
def atomic_h5(path, before_rename=None, nbytes: int = 0):
    """An HDF5 file open for writing that appears at `path` only whole: written to a temporary file beside
    it, synced to disk, then renamed over it (an interrupted write leaves the previous file as it was).
    nbytes: the data it will hold (checked against the file-size limit first). before_rename(): called
    between the sync and the rename (the tests' fault injection)."""
    check_file_size(nbytes)
    with atomic_path(path, before_rename) as tmp, h5py.File(tmp, "w") as h:
        yield h


def written_fields(particles: Particles) -> list:
    """The Particles fields a file of these bodies holds: every field but those that only some shapes
    declare (Shape.fields, shapes/registry.py) and none of these bodies' shapes does."""
    declared = {f for s in SHAPES for f in s.fields}
    used = {f for code in set(particles.kind.tolist()) for f in shape_of(code).fields}
    return [f.name for f in fields(Particles) if f.name in used or f.name not in declared - {"axes"}]


def write_particle_group(h, particles: Particles):
    """The Particles fields of written_fields to datasets /particles/<field> of `h`, each with its checksum
    (a field left out reads back as its default)."""
    for name in written_fields(particles):
        write_dataset(h, f"particles/{name}", getattr(particles, name))


INTEGER_FIELDS = ("id", "kind", "members")


def check_particles(got: dict, path) -> dict:
    """The datasets of a Particles (name -> array) as the engine needs them, else SnapshotError naming the
    first that is not: integer fields int64, the others float64 (a float32 file loses the digits the
    contact resolution works at), every value finite, at most MAX_BODIES rows, ids unique and >= 0, unit
    quaternions."""
    n = len(got["id"]) if got["id"].ndim else -1
    if not 0 <= n <= MAX_BODIES:
        raise SnapshotError(f"{path}: /particles/id has shape {got['id'].shape}: not a list of up to "
                            f"{MAX_BODIES:,} ids")
    for name, a in got.items():
        want = np.int64 if name in INTEGER_FIELDS else np.float64
        if a.dtype != want:
            raise SnapshotError(f"{path}: /particles/{name} is {a.dtype}, must be {np.dtype(want)}")
        if a.shape[:1] != (n,):
            raise SnapshotError(f"{path}: /particles/{name} has shape {a.shape}, expected {n} rows")
        if want == np.float64 and not np.isfinite(a).all():
            k = int(np.argmin(np.isfinite(a).reshape(n, -1).all(axis=1)))
            raise SnapshotError(f"{path}: /particles/{name} of body {int(got['id'][k])} is not finite "
                                f"({a[k].tolist()})")
    bad = ~np.isin(got["kind"], list(KIND_NAMES))
    if bad.any():
        raise SnapshotError(f"{path}: /particles/kind of body {int(got['id'][bad.argmax()])} is "
                            f"{int(got['kind'][bad.argmax()])} (allowed: {', '.join(f'{k} {v}' for k, v in KIND_NAMES.items())})")
    ids = got["id"]
    if n and (ids.min() < 0 or len(np.unique(ids)) != n):
        k = n - len(np.unique(ids))
        raise SnapshotError(f"{path}: /particles/id holds {'negative' if ids.min() < 0 else f'{k} duplicated'} "
                            "ids (each body needs its own id >= 0)")
    for name in ("q", "shape_q"):
        if name in got and n:
            off = np.abs(np.linalg.norm(got[name], axis=1) - 1.0)
            if off.max() > 1e-6:
                raise SnapshotError(f"{path}: /particles/{name} of body {int(ids[off.argmax()])} is not a unit "
                                    f"quaternion (norm {1 + off.max():.6g})")
    return got


def read_particle_group(h, path, legacy: bool = False) -> Particles:
    """The Particles of /particles (OPTIONAL fields a file lacks, added after it was written or left out by
    written_fields, take their defaults), checked by check_particles."""
    g = h.get("particles")
    if not isinstance(g, h5py.Group):
        raise SnapshotError(f"{path}: no /particles group (not a dembench particle file or snapshot)")
    got = check_particles({f.name: read_dataset(h, f"particles/{f.name}", path, legacy) for f in fields(Particles)
                           if f.name in g or f.name not in OPTIONAL}, path)
    try:
        return Particles(**got)
    except (TypeError, ValueError) as exc:
        raise SnapshotError(f"{path}: /particles is inconsistent ({exc})") from None


def read_attrs(h, path) -> dict:
    """`h`'s attributes, JSON-decoded; SnapshotError (one line, naming `path`) when one is not JSON."""
    try:
        return {k: json.loads(v) for k, v in h.attrs.items()}
    except (TypeError, ValueError):
        raise SnapshotError(f"{path}: its attributes are not dembench's (JSON values)") from None


def particle_bytes(particles: Particles) -> int:
    """Bytes of the Particles' arrays (what its file holds, less the HDF5 overhead)."""
    return sum(np.asarray(getattr(particles, f.name)).nbytes for f in fields(Particles))


def write_particles(path, particles: Particles, attrs: dict):
    """The particles and JSON attributes to `path`, atomically, every dataset with its checksum."""
    with atomic_h5(path, nbytes=particle_bytes(particles)) as h:
        write_particle_group(h, particles)
        for k, v in attrs.items():
            h.attrs[k] = json.dumps(v)


def read_particles(path, legacy: bool = False) -> tuple[Particles, dict]:
    """(particles, attributes) of a particle file (a bed, a snapshot); SnapshotError, one line."""
    with open_h5(path) as h:
        return read_particle_group(h, path, legacy), read_attrs(h, path)

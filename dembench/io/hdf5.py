"""Particle state in HDF5: one dataset per Particles field, attributes for provenance; written atomically.

Every dataset carries a checksum (attribute `sha256`: of its dtype, shape and bytes), verified on read, so
a flipped bit is found when the file is read rather than simulated. Read errors (not HDF5, a dataset
missing, a checksum that does not match) raise SnapshotError with one line naming the file and the
dataset.
"""
from __future__ import annotations

import hashlib
import json
from contextlib import contextmanager
from dataclasses import fields

import h5py
import numpy as np

from ..particles import Particles
from .atomic import atomic_path

OPTIONAL = ("shape_offset", "shape_q", "members")     # Particles fields that older files lack


class SnapshotError(ValueError):
    """An HDF5 file cannot be read as the particle file or snapshot asked for (message: one line)."""


def checksum(data: np.ndarray) -> str:
    a = np.ascontiguousarray(data)
    h = hashlib.sha256(f"{a.dtype.str}{a.shape}".encode())
    h.update(a.tobytes())
    return h.hexdigest()


def write_dataset(h, name: str, data, **options):
    """Dataset `name` (path inside h) holding data, with its checksum; options: h5py's (compression …)."""
    data = np.asarray(data)
    h.create_dataset(name, data=data, **options).attrs["sha256"] = checksum(data)


def read_dataset(h, name: str, path) -> np.ndarray:
    """The dataset's values, checked against its checksum (files written before checksums: unchecked)."""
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


@contextmanager
def atomic_h5(path, before_rename=None):
    """An HDF5 file open for writing that appears at `path` only whole: written to a temporary file beside
    it, synced to disk, then renamed over it (an interrupted write leaves the previous file as it was).
    before_rename(): called between the sync and the rename (the tests' fault injection)."""
    with atomic_path(path, before_rename) as tmp, h5py.File(tmp, "w") as h:
        yield h


def write_particle_group(h, particles: Particles):
    for f in fields(Particles):
        write_dataset(h, f"particles/{f.name}", getattr(particles, f.name))


def read_particle_group(h, path) -> Particles:
    """The Particles of /particles (fields added after a file was written, shape_offset and shape_q, take
    their defaults)."""
    g = h.get("particles")
    if not isinstance(g, h5py.Group):
        raise SnapshotError(f"{path}: no /particles group (not a dembench particle file or snapshot)")
    got = {f.name: read_dataset(h, f"particles/{f.name}", path) for f in fields(Particles)
           if f.name in g or f.name not in OPTIONAL}
    n = len(got["id"])
    for name, a in got.items():
        if a.shape[:1] != (n,):
            raise SnapshotError(f"{path}: /particles/{name} has shape {a.shape}, expected {n} rows")
    try:
        return Particles(**got)
    except (TypeError, ValueError) as exc:
        raise SnapshotError(f"{path}: /particles is inconsistent ({exc})") from None


def read_attrs(h, path) -> dict:
    try:
        return {k: json.loads(v) for k, v in h.attrs.items()}
    except (TypeError, ValueError):
        raise SnapshotError(f"{path}: its attributes are not dembench's (JSON values)") from None


def write_particles(path, particles: Particles, attrs: dict):
    with atomic_h5(path) as h:
        write_particle_group(h, particles)
        for k, v in attrs.items():
            h.attrs[k] = json.dumps(v)


def read_particles(path) -> tuple[Particles, dict]:
    with open_h5(path) as h:
        return read_particle_group(h, path), read_attrs(h, path)

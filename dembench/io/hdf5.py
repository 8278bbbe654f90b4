"""Particle state in HDF5: one dataset per Particles field, attributes for provenance; written atomically."""
from __future__ import annotations

import json
import os
import tempfile
from contextlib import contextmanager
from dataclasses import fields
from pathlib import Path

import h5py
import numpy as np

from ..particles import Particles


@contextmanager
def atomic_h5(path, before_rename=None):
    """An HDF5 file open for writing that appears at `path` only whole: written to a temporary file beside
    it, synced to disk, then renamed over it (an interrupted write leaves the previous file as it was).
    before_rename(): called between the sync and the rename (the tests' fault injection)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        with h5py.File(tmp, "w") as h:
            yield h
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        if before_rename is not None:
            before_rename()
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def write_particles(path, particles: Particles, attrs: dict):
    with atomic_h5(path) as h:
        g = h.create_group("particles")
        for f in fields(Particles):
            g.create_dataset(f.name, data=getattr(particles, f.name))
        for k, v in attrs.items():
            h.attrs[k] = json.dumps(v)


def read_particles(path) -> tuple[Particles, dict]:
    with h5py.File(path, "r") as h:
        g = h["particles"]
        # fields added after a file was written (shape_offset, shape_q) take their defaults
        p = Particles(**{f.name: np.array(g[f.name]) for f in fields(Particles) if f.name in g})
        attrs = {k: json.loads(v) for k, v in h.attrs.items()}
    return p, attrs

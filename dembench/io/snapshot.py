"""Snapshots a run can be looked at and continued from: one HDF5 file per write, atomic (a temporary
file renamed over the target: an interrupted write leaves the previous file intact).

    /particles/<field>   every Particles field (io/hdf5.py's layout, so `dembench render` reads them)
    /particles/contacts  (n,) float64 particle-particle contacts per body (bodies, not clump members)
    /particles/orientation_tensor (n,9) R diag(a, b, c) R^T row by row: ParaView's tensor glyphs draw the
                         ellipsoid (a poly-ellipsoid: its + semi-axes; a clump: the ellipsoid it was fitted in,
                         about its principal frame, which can be turned from the ellipsoid's)
    /state/...           Simulation.state(): step, time, forces, contact history, last contacts (the
                         contact network: i, j, depth, normal, point, fn, ft), the energy check's reference
    attrs                scene (name), step, time, host and version (io/meta.py)
"""
from __future__ import annotations

import json
import os
import time
from dataclasses import fields

import h5py
import numpy as np

from ..particles import Particles
from ..shapes.contacts import bodies_in_contact
from .hdf5 import atomic_h5

# fault injection for the tests: seconds to hold a finished temporary file before renaming it, so a test
# can kill the writer mid-write
_PAUSE_ENV = "DEMBENCH_SNAPSHOT_PAUSE"


def orientation_tensor(p: Particles) -> np.ndarray:
    """(n,3,3) R diag(a, b, c) R^T of each body (R the body frame, a, b, c its + semi-axes)."""
    from ..quaternion import matrices

    R = matrices(p.q)
    return np.einsum("nij,nj,nkj->nik", R, p.axes[:, 0::2], R)


def write_snapshot(path, sim, attrs: dict):
    """The run's particles and state to `path`, atomically (a collective under MPI: rank 0 writes the
    state gathered in id order)."""
    p, state = sim.snapshot()
    if p is None:                       # not rank 0
        return
    pause = float(os.environ.get(_PAUSE_ENV) or 0.0)
    with atomic_h5(path, before_rename=(lambda: time.sleep(pause)) if pause else None) as h:
        g = h.create_group("particles")
        for f in fields(Particles):
            g.create_dataset(f.name, data=getattr(p, f.name))
        g.create_dataset("contacts", data=bodies_in_contact(state["contacts/i"], state["contacts/j"], p.n))
        g.create_dataset("orientation_tensor", data=orientation_tensor(p).reshape(p.n, 9))
        for key, value in state.items():
            h.create_dataset(f"state/{key}", data=value)
        for k, v in attrs.items():
            h.attrs[k] = json.dumps(v)


def read_snapshot(path) -> tuple[Particles, dict, dict]:
    """(particles, state for Simulation.restore, attrs) of a snapshot."""
    with h5py.File(path, "r") as h:
        g = h["particles"]
        p = Particles(**{f.name: np.array(g[f.name]) for f in fields(Particles) if f.name in g})
        if "state" not in h:
            raise ValueError(f"{path}: a particle file without a run state (not written by `dembench run "
                             "--output`): it can be drawn, not restarted")
        state = {}
        h["state"].visititems(lambda name, obj: state.__setitem__(name, obj[()]) if isinstance(obj, h5py.Dataset)
                              else None)
        attrs = {k: json.loads(v) for k, v in h.attrs.items()}
    return p, state, attrs

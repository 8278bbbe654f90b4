"""Snapshots a run can be looked at and continued from: one HDF5 file per write, atomic (a temporary
file renamed over the target: an interrupted write leaves the previous file intact), every dataset with
its checksum (io/hdf5.py).

    /particles/<field>   every Particles field (io/hdf5.py's layout, so `dembench render` reads them)
    /particles/contacts  (n,) float64 particle-particle contacts per body (bodies, not clump members)
    /particles/orientation_tensor (n,9) R diag(a, b, c) R^T row by row: ParaView's tensor glyphs draw the
                         ellipsoid (a poly-ellipsoid: its + semi-axes; a clump: the ellipsoid it was fitted in,
                         about its principal frame, which can be turned from the ellipsoid's)
    /state/...           Simulation.state(): step, time, forces, contact history, last contacts (the
                         contact network: i, j, depth, normal, point, fn, ft), the energy check's reference
    attrs                scene (name), step, time, host and version (io/meta.py), and `physics`: the
                         scene's material and walls (scene_physics), which a restart must match

A restart is checked against the scene it continues (check_continues): the same bodies (ids, kinds,
semi-axes, clump members, masses), material and walls, and state arrays of the shapes those imply.
"""
from __future__ import annotations

import json
import os
import time
from dataclasses import asdict

import h5py
import numpy as np

from ..particles import Particles
from ..shapes.registry import NAMES as KIND_NAMES
from ..shapes.contacts import bodies_in_contact
from .hdf5 import (SnapshotError, atomic_h5, particle_bytes, open_h5, read_attrs, read_dataset, read_particle_group,
                   write_dataset, write_particle_group)

# fault injection for the tests: seconds to hold a finished temporary file before renaming it, so a test
# can kill the writer mid-write
_PAUSE_ENV = "DEMBENCH_SNAPSHOT_PAUSE"
STATE_REQUIRED = ("step", "time", "ids", "f", "t", "energy_start", "energy_scale", "elastic", "max_overlap",
                  "history/count", "history/partner", "history/spring", "history/radius", "history/wall_spring",
                  "history/wall_radius", "history/wall_step")


def orientation_tensor(p: Particles) -> np.ndarray:
    """(n,3,3) R diag(a, b, c) R^T of each body (R the body frame, a, b, c its + semi-axes)."""
    from ..quaternion import matrices

    R = matrices(p.q)
    return np.einsum("nij,nj,nkj->nik", R, p.axes[:, 0::2], R)


def scene_physics(scene) -> dict:
    """What of a scene a snapshot's state depends on besides its bodies: the material and the walls."""
    box = scene.box
    walls = {"faces": list(box.walls), "lo": list(box.lo), "hi": list(box.hi)} if box is not None and box.walls \
        else {"faces": []}
    return {"material": asdict(scene.material), "walls": walls}


def write_snapshot(path, sim, attrs: dict):
    """The run's particles and state to `path`, atomically (a collective under MPI: rank 0 writes the
    state gathered in id order)."""
    p, state = sim.snapshot()
    if p is None:                       # not rank 0
        return
    pause = float(os.environ.get(_PAUSE_ENV) or 0.0)
    attrs = dict(attrs, physics=scene_physics(sim.scene))
    nbytes = particle_bytes(p) + sum(np.asarray(v).nbytes for v in state.values()) + 100 * p.n
    with atomic_h5(path, before_rename=(lambda: time.sleep(pause)) if pause else None, nbytes=nbytes) as h:
        write_particle_group(h, p)
        write_dataset(h, "particles/contacts", bodies_in_contact(state["contacts/i"], state["contacts/j"], p.n))
        write_dataset(h, "particles/orientation_tensor", orientation_tensor(p).reshape(p.n, 9))
        for key, value in state.items():
            write_dataset(h, f"state/{key}", value)
        for k, v in attrs.items():
            h.attrs[k] = json.dumps(v)


def read_snapshot(path, legacy: bool = False) -> tuple[Particles, dict, dict]:
    """(particles, state for Simulation.restore, attrs) of a snapshot; SnapshotError (one line) when the
    file is not one, misses a dataset, a checksum or its physics (unless `legacy`), fails a checksum, or
    holds a state no run could have left (check_state)."""
    with open_h5(path) as h:
        p = read_particle_group(h, path, legacy)
        if "state" not in h:
            raise SnapshotError(f"{path}: a particle file without a run state (not written by `dembench run "
                                "--output`): it can be drawn, not restarted")
        names = []
        h["state"].visititems(lambda name, obj: names.append(name) if isinstance(obj, h5py.Dataset) else None)
        for name in STATE_REQUIRED:
            if name not in names:
                raise SnapshotError(f"{path}: no dataset /state/{name}: not a complete snapshot")
        state = {name: read_dataset(h, f"state/{name}", path, legacy) for name in names}
        attrs = read_attrs(h, path)
    check_state(path, p, state, attrs, legacy)
    for key, like in (("offset", "radius"), ("wall_offset", "wall_radius")):   # none before the tracked law
        state.setdefault(f"history/{key}", np.zeros(state[f"history/{like}"].shape))
    return p, state, attrs


def check_state(path, p: Particles, state: dict, attrs: dict, legacy: bool = False):
    """Refuse (SnapshotError, one line) a snapshot state no run leaves: its physics attribute missing (unless
    `legacy`: the material and walls could not be checked), a time or step that is not a finite count, a
    non-finite value in a float dataset, a history count past its slots or negative."""
    from ..validate import MAX_STEPS, RANGES

    if "physics" not in attrs and not legacy:
        raise SnapshotError(f"{path}: no physics attribute (the material and walls it ran under): written by "
                            "an older dembench or another program; pass --legacy to restart it unchecked")
    t_hi = RANGES["time"][1]
    for key, ok in (("time", lambda v: isinstance(v, (int, float)) and not isinstance(v, bool)
                     and 0 <= v <= t_hi),
                    ("step", lambda v: isinstance(v, int) and not isinstance(v, bool) and 0 <= v <= MAX_STEPS)):
        if key in attrs and not ok(attrs[key]):
            raise SnapshotError(f"{path}: attribute {key} = {attrs[key]!r}: must be a "
                                f"{'time in [0, 1e9] s' if key == 'time' else f'step count in [0, {MAX_STEPS:.0e}]'}")
    for key, hi in (("time", t_hi), ("step", MAX_STEPS)):
        v = state.get(key)
        if v is not None and (v.shape != () or not np.isfinite(v) or not 0 <= float(v) <= hi):
            raise SnapshotError(f"{path}: /state/{key} = {v.tolist()!r}: must be one number in [0, {hi:g}]")
    for name, a in state.items():
        if a.dtype.kind == "f" and not np.isfinite(a).all():
            raise SnapshotError(f"{path}: /state/{name} holds a value that is not finite")
        if a.dtype.kind == "f" and a.dtype != np.float64:
            raise SnapshotError(f"{path}: /state/{name} is {a.dtype}, must be float64")
    count, partner = state.get("history/count"), state.get("history/partner")
    if count is not None and partner is not None and len(count) and partner.ndim == 2:
        if count.min() < 0 or count.max() > partner.shape[1]:
            raise SnapshotError(f"{path}: /state/history/count reaches {int(count.max())} where a body holds "
                                f"{partner.shape[1]} contacts at most (and it cannot be negative)")


def check_continues(path, particles: Particles, state: dict, attrs: dict, scene, built: Particles, members: int):
    """Refuse (SnapshotError, one line naming what differs) a snapshot that is not of this scene: built are
    the scene's bodies as it makes them, members the contact slots per body (a clump's spheres, else 1)."""
    def differ(what, snap, here):
        raise SnapshotError(f"--restart {path}: {what} differs: the snapshot has {snap}, the scene {scene.name!r} "
                            f"{here}; restart a run from a snapshot of the same scene")

    n = particles.n
    if n != built.n:
        differ("the body count", n, built.n)
    mine, theirs = particles.sorted_by_id(), built.sorted_by_id()
    if not np.array_equal(mine.id, theirs.id):
        differ("the body ids", f"ids {mine.id[:3].tolist()}...", f"ids {theirs.id[:3].tolist()}...")
    for field, what in (("kind", "a body's kind"), ("members", "a clump's member count")):
        bad = np.nonzero(getattr(mine, field) != getattr(theirs, field))[0]
        if len(bad):
            k = bad[0]
            name = (lambda v: KIND_NAMES.get(int(v), v)) if field == "kind" else int
            differ(f"{what} (body {mine.id[k]})", name(getattr(mine, field)[k]), name(getattr(theirs, field)[k]))
    for field, what in (("axes", "the semi-axes"), ("form", "the form exponents (a superquadric's blockiness)"),
                        ("mass", "the mass (material.density or the axes)")):
        a, b = getattr(mine, field), getattr(theirs, field)
        bad = np.nonzero(~np.isclose(a, b, rtol=1e-9, atol=0.0).reshape(n, -1).all(axis=1))[0]
        if len(bad):
            k = bad[0]
            differ(f"{what} of body {mine.id[k]}", np.round(a[k], 12).tolist(), np.round(b[k], 12).tolist())
    physics = attrs.get("physics")          # absent only from a legacy file (check_state)
    if physics is not None:
        here = json.loads(json.dumps(scene_physics(scene)))
        for key in ("material", "walls"):
            if physics.get(key) != here[key]:
                differ(f"the {key}", physics.get(key), here[key])
    walls = len(scene.box.walls) if scene.box is not None else 0
    slots = max(walls * members, 1)            # wall springs per body (physics/history.py)
    shapes = {"ids": (n,), "f": (n, 3), "t": (n, 3), "history/count": (n,), "history/wall_spring": (n, slots, 3),
              "history/wall_radius": (n, slots), "history/wall_offset": (n, slots), "history/wall_step": (n, slots)}
    for name, shape in shapes.items():
        if state[name].shape != shape:
            differ(f"/state/{name}'s shape", state[name].shape, f"needs {shape} ({n} bodies, {walls} walls)")
    held = state["history/partner"].shape
    for name in ("history/partner", "history/spring", "history/radius", "history/offset"):
        if len(held) != 2 or state[name].shape[:2] != held or held[0] != n:
            differ(f"/state/{name}'s shape", state[name].shape, f"needs {n} rows of {held[1:2]} slots")
    for name, bound in (("contacts", n), ("wall_contacts", walls)):
        i, j = state.get(f"{name}/i"), state.get(f"{name}/j")
        if i is None or j is None or len(i) != len(j):
            raise SnapshotError(f"--restart {path}: /state/{name} is incomplete")
        if len(i) and (i.min() < 0 or i.max() >= n or j.min() < 0 or j.max() >= bound):
            differ(f"/state/{name}", f"rows up to {int(j.max())}", f"has {bound} {'bodies' if name == 'contacts' else 'walls'}")

"""A run of a scene file as `dembench run` makes it: the scene (with its overrides), the snapshot it
continues from, the simulation (serial, or parallel on a communicator of several ranks) and its outputs.
Every rank calls every function (each reads the files itself, so a bad one fails on all alike)."""
from __future__ import annotations

import os
from dataclasses import replace
from pathlib import Path

import numpy as np

from .config import Scene, scene_from_toml
from .scene import build_particles


def load_scene(path, search: str | None = None) -> Scene:
    """The scene of TOML file `path`, its search replaced by `search` when given (SceneError if bad)."""
    sc = scene_from_toml(path)
    return replace(sc, search=search) if search else sc


def read_restart(path, scene: Scene, legacy: bool = False):
    """(particles, state) of the snapshot at `path`, checked to continue `scene` (SnapshotError naming what
    differs otherwise); `legacy`: a file without checksums or physics attribute read unchecked."""
    from .io.snapshot import check_continues, read_snapshot
    from .particles import CLUMP

    particles, state, attrs = read_snapshot(path, legacy)
    built = build_particles(scene)
    members = int(built.members.max()) if np.any(built.kind == CLUMP) else 1
    check_continues(path, particles, state, attrs, scene, built, members)
    return particles, state


def steps_to_run(scene: Scene, state: dict | None, steps: int | None) -> int:
    """`steps` if given, else what is left of the scene's steps after the snapshot's (>= 0)."""
    if steps is None:
        steps = scene.steps - int(state["step"]) if state is not None else scene.steps
    return max(int(steps), 0)


def simulation(scene: Scene, comm=None, restart=None):
    """The run's Simulation (a ParallelSimulation on a communicator of several ranks): fresh, or from
    restart = (particles, state) of read_restart."""
    from .simulation import Simulation

    parallel = comm is not None and comm.Get_size() > 1
    if parallel:
        from .parallel.simulation import ParallelSimulation
    if restart is None:
        return ParallelSimulation.from_scene(scene, comm) if parallel else Simulation(scene, build_particles(scene))
    particles, state = restart
    if parallel:
        return ParallelSimulation(scene, particles if comm.Get_rank() == 0 else None, comm).restore(state)
    return Simulation(scene, particles).restore(state)


def write_state(sim, path, name: str, series: bool = False):
    """The snapshot a run restarts from (io/snapshot.py; under MPI a collective, rank 0 writes), atomically;
    with `series`, also a hard link <stem>-<step>.h5 to it and <stem>.xmf indexing them all (ParaView)."""
    from .io.meta import metadata
    from .io.snapshot import write_snapshot
    from .io.xdmf import write_xdmf

    attrs = {"scene": name, "step": sim.step_count, "time": sim.time, **metadata()}
    write_snapshot(path, sim, attrs)
    if series and (sim.comm is None or sim.comm.Get_rank() == 0):
        latest = Path(path)
        member = latest.with_name(f"{latest.stem}-{sim.step_count:09d}{latest.suffix}")
        if member.exists():
            member.unlink()
        os.link(latest, member)
        write_xdmf(latest.with_suffix(".xmf"), sorted(latest.parent.glob(f"{latest.stem}-*{latest.suffix}")))

"""A run of a scene file as `dembench run` makes it: the scene (with its overrides), the snapshot it
continues from, the simulation (serial, or parallel on a communicator of several ranks), the stepping with
its writes, and the summary. Every rank calls every function (each reads the files itself, so a bad one
fails on all alike).

    sc = load_scene("drop.toml", output="out/drop.h5", every=5000)
    sim = simulation(sc)
    written = run(sim, steps_to_run(sc, None, None), output="out/drop.h5", every=5000)
    print("\n".join(summary_lines(sim, sc)))"""
from __future__ import annotations

import os
from dataclasses import replace
from pathlib import Path

import numpy as np

from .config import Scene, scene_from_toml
from .scene import build_particles


def load_scene(path, search: str | None = None, output=None, every: int | None = None,
               restart=None) -> Scene:
    """The scene of TOML file `path`, its search replaced by `search` when given (SceneError if bad); with
    `output`, the snapshot's path (and with `every` its series and XDMF index) checked first: no input
    replaced, writable (InputError). `output` may be `restart`: a run continues its own snapshot (read whole
    before the first write; every write atomic, so the previous one stays until the next is complete)."""
    sc = scene_from_toml(path)
    if output:
        from .io.outputs import guard, guard_series, require_writable

        inputs = {"the scene": path}
        guard({"--output": output, "its XDMF index": Path(output).with_suffix(".xmf") if every else None}, inputs)
        if every:
            guard_series(output, {**inputs, "--restart": restart})
        require_writable(output, "--output")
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


def bodies(sim) -> int:
    """The run's bodies, all ranks' (a collective under MPI)."""
    return sim.comm.allreduce(sim.n_owned) if sim.comm else sim.particles.n


def label(sim, sc: Scene) -> str:
    """The progress bar's label: the scene, its bodies, its search and ranks (a collective under MPI)."""
    comm = sim.comm
    return f"{sc.name} ({bodies(sim)} particles, {sc.search}" + (f", {comm.Get_size()} ranks)" if comm else ")")


def run(sim, total: int, output=None, every: int | None = None, progress=None, progress_every: int = 0) -> int:
    """Step `sim` `total` steps, writing the snapshot `output` every `every` steps and at the end (with
    `every`, as a series: write_state); `progress(done)` is called every `progress_every` steps (0: once at
    the end). Returns the number of writes."""
    between = every or max(total, 1)
    written, done = 0, 0
    while done < total:
        chunk = min(between - done % between, total - done)
        sim.run(chunk, progress=None if progress is None else (lambda k, d=done: progress(d + k)),
                progress_every=progress_every or max(total, 1))
        done += chunk
        if output and (done % between == 0 or done == total):
            write_state(sim, output, sim.scene.name, series=every is not None)
            written += 1
    if output and total == 0:
        write_state(sim, output, sim.scene.name)
        written += 1
    return written


def summary_lines(sim, sc: Scene, output=None, written: int = 0) -> list[str]:
    """What `dembench run` prints at the end: the scene, speed, phase times (the slowest rank's under MPI),
    contacts, energy, resolution and outputs. Collective under MPI (the summary reduces over ranks)."""
    from .simulation import COMM_PHASES

    comm = sim.comm
    n = bodies(sim)
    s = sim.summary()
    steps_per_s = 1.0 / s["t_step"] if s["t_step"] > 0 else float("inf")
    ranks = f", {comm.Get_size()} ranks (the slowest rank's times)" if comm else ""
    per_step = lambda names: ", ".join(f"{k} {s['t_' + k] * 1e6:.1f} us" for k in names) + " per step"  # noqa: E731
    lines = [f"scene        {sc.name}: {n} particles, {s['steps']} steps of {sc.dt:.3g} s "
             f"(critical {sim.critical.dt:.3g} s), search {sc.search}{ranks}",
             f"speed        {steps_per_s:.1f} steps/s, {s['t_step'] / max(n, 1) * 1e6:.3f} us per particle-step",
             "phase times  " + per_step(("neighbor", "resolution", "force", "integrate"))]
    if comm:
        lines.append("communication " + per_step(COMM_PHASES))
    lines += [f"contacts     {s['contacts']:.1f} particle-particle and {s['wall_contacts']:.1f} wall per step "
              f"(candidate pairs {s['pairs']:.1f})",
              f"energy       kinetic {s['kinetic']:.4g} J; max overlap {s['max_overlap']:.3g} of the smaller radius",
              f"resolution   {s['fallbacks']} pairs resolved by the fallback method, {s['dropped']} unresolved "
              "(dropped)" + (": contacts were missed" if s["dropped"] else "")]
    if output:
        lines.append(f"output       {written} writes of the state to {output}")
    return lines

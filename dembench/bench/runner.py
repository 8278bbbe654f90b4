"""The sweep runner: a spec's points -> timed runs on settled beds, each point in a process of its own ->
result rows, appended atomically as each repeat finishes.

A point (shape, cg, search, resolver, ranks) runs in a fresh Python process (`python -m
dembench.bench.point`), so one point's JIT state, memory and caches never leak into another's; the
child loads (or deposits) the settled bed, warms up (JIT compilation and `warmup` steps never timed), then
times `steps` steps per repeat and prints one JSON row per repeat; the parent appends each row to the
CSV as it arrives (under the CSV's lock: two sweeps may share one file). A rerun skips the repeats
already measured and retries those stored as failed; `force` remeasures everything, each new row
replacing its old one only when it is written. A point that fails (a bed that will not settle, an
unstable run, a crash, or its wall-clock limit `spec.timeout` passed: its whole process group is killed)
is stored as failed with the reason and the sweep goes on. Interrupted (SIGINT), or killed, the parent
takes its child with it (the child is killed with its parent: PR_SET_PDEATHSIG, and every rank of an
MPI point watches the sweep's process) and leaves the CSV with whole rows only.
"""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time

import pandas as pd

from ..shapes.registry import SHAPES
from ..config import scene_from_dict
from ..io.meta import machine, metadata
from ..io.store import append_rows, ok_rows, read_rows, update_rows
from ..parallel import job_free_environment, launcher
from ..simulation import Simulation
from .scaling import with_scaling
from .spec import Point, Spec

COLUMNS = ["experiment", "shape", "search", "resolver", "n", "ranks", "cg", "seed", "protocol", "replicated", "repeat",
           "steps", "t_neighbor",
           "t_resolution", "t_force", "t_integrate", "t_comm", "t_step", "nsf", "pairs", "contacts",
           "version", "git", "host", "cpu", "timestamp", "sitting", "cpu_caches", "mem_bw_gbs",
           # beyond the contract: outcome, CPU time per step and phase, wall contacts, the bed and time step,
           # search builds, the machine
           "status", "reason", "cpu_step", "cpu_neighbor", "cpu_resolution", "cpu_force", "cpu_integrate",
           "wall_contacts", "dt", "bed_coordination", "bed_packing_fraction", "search_builds", "warmup",
           "cores", "load_avg", "python", "numpy", "numba",
           # MPI points: the phase times above are the max over ranks; these the mean, and the flag
           "t_step_mean", "t_comm_mean", "oversubscribed",
           # peak resident memory of the point's process (MB; MPI: the largest rank's and the mean)
           "peak_mb", "peak_mb_mean",
           # scaling (bench/scaling.py): strong (n fixed) or weak (cg fixed), halo rows per rank (mean),
           # against the same point on one rank
           "scaling", "halo_mean", "speedup", "efficiency", "overhead_pct",
           # t_comm's parts (max over ranks): halo refresh and exchange, migration, displacement reduction
           "t_halo", "t_migration", "t_reduction",
           # pairs over the timed steps that the resolver's other method resolved, and that none resolved
           # (left out of the contacts; shapes/resolve.py)
           "fallbacks", "dropped",
           # a per-rank row (a spec with per_rank): the rank whose times these are, and its halo rows
           "rank", "halo",
           # the bed as loaded, measured (beds.settled_state): at rest, its kinetic energy over protocol 1's
           # bound, the floor's normal force over its weight
           "settled", "settled_ke", "settled_support"]
KEY = ["experiment", "shape", "search", "resolver", "n", "ranks", "cg", "seed", "protocol", "replicated", "repeat",
       "steps"]
LEGACY_SEED = 1        # the bed seed of rows stored before rows recorded theirs (every committed spec's)
LEGACY_PROTOCOL = 1    # and the bed protocol (beds.BED_PROTOCOL: the only one there was)
LEGACY_REPLICATED = False   # and whether the bed was replicated per rank (none was)


AUTO_PARTICLE_STEPS = {s.name: s.sweep_steps for s in SHAPES}   # --steps auto (Shape.sweep_steps)


def auto_steps(shape: str, n: int) -> int:
    """Timed steps for a bed of n particles when none are given: >= 20 and >= AUTO_PARTICLE_STEPS[shape]
    particle-steps, so small beds are timed long enough for a steady median."""
    return max(20, -(-AUTO_PARTICLE_STEPS[shape] // max(n, 1)))


def measure(scene: dict, particles, search: str, resolver: str, steps: int, warmup: int, comm=None,
            grid=None, blocks=None, per_rank: bool = False) -> dict:
    """Time `steps` steps of the bed scene with this search and resolver, after `warmup` untimed steps.
    With a communicator of several ranks (rank 0 passes the particles, the others None): the parallel run on
    the block grid `grid` (px, py, pz; None: MPI's), its blocks refitted to the bodies, or with `blocks`
    ((lo, hi), m) splitting that fixed box for the whole run (a replicated bed: one copy per block); the
    system's summary (ParallelSimulation.summary: times the slowest rank's, counts summed); per_rank: with it,
    under "ranks" on rank 0, every rank's own summary (ParallelSimulation.rank_summaries)."""
    sc = scene_from_dict({**scene, "search": search, "resolver": resolver})
    if comm is None:
        sim = Simulation(sc, particles.copy())
    else:
        from ..parallel.simulation import ParallelSimulation

        sim = ParallelSimulation(sc, particles.copy() if particles is not None else None, comm, dims=grid,
                                 blocks=blocks)
    sim.run(warmup)
    sim.reset_timers()
    if comm is not None:
        comm.Barrier()
    sim.run(steps)
    s = sim.summary()                     # under MPI the system's: times the slowest rank's, counts summed
    peak = _peak_mb()
    if comm is None:
        return dict(s, peak_mb=peak, peak_mb_mean=peak, halo_mean=0.0)
    from mpi4py import MPI

    if per_rank:
        ranks = sim.rank_summaries()
        peaks = comm.gather(peak, root=0)
        s["ranks"] = [dict(r, peak_mb=m) for r, m in zip(ranks, peaks)] if ranks is not None else None
    return dict(s, peak_mb=comm.allreduce(peak, op=MPI.MAX), peak_mb_mean=comm.allreduce(peak) / comm.Get_size())


def _peak_mb() -> float:
    """This process's peak resident set so far (MB; Linux /proc, else ru_maxrss)."""
    try:
        for line in open("/proc/self/status"):
            if line.startswith("VmHWM"):
                return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def point_rows(spec: Spec, point: Point, repeats, log=None):
    """Measure `repeats` (repeat indices) of one point in this process; yields one row per repeat."""
    from .beds import replicated_bed, settled_bed

    from ..parallel import world

    comm = world()
    rank = comm.Get_rank() if comm else 0
    scene = particles = info = None
    if rank == 0:                 # the bed is read (or deposited) once; the particles are scattered later
        scene, particles, info = (replicated_bed(point.shape, point.cg, point.ranks, point.seed, log, point.protocol)
                                  if point.replicated else
                                  settled_bed(point.shape, point.n, point.seed, log=log, protocol=point.protocol))
        if point.replicated and point.ranks > 1:      # the copies' statistics, seams and all
            from .shipped_beds import loaded_statistics

            info = dict(info, **loaded_statistics(scene, particles))
        from .beds import check_settled

        info = dict(info, **check_settled(scene, particles, point.shape, point.n, point.seed, point.protocol))
    if comm:
        scene, info = comm.bcast((scene, info), root=0)
    steps = spec.steps or auto_steps(point.shape, point.cg)
    for repeat in repeats:
        start = machine()
        s = measure(scene, particles, point.search, point.resolver, steps, spec.warmup, comm, info.get("grid"),
                    info.get("blocks"), per_rank=spec.per_rank and comm is not None)
        if rank != 0:
            continue
        for part in s.get("ranks") or [s]:
            yield _row(spec, point, repeat, dict(s, **part) if part is not s else s, scene, info, start)


def _row(spec: Spec, point: Point, repeat: int, s: dict, scene: dict, info: dict, start: dict) -> dict:
    """A result row from a measured summary `s` (the system's, or one rank's with `rank` and `halo`)."""
    denom = s["t_neighbor"] + s["t_resolution"]
    return dict(_key(spec, point, repeat), t_neighbor=s["t_neighbor"], t_resolution=s["t_resolution"],
                t_force=s["t_force"], t_integrate=s["t_integrate"], t_comm=s["t_comm"],
                t_step=s["t_step"],
                nsf=s["t_neighbor"] / denom if denom > 0 else float("nan"), pairs=s["pairs"],
                contacts=s["contacts"], **metadata(), status="ok", reason="", cpu_step=s["cpu_step"],
                cpu_neighbor=s["cpu_neighbor"], cpu_resolution=s["cpu_resolution"], cpu_force=s["cpu_force"],
                cpu_integrate=s["cpu_integrate"], wall_contacts=s["wall_contacts"], dt=scene["dt"],
                bed_coordination=info["coordination"], bed_packing_fraction=info["packing_fraction"],
                search_builds=s["search_builds"], warmup=spec.warmup, **start,
                t_step_mean=s["t_step_mean"], t_comm_mean=s["t_comm_mean"],
                oversubscribed=point.ranks > (start["cores"] or 1), peak_mb=s["peak_mb"],
                peak_mb_mean=s["peak_mb_mean"], scaling=_scaling(spec), halo_mean=s["halo_mean"],
                t_halo=s["t_halo"], t_migration=s["t_migration"], t_reduction=s["t_reduction"],
                fallbacks=s["fallbacks"], dropped=s["dropped"], rank=s.get("rank"), halo=s.get("halo"),
                settled=info.get("settled"), settled_ke=info.get("settled_ke"),
                settled_support=info.get("settled_support"))


def _scaling(spec: Spec) -> str:
    return "strong" if spec.ns else "weak"


def _key(spec: Spec, point: Point, repeat: int) -> dict:
    return dict(experiment=spec.name, shape=point.shape, search=point.search, resolver=point.resolver,
                n=point.n, ranks=point.ranks, cg=point.cg, seed=point.seed, protocol=point.protocol,
                replicated=point.replicated, repeat=repeat,
                steps=spec.steps or auto_steps(point.shape, point.cg))


def _label(point: Point) -> str:
    ranks = f" ranks={point.ranks}" if point.ranks > 1 else ""
    seed = f" seed={point.seed}" if point.seed != LEGACY_SEED else ""
    protocol = f" protocol={point.protocol}" if point.protocol != LEGACY_PROTOCOL else ""
    copies = " replicated" if point.replicated else ""
    return f"{point.shape} cg={point.cg}{ranks}{copies} {point.search} {point.resolver}{seed}{protocol}"


def _child_command(spec: Spec, point: Point, repeats) -> list[str]:
    """The point's process: this Python, under the MPI launcher for more than one rank (parallel.launcher:
    $DEMBENCH_MPIEXEC, else the venv's mpiexec bound to cores unless the ranks outnumber them)."""
    payload = {"spec": {k: (list(v) if isinstance(v, tuple) else v) for k, v in spec.__dict__.items()},
               "point": point.__dict__, "repeats": list(repeats)}
    cmd = [sys.executable, "-m", "dembench.bench.point", json.dumps(payload)]
    return launcher(point.ranks) + cmd if point.ranks > 1 else cmd


PARENT_ENV = "DEMBENCH_SWEEP_PID"     # the sweep's pid, which a point's processes watch (bench/point.py)


def _die_with_parent():
    """In the child, before exec: the kernel sends SIGKILL when the parent dies (Linux prctl)."""
    try:
        import ctypes

        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGKILL)   # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


def _kill_group(child):
    """SIGKILL the point's whole process group (mpiexec and every rank), then reap the child."""
    try:
        os.killpg(child.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass
    child.wait()


def _failed(spec, point, repeats, reason):
    return [dict(_key(spec, point, r), status="failed", reason=reason, t_comm=0.0, scaling=_scaling(spec),
                 **metadata(), **machine()) for r in repeats]


POINT_START_SECONDS = 4.0     # a point's process: start, imports, cached kernels, bed read (3-5 s measured here)


def estimate_seconds(spec: Spec, reference: pd.DataFrame | None) -> tuple[float, int]:
    """(wall seconds, points left out): what the sweep should take, per point its start (one per repeat when
    the spec interleaves) plus repeats x (warm-up + timed steps) x a step's time taken from `reference` rows (a committed study: the median t_step
    of the same shape, search, resolver and ranks at the nearest CG, scaled by n), over the points that
    have such a row; the others are counted, not guessed."""
    points = spec.points()
    if reference is None or not len(reference):
        return 0.0, len(points)
    ok = ok_rows(reference)
    total, unknown = 0.0, 0
    starts = spec.repeats if spec.interleave else 1
    for point in points:
        same = ok[(ok["shape"] == point.shape) & (ok["search"] == point.search) & (ok["resolver"] == point.resolver)
                  & (ok["ranks"] == point.ranks)]
        if not len(same):
            unknown += 1
            continue
        cg = same["cg"].iloc[(same["cg"] - point.cg).abs().argsort().iloc[0]]
        near = same[same["cg"] == cg]
        t_step = float(near["t_step"].median()) * point.n / float(near["n"].median())
        steps = spec.steps or auto_steps(point.shape, point.cg)
        total += starts * POINT_START_SECONDS + spec.repeats * (spec.warmup + steps) * t_step
    return total, unknown


def sweep(spec: Spec | dict, force: bool = False, log=None, progress=None, note=None) -> pd.DataFrame:
    """Run every repeat of every point of `spec` (a Spec, or a spec dict: spec_from_dict) not already in
    spec.out (all of them with force); returns this run's rows. log(line): a point begun, skipped, done or
    failed, and what its process says (a deposition); note(line): each repeat's time; progress(done, total,
    label) after each point."""
    if isinstance(spec, dict):
        from .spec import spec_from_dict

        spec = spec_from_dict(spec)
    if not isinstance(spec, Spec):
        from ..validate import InputError

        raise InputError(f"spec = {type(spec).__name__}: must be a Spec (spec_from_dict, spec_from_toml) or a "
                         "spec dict")
    have = set()
    done = read_rows(spec.out)
    if len(done) and not {"seed", "protocol", "replicated"} <= set(done.columns):   # rows older than the bed's key
        update_rows(spec.out, with_legacy_key)
        done = read_rows(spec.out)
    if len(done) and not force:
        done = ok_rows(done)      # failed repeats are tried again
        have = set(map(tuple, done[KEY].astype(str).values.tolist()))
    points = spec.points()
    # one pass of every point with all its repeats, or (interleave) one pass per repeat
    passes = [list(range(spec.repeats))] if not spec.interleave else [[r] for r in range(spec.repeats)]
    rows = []
    for p, repeats in enumerate(passes):
        for k, point in enumerate(points, 1):
            todo = [r for r in repeats if tuple(str(v) for v in _key(spec, point, r).values()) not in have]
            label = _label(point) + (f" (repeat {repeats[0]})" if spec.interleave else "")
            if not todo:
                if log:
                    log(f"{label}: already measured, skipped")
            else:
                _run_point(spec, point, todo, log, note)
                _fill_scaling(spec.out)
                rows += _refreshed(spec.out, spec, point, todo)
            if progress:
                progress(p * len(points) + k, len(points) * len(passes), label)
    return pd.DataFrame(rows, columns=COLUMNS)


def with_legacy_key(rows: pd.DataFrame) -> pd.DataFrame:
    """Rows stored before rows recorded their bed's seed, protocol and replication, with the ones they were
    measured on."""
    if not len(rows):
        return rows
    fill = {c: v for c, v in (("seed", LEGACY_SEED), ("protocol", LEGACY_PROTOCOL), ("replicated", LEGACY_REPLICATED))
            if c not in rows.columns}
    return rows.assign(**fill)


def _fill_scaling(path):
    """Speedup, efficiency and overhead of every row of the CSV, now that another point is in it."""
    update_rows(path, lambda stored: with_scaling(stored) if len(stored) else stored)


def _refreshed(path, spec: Spec, point: Point, repeats) -> list[dict]:
    """The point's rows as stored (with the scaling columns filled in)."""
    stored = read_rows(path)
    keys = {tuple(str(v) for v in _key(spec, point, r).values()) for r in repeats}
    mine = [k in keys for k in map(tuple, stored[KEY].astype(str).values.tolist())]
    return stored[mine].to_dict("records")


def run_child(command: list[str], timeout: float, on_row, log=None) -> str | None:
    """Run a point's process (`command`), calling on_row(row) for each `ROW <json>` line it prints and
    log(line) for the others; after `timeout` seconds its process group is killed. Returns None when it
    exited 0, else why not, in one line (its FAIL line, the timeout, its last line, or its exit status)."""
    tail = []
    env = dict(job_free_environment(), **{PARENT_ENV: str(os.getpid())})
    child = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                             text=True, env=env, start_new_session=True,   # one stream: no pipe fills unread
                             preexec_fn=_die_with_parent)
    expired = threading.Event()

    def expire():
        expired.set()
        _kill_group(child)

    timer = threading.Timer(timeout, expire)
    timer.daemon = True
    timer.start()
    try:
        for line in child.stdout:
            if line.startswith("FAIL: "):
                tail.append(line.strip())
            elif line.startswith("ROW "):
                on_row(json.loads(line[4:]))
            elif line.strip():
                tail = tail[-20:] + [line.strip()]
                if log:
                    log(line.rstrip())
        child.wait()
    except BaseException:
        _kill_group(child)
        raise
    finally:
        timer.cancel()
    if child.returncode == 0 and not expired.is_set():
        return None
    reason = next((t[6:] for t in reversed(tail) if t.startswith("FAIL: ")), None)
    if expired.is_set():
        reason = f"timed out: killed after the point's wall-clock limit of {timeout:g} s (spec timeout)"
    return reason or (tail[-1] if tail else f"exit status {child.returncode}")


def _run_point(spec: Spec, point: Point, todo, log, note=None):
    """Run the point's child process, appending each row it prints; repeats it did not finish are stored
    as failed. After spec.timeout seconds the child's process group is killed."""
    t0 = time.perf_counter()
    got = []

    def on_row(row):
        append_rows(spec.out, [row], COLUMNS, key=KEY + ["rank"] if spec.per_rank else KEY)   # a rerun replaces it
        got.append(row)
        if note:
            note(f"{_label(point)} repeat {row['repeat']}: {row['t_step'] * 1e6:.1f} us/step, "
                 f"NSF {row['nsf']:.3f}")

    reason = run_child(_child_command(spec, point, todo), spec.timeout, on_row, log)
    missing = [r for r in todo if r not in {g["repeat"] for g in got}]
    if missing:
        reason = reason or "exit status 0 without a row for every repeat"
        failed = _failed(spec, point, missing, reason)
        append_rows(spec.out, failed, COLUMNS, key=KEY)
        got += failed
        if log:
            log(f"{_label(point)}: FAILED ({reason})")
    elif log:
        log(f"{_label(point)}: {len(got)} repeats in {time.perf_counter() - t0:.1f} s")


def summarize(rows: pd.DataFrame) -> pd.DataFrame:
    """Median over repeats per (shape, resolver, cg, ranks, search), columns named with their units as the
    tables print them: phase times in ms per step, NSF in % (Table 1's), pairs, contacts, and with several
    ranks speedup, efficiency and overhead %."""
    times = ["t_neighbor", "t_resolution", "t_force", "t_integrate", "t_step"]
    cols = times + ["nsf", "pairs", "contacts"]
    parallel = "ranks" in rows.columns and (rows["ranks"] > 1).any()
    if parallel:
        times.append("t_comm")
        cols += ["t_comm", "speedup", "efficiency", "overhead_pct"]
    rows = ok_rows(rows)
    out = rows.groupby(["shape", "resolver", "cg", "ranks", "search"])[cols].median().reset_index()
    out[times] = 1e3 * out[times]
    out["nsf"] = 100 * out["nsf"]
    return out.rename(columns={**{t: f"{t} ms" for t in times}, "nsf": "NSF %",
                               "overhead_pct": "overhead %"})

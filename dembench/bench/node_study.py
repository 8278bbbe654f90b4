"""`dembench node-study` (make node-study): strong and weak scaling on one machine of P cores, and the
emulation and the model tested on it, point by point, with their predictions written down first.

Stages, each resumable (a rerun does only what is missing), under `out_dir` (results/node/<machine id>/):
1. the machine (machine.json, also results/machines/<id>.json): CPU model, cores, caches, NUMA nodes,
   measured memory bandwidth, the MPI library; its id from the CPU model, the cores and the host name;
2. calibration on 1 and 2 ranks: the communication constants (comm.csv, model/calibrate.py under the
   launcher), the one-rank points (every bed, and CALIBRATION_CG for the model's compute curves) and the
   two-rank points (calibration.csv, sweep rows);
3. predictions for every point on more than 2 ranks, before any is measured: the model's
   (model.predict.predict_decomposed from this machine's one-rank rows, its 2-rank jitter and comm.csv) and
   the emulation's (bench/emulate.py on this machine, min(ranks, cores) emulated ranks at once, its
   communication modelled from comm.csv), in predictions.csv, its sha256 in predictions.sha256;
4. the multi-rank points (scaling.csv, sweep rows; flagged oversubscribed where the ranks outnumber the cores);
5. the comparison, a row per point: results/node_model_check.csv (every machine's, `machine` naming it).
Points: strong scaling on the settled beds of `sizes` bodies, weak scaling on `weak_cgs` bodies a rank
(replicated beds: a mirror copy of the CG bed a rank), every shape, brute and cells, the fast resolver
(the paper's poly-ellipsoid method costs 14 s a step at 80,000 bodies on one rank), `ranks` 1, 2, 4, ...
up to the cores. Steps: each point's timed steps fill an equal share of the `budget` (seconds), its step
time estimated from the committed serial study scaled by this machine's speed on a pilot point; at least
MIN_STEPS (brute at 80,000 on one rank: a few steps), at most MAX_STEPS, recorded in every row.
"""
from __future__ import annotations

import datetime as _dt
import hashlib
import json
import math
import os
import socket
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from ..io.atomic import atomic_write_text
from ..io.meta import cpu_caches, cpu_model, memory_bandwidth, metadata
from ..io.store import append_rows, ok_rows, read_rows, read_sweep_rows

DEFAULT_BUDGET = 480.0          # s: 8 minutes on a 16-core machine
CALIBRATION_CG = (150, 500, 2000, 5000)
MIN_STEPS, MAX_STEPS = 3, 100
WARMUP = 2
PILOT = ("ellipsoid", 2000, "cells", "support")   # a point whose committed step time is known
POINT_START_SECONDS = 5.0       # a point's process start, its bed read, its JIT warm-up from the cache


@dataclass(frozen=True)
class NodeStudy:
    """What a node study measures (module docstring): the rank counts, the strong-scaling bed sizes, the
    weak-scaling bodies a rank, shapes, searches, resolver, the step budget (s), the calibration CGs, the folder."""
    ranks: tuple = ()               # rank counts; () = 1, 2, 4, ... up to the cores
    sizes: tuple = (20000, 80000)
    weak_cgs: tuple = (150, 2500, 20000)
    shapes: tuple = ("sphere", "ellipsoid", "poly-ellipsoid")
    searches: tuple = ("brute", "cells")
    resolver: str = "fast"
    budget: float = DEFAULT_BUDGET
    calibration_cg: tuple = CALIBRATION_CG
    out_dir: str = ""               # "" = results/node/<machine id>
    log: object = field(default=None, compare=False)

    def rank_counts(self, cores: int) -> tuple:
        """The rank counts to run: `ranks` with 1 and 2 added, ascending, or (none given) the powers of 2 up to
        `cores`."""
        if self.ranks:
            return tuple(sorted(set(self.ranks) | {1, 2}))
        return tuple(2 ** k for k in range(int(math.log2(max(cores, 2))) + 1))


# ---- the machine ----------------------------------------------------------------------------------------
def mpi_library() -> str:
    """The MPI library mpi4py loads, as it names itself (first line), in a process of its own."""
    try:
        out = subprocess.run([sys.executable, "-c", "from mpi4py import MPI; print(MPI.Get_library_version())"],
                             capture_output=True, text=True, timeout=60)
        return out.stdout.strip().splitlines()[0] if out.stdout.strip() else "unknown"
    except (OSError, subprocess.TimeoutExpired):
        return "unknown"


def numa_nodes() -> list[str]:
    """The NUMA nodes and their CPUs, e.g. ["node0: 0-15"]; [] where /sys does not say."""
    out = []
    for node in sorted(Path("/sys/devices/system/node").glob("node[0-9]*")):
        try:
            out.append(f"{node.name}: {(node / 'cpulist').read_text().strip()}")
        except OSError:
            continue
    return out


def machine_description() -> dict:
    """This machine as machine.json records it: CPU model, cores (this process's affinity), logical CPUs,
    caches, NUMA nodes, memory bandwidth (GB/s), MPI library, host and its id."""
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    desc = {"cpu": cpu_model(), "cores": cores, "logical_cpus": os.cpu_count(), "caches": cpu_caches(),
            "numa": numa_nodes(), "mem_bw_gbs": memory_bandwidth(), "mpi_library": mpi_library(),
            "host": socket.gethostname()}
    desc["id"] = machine_id(desc)
    return desc


def machine_id(desc: dict) -> str:
    """The machine's file name (io.meta.machine_id of its CPU, cores and host)."""
    from ..io.meta import machine_id as of

    return of(desc["cpu"], desc["cores"], desc["host"])


# ---- the points -----------------------------------------------------------------------------------------
@dataclass(frozen=True)
class NodePoint:
    """One point of the study: shape, search, resolver, scaling (strong: `size` the bed's n; weak: `size`
    bodies a rank) and ranks."""
    shape: str
    search: str
    resolver: str
    scaling: str          # strong (n the bed) or weak (n bodies a rank)
    size: int
    ranks: int

    @property
    def label(self) -> str:
        """The point in one line of words."""
        what = f"n={self.size}" if self.scaling == "strong" else f"cg={self.size}"
        return f"{self.shape} {self.scaling} {what} ranks={self.ranks} {self.search} {self.resolver}"


def points(study: NodeStudy, cores: int) -> list[NodePoint]:
    """Every point of `study` on a machine of `cores` cores: per shape, search and rank count, the strong
    points (sizes) then the weak ones (weak_cgs)."""
    from .spec import resolver_for

    out = []
    for shape in study.shapes:
        resolver = resolver_for(shape, study.resolver)
        for search in study.searches:
            for ranks in study.rank_counts(cores):
                out += [NodePoint(shape, search, resolver, "strong", n, ranks) for n in study.sizes]
                out += [NodePoint(shape, search, resolver, "weak", cg, ranks) for cg in study.weak_cgs]
    return out


def plan_steps(study: NodeStudy, todo: list[NodePoint], speed: float) -> dict:
    """{point: timed steps}: each point's share of the budget (after its process start) at its step time
    estimated from the committed serial study (model.compute.ComputeTable at its own rows, times `speed`,
    this machine's time over the committed one's on the pilot point)."""
    from .emulate import reference_table

    table = reference_table()
    share = max(study.budget / max(len(todo), 1) - POINT_START_SECONDS, 0.5)
    out = {}
    for p in todo:
        n = p.size if p.scaling == "strong" else p.size * p.ranks
        own = n / p.ranks
        try:
            t = speed * table.rank_step((p.shape, p.search, p.resolver), own, 0.1 * own if p.ranks > 1 else 0.0)
        except (KeyError, AttributeError):
            t = 0.01
        out[p] = int(np.clip(math.floor(share / max(t, 1e-9)) - WARMUP, MIN_STEPS, MAX_STEPS))
    return out


def _sweep_spec(p: NodePoint, steps: int, out: Path, name: str):
    from .spec import spec_from_dict

    size = {"n": [p.size]} if p.scaling == "strong" else {"cg": [p.size], "replicate": True}
    return spec_from_dict({"name": name, "out": str(out), "shapes": [p.shape], "search": [p.search],
                           "resolver": [p.resolver], "ranks": [p.ranks], "steps": steps, "warmup": WARMUP,
                           "repeats": 1, **size})


def _emulated_point(p: NodePoint, steps: int):
    from .beds import replica_layout
    from .emulate import EmulatedPoint

    if p.scaling == "strong":
        return EmulatedPoint(p.shape, p.size, (1, 1), p.search, p.resolver, p.ranks, "mpi", False, steps=steps,
                             warmup=WARMUP)
    px, py = replica_layout(p.ranks)
    return EmulatedPoint(p.shape, p.size, (px, py), p.search, p.resolver, p.ranks, (px, py, 1), True, steps=steps,
                         warmup=WARMUP)


# ---- the study ------------------------------------------------------------------------------------------
def sha256_of(path: Path) -> str:
    """The SHA-256 of the file's bytes, hex."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def run(study: NodeStudy, results: Path) -> pd.DataFrame:
    """The whole study (module docstring); returns the comparison's rows for this machine."""
    from ..parallel import launcher
    from .runner import run_child, sweep

    log = study.log or (lambda m: None)
    desc = machine_description()
    cores = desc["cores"]
    out_dir = Path(study.out_dir) if study.out_dir else results / "node" / desc["id"]
    out_dir.mkdir(parents=True, exist_ok=True)
    (results / "machines").mkdir(parents=True, exist_ok=True)
    for path in (out_dir / "machine.json", results / "machines" / f"{desc['id']}.json"):
        atomic_write_text(path, json.dumps(desc, indent=1) + "\n")
    log(f"machine {desc['id']}: {desc['cores']} cores, {desc['caches']}, {desc['mem_bw_gbs']:.1f} GB/s, "
        f"{desc['mpi_library']}")
    comm_path = out_dir / "comm.csv"
    if not len(read_rows(comm_path)):
        log("calibrating communication on 2 ranks")
        why = run_child(launcher(2) + [sys.executable, "-m", "dembench.model.calibrate", "--out", str(comm_path)],
                        600, lambda row: None, log)
        if why is not None:
            raise RuntimeError(f"communication calibration failed: {why}")
    every = points(study, cores)
    speed = _pilot_speed(out_dir, log)
    calibration, scaling = out_dir / "calibration.csv", out_dir / "scaling.csv"
    first = [p for p in every if p.ranks <= 2]
    serial = [NodePoint(s, q, r, "weak", cg, 1) for s, q, r in sorted({(p.shape, p.search, p.resolver) for p in every})
              for cg in study.calibration_cg if cg not in study.weak_cgs]
    later = [p for p in every if p.ranks > 2]
    steps = plan_steps(study, first + serial + later, speed)
    for p in first + serial:
        log(f"calibration: {p.label}, {steps[p]} steps")
        sweep(_sweep_spec(p, steps[p], calibration, "node-calibration"), log=log)
    predictions = out_dir / "predictions.csv"
    if not predictions.exists():
        frame = predict(later, steps, calibration, comm_path, out_dir, cores, log)
        atomic_write_text(predictions, frame.to_csv(index=False))
        atomic_write_text(out_dir / "predictions.sha256", f"{sha256_of(predictions)}  predictions.csv\n")
        log(f"predictions for {len(frame)} points written before any is measured: {predictions}")
    for p in later:
        log(f"measuring {p.label}, {steps[p]} steps")
        sweep(_sweep_spec(p, steps[p], scaling, "node-scaling"), log=log)
    check = compare(desc, predictions, scaling, calibration)
    target = results / "node_model_check.csv"
    append_rows(target, check.to_dict("records"), list(check.columns), key=["machine", "shape", "search", "resolver",
                                                                             "scaling", "size", "ranks"])
    return check


def _pilot_speed(out_dir: Path, log) -> float:
    """This machine's step time over the committed serial study's on the PILOT point (measured once)."""
    from .emulate import reference_table
    from .runner import sweep

    shape, n, search, resolver = PILOT
    path = out_dir / "pilot.csv"
    spec = _sweep_spec(NodePoint(shape, search, resolver, "weak", n, 1), 20, path, "node-pilot")
    sweep(spec, log=log)
    mine = ok_rows(read_sweep_rows(path))
    table = reference_table()
    if not len(mine) or table is None:
        return 1.0
    return float(mine["t_step"].median()) / table((shape, search, resolver), n)


def predict(later: list[NodePoint], steps: dict, calibration: Path, comm_path: Path, out_dir: Path, cores: int,
            log) -> pd.DataFrame:
    """The model's and the emulation's step for every point of `later` (module docstring, stage 3)."""
    from ..model.comm import CommModel
    from ..model.compute import ComputeTable
    from ..model.predict import measured_jitter, predict_decomposed
    from ..parallel.decomposition import halo_width
    from ..search.verlet import default_skin
    from .beds import replicated_bed, settled_bed
    from .emulate import EmulateSpec, emulate, system_rows

    rows = read_sweep_rows(calibration)
    comm_row = read_rows(comm_path).iloc[-1]
    comm = CommModel.from_row(comm_row)
    table = ComputeTable.from_rows(rows)
    jitter = measured_jitter(rows, comm.allreduce)
    emulated_out = out_dir / "emulated_node.csv"
    em_points = tuple(_emulated_point(p, steps[p]) for p in later)
    spec = EmulateSpec("node-emulated", str(emulated_out), em_points, repeats=1, comm=str(comm_path),
                       concurrent=cores)
    emulate(spec, log=log)
    system = system_rows(read_rows(emulated_out))
    out = []
    for p, e in zip(later, em_points):
        if p.scaling == "strong":
            scene, bed, info = settled_bed(p.shape, p.size)
            blocks = None
        else:
            scene, bed, info = replicated_bed(p.shape, p.size, p.ranks)
            blocks = info["blocks"]
        width = halo_width(float(bed.r_bound.max()), default_skin(bed.r_bound))
        try:
            model = predict_decomposed(table, comm, (p.shape, p.search, p.resolver), bed.x, width, p.ranks,
                                       dims=info.get("grid"), jitter=jitter, blocks=blocks).t_step
        except KeyError:
            model = math.nan
        mine = system[(system["shape"] == p.shape) & (system["search"] == p.search) & (system["n"] == e.n)
                      & (system["ranks"] == p.ranks)
                      & (system["fixed_blocks"].astype(str) == str(e.fixed))] if len(system) else system
        out.append(dict(shape=p.shape, search=p.search, resolver=p.resolver, scaling=p.scaling, size=p.size,
                        ranks=p.ranks, steps=steps[p], t_model=model,
                        t_emulated=float(mine["t_step_here"].iloc[0]) if len(mine) else math.nan,
                        emulated_concurrent=min(cores, p.ranks), jitter=jitter,
                        written=_dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")))
    return pd.DataFrame(out)


def compare(desc: dict, predictions: Path, scaling: Path, calibration: Path) -> pd.DataFrame:
    """A row per predicted point: measured (median), predicted by the model and the emulation, errors."""
    pred = pd.read_csv(predictions)
    measured = ok_rows(read_sweep_rows(scaling)) if scaling.exists() else pd.DataFrame()
    digest = sha256_of(predictions)
    out = []
    for _, r in pred.iterrows():
        m = measured
        if len(m):
            size_col = "n" if r["scaling"] == "strong" else "cg"
            m = m[(m["shape"] == r["shape"]) & (m["search"] == r["search"]) & (m["resolver"] == r["resolver"])
                  & (m[size_col] == r["size"]) & (m["ranks"] == r["ranks"]) & (m["scaling"] == r["scaling"])]
        t = float(m["t_step"].median()) if len(m) else math.nan
        out.append(dict(machine=desc["id"], **{k: r[k] for k in ("shape", "search", "resolver", "scaling", "size",
                                                                 "ranks", "steps")},
                        t_measured=t, t_model=r["t_model"], t_emulated=r["t_emulated"],
                        error_model=r["t_model"] / t - 1 if t == t else math.nan,
                        error_emulated=r["t_emulated"] / t - 1 if t == t else math.nan,
                        oversubscribed=bool(m["oversubscribed"].astype(str).str.lower().eq("true").any()) if len(m) else False,
                        measured_first=str(m["timestamp"].min()) if len(m) else "",
                        predictions_written=r["written"], predictions_sha256=digest, **metadata()))
    return pd.DataFrame(out)


CHECK_COLUMNS = ["shape", "search", "scaling", "size", "ranks", "t_measured", "t_model", "t_emulated", "error_model",
                 "error_emulated", "oversubscribed"]


def node_study(budget: float = DEFAULT_BUDGET, ranks=None, sizes=None, weak_cgs=None, shapes=None, searches=None,
               calibration_cg=None, out_dir=None, log=None) -> tuple[str, Path]:
    """`dembench node-study`, callable with its option names (None: the NodeStudy default): run the study
    (run), return (the model and emulation beside each measured point, as a table; the CSV it is in).
    ValueError and RuntimeError (a point that cannot run, MPI missing) come out as InputError, one line."""
    from .. import paths
    from ..validate import InputError

    given = {k: tuple(v) for k, v in (("ranks", ranks), ("sizes", sizes), ("weak_cgs", weak_cgs), ("shapes", shapes),
                                       ("searches", searches), ("calibration_cg", calibration_cg)) if v is not None}
    study = NodeStudy(**given, budget=budget, out_dir=str(out_dir or ""), log=log)
    try:
        check = run(study, paths.results_dir())
    except (ValueError, RuntimeError) as exc:
        raise InputError(f"node-study: {' '.join(str(exc).split())}") from None
    return (check[CHECK_COLUMNS].to_string(index=False, float_format=lambda v: f"{v:.4g}"),
            paths.results_dir() / "node_model_check.csv")

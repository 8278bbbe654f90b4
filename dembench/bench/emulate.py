"""`dembench emulate`: the ranks of a P-rank link-block run measured one by one on one core.

A point is (shape, bed, search, resolver, P ranks). Its bed is a mosaic (bench/mosaic.py): kx x ky mirror
copies of a shipped settled tile, never deposited here, so 10^7 bodies cost 240 MB of positions and the
rows of the ranks measured. In a process of its own the point
1. lays the bed out on P ranks exactly as ParallelSimulation would (parallel/layout.py): the block grid
   (`grid`: "mpi", MPI's balanced factorisation, what ParallelSimulation takes by default; "least-halo",
   the grid of least halo whose blocks are no thinner than the border, model.predict.best_dims, which a
   user gives ParallelSimulation as its grid, as one gives ParaEllip3d its mpiProcX/Y/Z; or [px, py, pz]),
   over the centres' bounding box widened by the border, or (`fixed`) over the mosaic's box with its
   tiles on block faces; the border ParallelSimulation's (halo_width: the largest bounding diameter plus the
   scene's skin);
2. samples the ranks (sample_ranks): every rank for P <= SAMPLE_ALL, else the ranks with the most own,
   the most halo, the most own + halo rows and the most brute pair tests, the busiest of each boundary
   class (corner, edge, face, interior) and RANDOM_RANKS more at random;
3. bounds the halo's motion: a serial run of the tile (its deposition resolver, cells) over the point's
   warm-up and timed steps; if any body moves more than DRIFT_BOUND_SKINS of the halo skin (the real
   run's relayout trigger: below it the MPI run keeps exactly these rows, and its halo copies move as
   little) the point is refused;
4. steps each sampled rank (parallel/emulated.EmulatedRank: its own rows then its halo, in the MPI run's
   order, held still), `concurrent` ranks at once (default 2, at most the cores), each in a process pinned to
   a core of its own and kept stepping until all of them are timed, so a rank shares the machine's cache and
   memory bandwidth as a rank of a run on these cores does (concurrent = 1: alone): warm-up (JIT and
   `warmup` steps, untimed), then `steps` timed steps, the phases timed as every sweep point times them;
   one row per rank (the sweep's columns, `emulated` true, `ranks` P, `rank`);
5. counts the rank's halo refresh exactly (layout.Layout.messages: messages, rows and bytes per sweep)
   and its allreduces (one a step, one more every ENERGY_CHECK_EVERY steps), and times them with a
   model, labelled modelled: model/comm.Network, this machine's calibration (`here`) and the paper's FDR
   InfiniBand between nodes (`fdr`).
`system_rows` joins a point's ranks into the P-rank step: the slowest sampled rank's compute plus its
modelled refresh, plus the modelled allreduce (the step's one collective synchronises the ranks).

Steps per point ("auto"): timed steps for about TIMED_SECONDS of a rank's step and warm-up for about
WARMUP_SECONDS, the rank's step estimated from the committed serial study (model.compute.ComputeTable
at the rank's own rows plus a tenth for its halo); at least MIN_STEPS and MIN_WARMUP, recorded in every row.
Emulated rows go to their own CSVs (results/emulated_*.csv); no reader of measured rows takes them.
"""
from __future__ import annotations

import json
import math
import os
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from ..config import SceneError, _Table, load_toml
from ..io.store import append_rows, ok_rows, read_rows

SAMPLE_ALL = 16             # ranks: every one is measured up to this many
RANDOM_RANKS = 8            # ranks drawn at random beyond the chosen ones
DRIFT_BOUND_SKINS = 0.5     # the largest body motion allowed over a point's steps, in halo skins
TIMED_SECONDS = 2.0         # a rank's timed steps last about this long (auto steps)
WARMUP_SECONDS = 1.0
MIN_STEPS, MAX_STEPS = 3, 100
MIN_WARMUP, MAX_WARMUP = 1, 20
GRID_RULES = ("mpi", "least-halo")
EMULATED_KEY = ["experiment", "shape", "search", "resolver", "n", "ranks", "seed", "protocol", "grid_rule",
                "fixed_blocks", "concurrent", "repeat", "steps", "rank"]
EMULATED_COLUMNS = [
    "experiment", "shape", "search", "resolver", "n", "ranks", "cg", "seed", "protocol", "repeat", "steps", "rank",
    "emulated", "t_neighbor", "t_resolution", "t_force", "t_integrate", "t_step", "nsf", "pairs", "contacts",
    "wall_contacts", "cpu_step", "cpu_neighbor", "cpu_resolution", "cpu_force", "cpu_integrate", "warmup",
    # the rank and its place: why it was sampled, the grid, its block's class, its own and halo rows, and
    # every rank's (exact, from the layout)
    "sample", "sampled", "concurrent", "grid", "grid_rule", "fixed_blocks", "rank_class", "own", "halo", "own_max",
    "own_mean", "halo_max", "halo_mean",
    # the bed: the tile and its copies, the box (m), the halo border (m), the motion bound
    "tile_n", "tiles", "box", "width", "halo_drift", "halo_drift_bound", "bed_coordination", "bed_packing_fraction",
    "dt",
    # communication, counted exactly per step, and its time modelled (model/comm.Network)
    "messages", "rows_sent", "rows_received", "bytes_sent", "bytes_received", "allreduces",
    "rows_sent_x", "rows_sent_y", "rows_sent_z", "rows_received_x", "rows_received_y", "rows_received_z",
    "t_halo_modelled_here", "t_reduction_modelled_here", "t_halo_modelled_fdr", "t_reduction_modelled_fdr",
    "comm_calibration",
    "status", "reason", "peak_mb", "version", "git", "host", "cpu", "timestamp", "sitting", "cpu_caches", "mem_bw_gbs",
    "cores", "load_avg", "python", "numpy", "numba"]


@dataclass(frozen=True)
class EmulatedPoint:
    """One P-rank run to emulate: the mosaic of tiles (kx, ky) copies of the settled (shape, tile_n, seed,
    protocol) bed, search and resolver, `ranks`, the grid (a GRID_RULES name or (px, py, pz)), blocks
    fixed to the mosaic's box or refitted to the centres, steps and warm-up (resolved from "auto")."""
    shape: str
    tile_n: int
    tiles: tuple
    search: str
    resolver: str
    ranks: int
    grid: object = "mpi"
    fixed: bool = False
    seed: int = 1
    protocol: int = 1
    steps: int = MIN_STEPS
    warmup: int = MIN_WARMUP
    concurrent: int = 0        # emulated ranks stepped at once (0: the spec's)

    @property
    def n(self) -> int:
        """Bodies in the mosaic: tile_n times the kx x ky tiles."""
        return self.tile_n * self.tiles[0] * self.tiles[1]

    @property
    def cg(self) -> int:
        """Bodies per rank, n // ranks."""
        return self.n // self.ranks

    def label(self) -> str:
        """The point in one line of words: shape, n and its tiles, ranks, search, resolver and grid."""
        grid = "x".join(map(str, self.grid)) if isinstance(self.grid, (tuple, list)) else self.grid
        return (f"{self.shape} n={self.n:,} ({self.tiles[0]}x{self.tiles[1]} tiles of {self.tile_n:,}) ranks={self.ranks} "
                f"{self.search} {self.resolver} grid={grid}")


@dataclass(frozen=True)
class EmulateSpec:
    """An emulation spec (spec_from_dict): its name, the CSV `out` its rows go to, the points, repeats,
    timeout (s), the communication calibration CSV, ranks stepped at once, and what an infeasible point does."""
    name: str
    out: str
    points: tuple
    repeats: int = 1
    interleave: bool = False
    timeout: float = 3600.0
    comm: str = ""               # the communication calibration CSV (results/comm.csv)
    concurrent: int = 2          # emulated ranks stepped at once, each on a core of its own (at most the cores)
    infeasible: str = "refuse"   # a point whose blocks would be thinner than the border: "refuse" the spec,
                                 # or "record" it (a row with status infeasible and the reason; not run)


# ---- the geometry --------------------------------------------------------------------------------------
class InfeasibleGrid(ValueError):
    """No block grid of the point's bed leaves every block as thick as the border (the one-hop halo's need)."""


def resolve_grid(point: EmulatedPoint, lo, hi, width: float):
    """The block grid (3,) of the point, given its blocks' box (lo, hi) m and the border width m; ValueError
    (one line) when P is not a product the grid accepts or a block would be thinner than the border."""
    from ..model.predict import best_dims
    from ..parallel.decomposition import BlockGrid, grid_dims

    sides = np.asarray(hi, float) - np.asarray(lo, float)
    if point.grid == "least-halo":
        dims = best_dims(point.ranks, sides, width)
        if dims is None:
            raise InfeasibleGrid(f"ranks = {point.ranks}: every block grid of the {_mm(sides)} mm box has blocks "
                                 f"thinner than the border {width * 1e3:.3g} mm ({point.n / point.ranks:.3g} bodies per rank)")
    else:
        dims = grid_dims(point.ranks, None if point.grid == "mpi" else point.grid)
    try:
        BlockGrid(tuple(dims), tuple(lo), tuple(hi)).check_width(width)
    except ValueError as exc:
        raise InfeasibleGrid(str(exc)) from None
    return tuple(int(d) for d in dims)


def _mm(sides) -> str:
    return " x ".join(f"{s * 1e3:.4g}" for s in sides)


def point_geometry(point: EmulatedPoint, mosaic=None):
    """(mosaic, scene, border width m, blocks' (lo, hi) m, grid) of a point; ValueError on a point that
    cannot run (no such tile, too many ranks, blocks thinner than the border) before any work starts."""
    from ..config import scene_from_dict
    from ..parallel.decomposition import halo_width
    from ..search.verlet import default_skin
    from .mosaic import Mosaic

    mosaic = mosaic or Mosaic.of(point.shape, point.tile_n, *point.tiles, seed=point.seed, protocol=point.protocol)
    if point.ranks > mosaic.n:
        raise ValueError(f"ranks = {point.ranks}: more than the bed's {mosaic.n:,} bodies")
    # the tile's generator (its count): a rank's bodies are given, and the bed is never built whole
    scene = scene_from_dict({**mosaic.scene_dict(), "generate": mosaic.scene["generate"], "search": point.search,
                             "resolver": point.resolver})
    r_max = mosaic.r_max()
    skin = scene.skin or default_skin(np.array([r_max]))
    width = halo_width(r_max, skin)
    if point.fixed:
        lo, hi = mosaic.box
    else:
        lo, hi = mosaic.bounds()
        lo, hi = lo - width, np.maximum(hi + width, lo - width + 1e-12)
    return mosaic, scene, skin, width, (lo, hi), resolve_grid(point, lo, hi, width)


def sample_ranks(layout, own: np.ndarray, halo: np.ndarray, seed: int = 0) -> list[tuple[int, str]]:
    """(rank, why) of the ranks measured (module docstring, step 2), each once, in rank order of choice."""
    P = layout.size
    if P <= SAMPLE_ALL:
        return [(r, "all") for r in range(P)]
    own, halo = own.astype(float), halo.astype(float)
    chosen: dict[int, str] = {}
    for why, load in (("most own", own), ("most halo", halo), ("most own+halo", own + halo),
                      ("most pair tests", own * (own + 2.0 * halo))):
        chosen.setdefault(int(np.argmax(load)), why)
    classes: dict[str, int] = {}
    for r in range(P):
        c = layout.boundary_class(r)
        if c not in classes or own[r] + halo[r] > own[classes[c]] + halo[classes[c]]:
            classes[c] = r
    for c, r in sorted(classes.items()):
        chosen.setdefault(r, f"class {c}")
    rest = np.array([r for r in range(P) if r not in chosen])
    rng = np.random.default_rng(seed + P)
    for r in rng.choice(rest, size=min(RANDOM_RANKS, len(rest)), replace=False):
        chosen[int(r)] = "random"
    return list(chosen.items())


def tile_drift(mosaic, steps: int) -> float:
    """m: the largest distance any body of the tile moves over `steps` steps of a serial run of it (its
    deposition's resolver, cells), after the JIT warm-up."""
    from ..config import scene_from_dict
    from ..simulation import Simulation

    sim = Simulation(scene_from_dict({**mosaic.scene, "search": "cells"}), mosaic.tile.copy())
    start = sim.gather()
    sim.run(steps)
    end = sim.gather()                  # both in id order
    return float(np.sqrt(((end.x - start.x) ** 2).sum(axis=1)).max()) if end.n else 0.0


# ---- auto steps -----------------------------------------------------------------------------------------
def auto_steps(point: EmulatedPoint, table) -> tuple[int, int]:
    """(timed steps, warm-up steps) for about TIMED_SECONDS and WARMUP_SECONDS of the rank's step estimated
    from `table` (a model.compute.ComputeTable; None: the minimum)."""
    if table is None:
        return MIN_STEPS, MIN_WARMUP
    try:
        t = table.rank_step((point.shape, point.search, point.resolver), point.cg, 0.1 * point.cg)
    except KeyError:
        return MIN_STEPS, MIN_WARMUP
    t = max(t, 1e-9)
    return (int(np.clip(math.ceil(TIMED_SECONDS / t), MIN_STEPS, MAX_STEPS)),
            int(np.clip(math.ceil(WARMUP_SECONDS / t), MIN_WARMUP, MAX_WARMUP)))


def reference_table():
    """The ComputeTable of the committed serial study (results/paper_serial.csv), None if there is none."""
    from ..model.compute import ComputeTable
    from ..paths import reference_csv
    from ..io.store import read_sweep_rows

    path = reference_csv("paper_serial.csv")
    return ComputeTable.from_rows(read_sweep_rows(path)) if path is not None else None


# ---- the spec ---------------------------------------------------------------------------------------------
def _grid_value(v, where: str):
    if isinstance(v, str) and v in GRID_RULES:
        return v
    if isinstance(v, list) and len(v) == 3 and all(isinstance(d, int) and not isinstance(d, bool) and d >= 1 for d in v):
        return tuple(v)
    raise SceneError(f"{where}grid = {v!r}: allowed: {', '.join(repr(g) for g in GRID_RULES)} or [px, py, pz] "
                     "(positive integers)")


def tiles_for(n: int, tile_n: int, where: str = "") -> tuple[int, int]:
    """(kx, ky) copies of a tile of tile_n bodies making n bodies, as near square as the factors allow
    (beds.replica_layout); SceneError when tile_n does not divide n."""
    from .beds import replica_layout

    if n % tile_n:
        raise SceneError(f"{where}n = {n}: not a whole number of tiles of {tile_n} bodies (n must be a multiple "
                         "of tile)")
    return replica_layout(n // tile_n)


def spec_from_dict(data: dict, name: str = "emulated-adhoc", table="reference") -> EmulateSpec:
    """An emulation spec (TOML: name, out, repeats, interleave, timeout, comm, and [[scale]] tables, each
    shape, search, resolver, tile, n or tiles, ranks or nodes with ranks_per_node, grid, fixed, seed,
    protocol, steps, warmup, weak) validated, every point's steps resolved; SceneError, one line."""
    from .. import paper, paths
    from ..search import STRATEGIES
    from ..shapes import RESOLVERS
    from .spec import RESOLVER_ALIASES, _ints, _names, resolver_for

    t = _Table(data, "")
    spec_name = str(t.raw("name", name))
    stem = spec_name.replace("-", "_")
    out = t.raw("out", str(paths.study_csv(stem if stem.startswith("emulated_") else "emulated_" + stem)))
    if not isinstance(out, str) or not out.endswith(".csv") or not Path(out).name.startswith("emulated_"):
        raise SceneError(f"out = {out!r}: must be a CSV named emulated_*.csv (emulated rows never share a file "
                         "with measured ones)")
    scales = t.raw("scale", [])
    if not isinstance(scales, list) or not scales or not all(isinstance(s, dict) for s in scales):
        raise SceneError("scale: missing (required: one or more [[scale]] tables)")
    table = reference_table() if table == "reference" else table
    points = []
    for k, raw in enumerate(scales):
        where = f"scale[{k}]."
        s = _Table(raw, where[:-1])
        shape = _names(s, "shape", paper.SHAPES)
        if len(shape) != 1:
            raise SceneError(f"{where}shape = {list(shape)}: one shape per scale")
        shape = shape[0]
        tile_n = s.number("tile", lo=2, integer=True)
        weak = s.boolean("weak", False)
        per_node = s.number("ranks_per_node", 16, lo=1, integer=True)
        if "nodes" in raw and "ranks" in raw:
            raise SceneError(f"{where}nodes and ranks: give one")
        counts = _ints(s, "nodes") if "nodes" in raw else _ints(s, "ranks")
        ranks_list = [c * per_node for c in counts] if "nodes" in raw else list(counts)
        searches = _names(s, "search", tuple(STRATEGIES), ["brute", "cells"])
        resolvers = _names(s, "resolver", RESOLVER_ALIASES + tuple(RESOLVERS), ["paper"])
        grid = _grid_value(s.raw("grid", "mpi"), where)
        fixed = s.boolean("fixed", weak)
        concurrent = s.number("concurrent", 0, lo=1, integer=True)
        seed = s.number("seed", 1, lo=0, integer=True)
        protocol = s.number("protocol", 1, lo=1, integer=True)
        steps, warmup = s.raw("steps", "auto"), s.raw("warmup", "auto")
        for key, v in (("steps", steps), ("warmup", warmup)):
            if v != "auto" and (isinstance(v, bool) or not isinstance(v, int) or v < (1 if key == "steps" else 0)):
                raise SceneError(f"{where}{key} = {v!r}: must be \"auto\" or an integer >= {1 if key == 'steps' else 0}")
        if weak:          # one tile a node: nodes copies, each node's ranks splitting its tile
            if "n" in raw or "tiles" in raw:
                raise SceneError(f"{where}weak = true: the bed is one tile a node (give tile and nodes, not n or tiles)")
            if "nodes" not in raw:
                raise SceneError(f"{where}weak = true: give nodes (one tile each) and ranks_per_node")
            if grid != "mpi":
                raise SceneError(f"{where}weak = true: the grid is each tile split by ranks_per_node (leave grid out)")
            layouts = []
            from .beds import replica_layout
            split = replica_layout(per_node)
            for nodes in counts:
                tiles = replica_layout(nodes)
                layouts.append((tiles, nodes * per_node, (tiles[0] * split[0], tiles[1] * split[1], 1)))
        else:
            if "n" in raw and "tiles" in raw:
                raise SceneError(f"{where}n and tiles: give one")
            if "tiles" in raw:
                tiles = s.raw("tiles")
                if not (isinstance(tiles, list) and len(tiles) == 2 and all(isinstance(v, int) and v >= 1 for v in tiles)):
                    raise SceneError(f"{where}tiles = {tiles!r}: must be [kx, ky], positive integers")
                tiles = tuple(tiles)
            elif "n" in raw:
                tiles = tiles_for(s.number("n", lo=2, integer=True), tile_n, where)
            else:
                tiles = (1, 1)
            layouts = [(tiles, ranks, grid) for ranks in ranks_list]
        s.finish()
        for resolver_name in resolvers:
            resolver = resolver_for(shape, resolver_name)
            if resolver is None:
                raise SceneError(f"{where}resolver = {resolver_name!r}: cannot resolve {shape}")
            for tiles, ranks, g in layouts:
                for search in searches:
                    p = EmulatedPoint(shape, tile_n, tuple(tiles), search, resolver, ranks, g, fixed, seed, protocol,
                                      concurrent=concurrent)
                    auto = auto_steps(p, table)
                    p = EmulatedPoint(**{**asdict(p), "tiles": tuple(tiles), "grid": g,
                                         "steps": auto[0] if steps == "auto" else steps,
                                         "warmup": auto[1] if warmup == "auto" else warmup})
                    if p not in points:
                        points.append(p)
    spec = EmulateSpec(spec_name, out, tuple(points), repeats=t.number("repeats", 1, lo=1, integer=True),
                       interleave=t.boolean("interleave", False),
                       timeout=t.number("timeout", 3600.0, lo=0.0, lo_open=True),
                       comm=str(t.raw("comm", "")), concurrent=t.number("concurrent", 2, lo=1, integer=True),
                       infeasible=t.choice("infeasible", ("refuse", "record"), "refuse"))
    t.finish()
    return spec


def spec_from_toml(path) -> EmulateSpec:
    """The emulation spec of a TOML file (spec_from_dict), named after the file's stem."""
    return spec_from_dict(load_toml(path), name=Path(path).stem)


def infeasible(point: EmulatedPoint) -> str | None:
    """Why no grid lets the point run (InfeasibleGrid, in one line), None if one does (another fault of the
    point is raised)."""
    try:
        point_geometry(point)
    except InfeasibleGrid as exc:
        return " ".join(str(exc).split())
    return None


def check_points(spec: EmulateSpec, table="reference") -> list[str]:
    """Every point's geometry checked before any work (ValueError, one line, naming the point, unless the
    spec records infeasible points); returns a line per point: its grid, bodies per rank, steps and an
    estimate of its time from `table` (the committed serial study's)."""
    from .mosaic import Mosaic

    table = reference_table() if table == "reference" else table
    lines, tiles = [], {}
    for p in spec.points:
        key = (p.shape, p.tile_n, p.seed, p.protocol)
        if key not in tiles:
            try:
                tiles[key] = Mosaic.of(p.shape, p.tile_n, 1, 1, seed=p.seed, protocol=p.protocol)
            except ValueError as exc:
                raise ValueError(f"{p.label()}: {exc}") from None
        t = tiles[key]
        mosaic = Mosaic(t.scene, t.tile, t.info, *p.tiles)
        mosaic._variants = t._variants             # the tile's mirror images, built once
        try:
            _, _, _, width, (lo, hi), dims = point_geometry(p, mosaic)
        except InfeasibleGrid as exc:
            if spec.infeasible == "record":
                lines.append(f"{p.label()}: infeasible, recorded not run ({' '.join(str(exc).split())})")
                continue
            raise ValueError(f"{p.label()}: {exc}") from None
        except ValueError as exc:
            raise ValueError(f"{p.label()}: {exc}") from None
        lines.append(f"{p.label()}: grid {dims[0]}x{dims[1]}x{dims[2]}, {p.n / p.ranks:,.0f} bodies a rank, "
                     f"box {_mm(hi - lo)} mm, {p.warmup} + {p.steps} steps, {estimate_seconds(p, table):.0f} s")
    return lines


POINT_START_SECONDS = 8.0      # a point's process: imports, kernels from the cache, the layout, the tile's drift


def estimate_seconds(point: EmulatedPoint, table) -> float:
    """s: the point's process, its ranks' warm-up and timed steps at the rank's step `table` estimates (one
    JIT warm-up run per rank besides), a process start and POINT_START_SECONDS of layout and drift."""
    ranks = point.ranks if point.ranks <= SAMPLE_ALL else 4 + 4 + RANDOM_RANKS
    try:
        t = table.rank_step((point.shape, point.search, point.resolver), point.cg, 0.1 * point.cg) if table else 0.0
    except KeyError:
        t = 0.0
    together = max(1, min(2, len(os.sched_getaffinity(0))))      # the default concurrent
    return POINT_START_SECONDS + ranks / together * ((point.warmup + point.steps) * t + 0.3) + point.n * 2e-6


# ---- one point, in its own process ------------------------------------------------------------------------
def comm_row(path: str = ""):
    """The communication calibration's last row (results/comm.csv, or `path`)."""
    from ..paths import reference_csv

    where = Path(path) if path else reference_csv("comm.csv")
    if where is None or not where.is_file():
        raise ValueError(f"comm = {path or 'results/comm.csv'}: no communication calibration (make model "
                         "calibrates it: mpiexec -n 2 python -m dembench.model.calibrate)")
    rows = read_rows(where)
    if not len(rows) or "latency" not in rows.columns:
        raise ValueError(f"{where}: not a communication calibration")
    return rows.iloc[-1], str(where)


def point_rows(spec: EmulateSpec, point: EmulatedPoint, repeats, skip=None, log=None):
    """Measure the sampled ranks of `point` for each of `repeats` in this process, skipping skip[repeat]
    (ranks already stored); yields one row per rank."""
    from ..io.meta import machine, metadata
    from ..model.comm import Network
    from ..parallel.emulated import EmulatedRank
    from ..parallel.layout import Layout
    from ..simulation import ENERGY_CHECK_EVERY, System
    from .runner import _peak_mb

    log = log or (lambda m: None)
    comm, comm_path = comm_row(spec.comm)
    networks = {"here": Network.here(comm), "fdr": Network.fdr(comm)}
    mosaic, scene, skin, width, blocks, dims = point_geometry(point)
    t0 = time.perf_counter()
    x = mosaic.positions()
    layout = Layout.of(x, width, point.ranks, dims, blocks if point.fixed else None)
    del x
    own_all, halo_all = layout.counts()
    sample = sample_ranks(layout, own_all, halo_all)
    log(f"{point.label()}: laid out in {time.perf_counter() - t0:.1f} s; {len(sample)} ranks sampled")
    bound = DRIFT_BOUND_SKINS * skin
    drift = tile_drift(mosaic, point.warmup + point.steps)
    if drift > bound:
        raise ValueError(f"halo drift {drift:.3g} m over {point.warmup + point.steps} steps of the tile exceeds "
                         f"{DRIFT_BOUND_SKINS:g} of the halo skin ({bound:.3g} m): the bed is not settled enough "
                         "for its halo to be held")
    system = System.of(mosaic.tile)
    common = dict(experiment=spec.name, shape=point.shape, search=point.search, resolver=point.resolver, n=point.n,
                  ranks=point.ranks, cg=point.cg, seed=point.seed, protocol=point.protocol, steps=point.steps,
                  emulated=True, warmup=point.warmup, sampled=len(sample), grid="x".join(map(str, dims)),
                  grid_rule=_grid_rule(point), fixed_blocks=point.fixed,
                  own_max=int(own_all.max()), own_mean=float(own_all.mean()), halo_max=int(halo_all.max()),
                  halo_mean=float(halo_all.mean()), tile_n=point.tile_n, tiles=f"{point.tiles[0]}x{point.tiles[1]}",
                  box=_mm(np.asarray(blocks[1]) - np.asarray(blocks[0])), width=width, halo_drift=drift,
                  halo_drift_bound=bound, bed_coordination=mosaic.info.get("coordination"),
                  bed_packing_fraction=mosaic.info.get("packing_fraction"), dt=mosaic.scene["dt"],
                  comm_calibration=comm_path, status="ok", reason="")
    allreduces = 1.0 + 1.0 / ENERGY_CHECK_EVERY

    def make(rank: int):
        return EmulatedRank(scene, mosaic.particles(layout.own(rank)), mosaic.particles(layout.halo(rank)), system)

    together = concurrency(spec, point)
    for repeat in repeats:
        todo = [(r, why) for r, why in sample if r not in (skip or {}).get(repeat, ())]
        reasons = dict(todo)
        for group in [todo[k:k + together] for k in range(0, len(todo), together)]:
            ranks = [r for r, _ in group]
            for rank, (s, start, peak) in measure_ranks(make, ranks, point.warmup, point.steps, together).items():
                messages = layout.messages(rank)
                denom = s["t_neighbor"] + s["t_resolution"]
                row = dict(common, repeat=repeat, rank=rank, sample=reasons[rank], rank_class=layout.boundary_class(rank),
                           own=int(len(layout.own(rank))), halo=int(s["n_rows"] - len(layout.own(rank))),
                           concurrent=together,
                           **{f"t_{k}": s[f"t_{k}"] for k in ("neighbor", "resolution", "force", "integrate", "step")},
                           **{f"cpu_{k}": s[f"cpu_{k}"] for k in ("neighbor", "resolution", "force", "integrate", "step")},
                           nsf=s["t_neighbor"] / denom if denom > 0 else float("nan"), pairs=s["pairs"],
                           contacts=s["contacts"], wall_contacts=s["wall_contacts"],
                           messages=len(messages), rows_sent=sum(m.sent for m in messages),
                           rows_received=sum(m.received for m in messages),
                           bytes_sent=sum(m.bytes_sent for m in messages),
                           bytes_received=sum(m.bytes_received for m in messages), allreduces=allreduces,
                           **{f"rows_{way}_{'xyz'[a]}": sum(getattr(m, way) for m in messages if m.axis == a)
                              for way in ("sent", "received") for a in range(3)},
                           peak_mb=peak, **metadata(), **start)
                for name, net in networks.items():
                    row[f"t_halo_modelled_{name}"] = net.refresh(rank, messages)
                    row[f"t_reduction_modelled_{name}"] = allreduces * net.allreduce(point.ranks)
                yield row


def _timed(make, rank: int, warmup: int, steps: int):
    """(summary with n_rows, machine() at the timed steps' start) of one rank: built, warmed up (JIT and
    `warmup` untimed steps), then `steps` timed steps."""
    from ..io.meta import machine

    sim = make(rank)
    sim.run(warmup)
    sim.reset_timers()
    start = machine()
    sim.run(steps)
    return dict(sim.summary(), n_rows=sim.particles.n), start, sim


def measure_ranks(make, ranks, warmup: int, steps: int, together: int = 1) -> dict:
    """{rank: (summary, machine() at its start, peak MB)} of each rank of `ranks` stepped by make(rank) (an
    EmulatedRank). together > 1: the ranks at once, each in a forked process pinned to a core of its own,
    each stepping on (untimed) until every one has finished its timed steps, so every rank is timed beside
    the others as the ranks of a run on these cores are (a group short of `together` is filled with
    untimed copies of its first rank)."""
    from .runner import _peak_mb

    if together <= 1:
        out = {}
        for rank in ranks:
            s, start, sim = _timed(make, rank, warmup, steps)
            del sim
            out[rank] = (s, start, _peak_mb())
        return out
    import multiprocessing as mp
    import queue as queues

    ctx = mp.get_context("fork")
    cores = sorted(os.sched_getaffinity(0))
    jobs = list(ranks) + [ranks[0]] * (together - len(ranks))
    barrier, finished, results = ctx.Barrier(len(jobs)), ctx.Value("i", 0), ctx.Queue()
    children = [ctx.Process(target=_child, args=(make, rank, warmup, steps, cores[k % len(cores)], barrier, finished,
                                                 len(jobs), results, k < len(ranks)), daemon=True)
                for k, rank in enumerate(jobs)]
    for c in children:
        c.start()
    out, errors = {}, []
    try:
        while len(out) + len(errors) < len(ranks):
            try:
                rank, payload = results.get(timeout=1.0)
            except queues.Empty:
                dead = [c for c in children if c.exitcode not in (None, 0)]
                if dead:
                    barrier.abort()
                    raise RuntimeError(f"an emulated rank's process died (exit {dead[0].exitcode})") from None
                continue
            if rank is None:
                errors.append(payload)
            else:
                out[rank] = payload
        if errors:
            barrier.abort()
            raise RuntimeError(errors[0])
    finally:
        for c in children:
            c.join(timeout=60)
            if c.is_alive():
                c.kill()
    return out


def _child(make, rank, warmup, steps, core, barrier, finished, count, results, report):
    """One rank of measure_ranks' group, in its forked process: pinned, built and warmed up, timed once the
    whole group is ready, then stepping on until every rank of the group has been timed."""
    from ..simulation import InstabilityError
    from .runner import _die_with_parent, _peak_mb

    _die_with_parent()
    try:
        os.sched_setaffinity(0, {core})
        sim = make(rank)
        sim.run(warmup)
        sim.reset_timers()
        barrier.wait()
        from ..io.meta import machine

        start = machine()
        sim.run(steps)
        s = dict(sim.summary(), n_rows=sim.particles.n)
        with finished.get_lock():
            finished.value += 1
        try:
            while finished.value < count:      # the others are still timed: keep their core's neighbour busy
                sim.run(1)
        except InstabilityError:
            while finished.value < count:
                np.dot(np.ones((200, 200)), np.ones((200, 200)))
        if report:
            results.put((rank, (s, start, _peak_mb())))
    except Exception as exc:                  # noqa: BLE001 - reported to the parent, which raises it
        results.put((None, f"rank {rank}: {type(exc).__name__}: {' '.join(str(exc).split())}"))


# ---- the driver -----------------------------------------------------------------------------------------
def _stored(out: str) -> pd.DataFrame:
    """The rows stored in `out` that a rerun keeps: measured (ok) ones and recorded infeasible points."""
    rows = read_rows(out)
    return rows[rows["status"].isin(("ok", "infeasible"))] if len(rows) else rows


def _grid_rule(p: EmulatedPoint) -> str:
    return p.grid if isinstance(p.grid, str) else "given"


def concurrency(spec: EmulateSpec, p: EmulatedPoint) -> int:
    """Emulated ranks the point steps at once: its own, else the spec's, at most this process's cores."""
    return max(1, min(p.concurrent or spec.concurrent, len(os.sched_getaffinity(0))))


def _key_of(spec: EmulateSpec, p: EmulatedPoint) -> dict:
    return dict(experiment=spec.name, shape=p.shape, search=p.search, resolver=p.resolver, n=p.n, ranks=p.ranks,
                seed=p.seed, protocol=p.protocol, grid_rule=_grid_rule(p), fixed_blocks=p.fixed,
                concurrent=concurrency(spec, p), steps=p.steps)


def _done(stored: pd.DataFrame, spec: EmulateSpec, p: EmulatedPoint, repeat: int) -> tuple[bool, list[int]]:
    """(every sampled rank of the point's repeat is stored, the ranks stored)."""
    if not len(stored):
        return False, []
    m = np.ones(len(stored), dtype=bool)
    for k, v in dict(_key_of(spec, p), repeat=repeat).items():
        m &= stored[k].astype(str).values == str(v)
    mine = stored[m]
    if not len(mine):
        return False, []
    return len(mine) >= int(mine["sampled"].iloc[0]), sorted(int(r) for r in mine["rank"])


def _child_command(spec: EmulateSpec, point: EmulatedPoint, repeats, skip) -> list[str]:
    payload = {"kind": "emulate", "spec": {**asdict(spec), "points": []}, "point": asdict(point),
               "repeats": list(repeats), "skip": {str(k): v for k, v in skip.items()}}
    return [sys.executable, "-m", "dembench.bench.point", json.dumps(payload)]


def emulate(spec: EmulateSpec, force: bool = False, log=None, progress=None) -> pd.DataFrame:
    """Measure every sampled rank of every point of `spec` not already in spec.out (all with force), each
    point in a process of its own (killed after spec.timeout s); a rerun finishes an interrupted one.
    Returns this run's rows."""
    from .runner import run_child

    log = log or (lambda m: None)
    stored = pd.DataFrame() if force else _stored(spec.out)
    passes = [list(range(spec.repeats))] if not spec.interleave else [[r] for r in range(spec.repeats)]
    got = []
    total = len(passes) * len(spec.points)
    for k, repeats in enumerate(passes):
        for j, point in enumerate(spec.points):
            why = infeasible(point) if spec.infeasible == "record" else None
            if why is not None:
                if force or not _done(stored, spec, point, -1)[1]:
                    append_rows(spec.out, [dict(_key_of(spec, point), cg=point.cg, repeat=-1, rank=-1, emulated=True,
                                                status="infeasible", reason=why, sampled=0)],
                                EMULATED_COLUMNS, key=EMULATED_KEY)
                log(f"{point.label()}: infeasible, recorded ({why})")
                continue
            todo, skip = [], {}
            for r in repeats:
                complete, ranks = _done(stored, spec, point, r)
                if not complete:
                    todo.append(r)
                    skip[r] = ranks
            if not todo:
                log(f"{point.label()}: already measured, skipped")
            else:
                t0 = time.perf_counter()
                mine = []

                def on_row(row):
                    append_rows(spec.out, [row], EMULATED_COLUMNS, key=EMULATED_KEY)
                    mine.append(row)

                reason = run_child(_child_command(spec, point, todo, skip), spec.timeout, on_row, log)
                if reason is not None:
                    failed = dict(_key_of(spec, point), cg=point.cg, repeat=todo[0], rank=-1, emulated=True,
                                  status="failed", reason=reason, sampled=0)
                    append_rows(spec.out, [failed], EMULATED_COLUMNS, key=EMULATED_KEY)
                    log(f"{point.label()}: FAILED ({reason})")
                else:
                    log(f"{point.label()}: {len(mine)} ranks in {time.perf_counter() - t0:.1f} s")
                got += mine
            if progress:
                progress(k * len(spec.points) + j + 1, total, point.label())
    return pd.DataFrame(got, columns=EMULATED_COLUMNS)


# ---- the P-rank step ------------------------------------------------------------------------------------
SYSTEM_KEY = ["experiment", "shape", "search", "resolver", "n", "ranks", "seed", "protocol", "grid_rule",
              "fixed_blocks", "concurrent"]


def system_rows(rows: pd.DataFrame, per_node: int = 16) -> pd.DataFrame:
    """The P-rank step of every emulated point, each rank's step the least of its repeats (this machine has
    slow spells, during which a pair of ranks measured then runs up to ~1.8x slower in every phase; they only
    ever add time, and one of them during a repeat must not make that rank the run's slowest; the repeats'
    median is kept as t_compute_median): t_compute, the slowest sampled
    rank's step; t_step_<net>, the slowest rank's step plus its modelled refresh, plus the modelled allreduce,
    and t_comm_<net> its communication (modelled); imbalance_own, max / mean own rows (every rank, exact);
    imbalance_step, the slowest sampled rank's step over the mean rank step (every rank's for P <= SAMPLE_ALL,
    else the random ranks'); repeats, the fewest of any rank; speedup and efficiency against the series'
    fewest nodes (`base_nodes`: one node, `per_node` ranks, as the paper defines them, where the series has
    it; efficiency: speedup over the nodes' ratio)."""
    d = ok_rows(rows[rows["rank"] >= 0]) if len(rows) else rows
    if not len(d):
        return pd.DataFrame()
    d = d.assign(**{c: d[c].astype(str) for c in ("grid_rule", "fixed_blocks", "grid", "tiles")})
    timed = ["t_step", "t_halo_modelled_here", "t_halo_modelled_fdr"]
    ranks = d.groupby(SYSTEM_KEY + ["rank"]).agg(
        **{c: (c, "min") for c in timed}, t_step_median=("t_step", "median"), repeats=("t_step", "size"),
        sample=("sample", "first"),
        **{c: (c, "first") for c in ("grid", "tiles", "tile_n", "own_max", "own_mean", "halo_max", "halo_mean",
                                     "steps", "warmup", "t_reduction_modelled_here", "t_reduction_modelled_fdr")}
    ).reset_index()
    out = []
    for key, g in ranks.groupby(SYSTEM_KEY):
        row = dict(zip(SYSTEM_KEY, key))
        mean_from = g if int(g["ranks"].iloc[0]) <= SAMPLE_ALL else g[g["sample"] == "random"]
        row.update(cg=float(g["n"].iloc[0]) / float(g["ranks"].iloc[0]), grid=g["grid"].iloc[0],
                   tiles=g["tiles"].iloc[0], tile_n=int(g["tile_n"].iloc[0]), sampled=len(g),
                   repeats=int(g["repeats"].min()), t_compute=float(g["t_step"].max()),
                   t_compute_median=float(g["t_step_median"].max()),
                   own_max=float(g["own_max"].iloc[0]), halo_max=float(g["halo_max"].iloc[0]),
                   halo_mean=float(g["halo_mean"].iloc[0]),
                   imbalance_own=float(g["own_max"].iloc[0]) / float(g["own_mean"].iloc[0]),
                   imbalance_step=float(g["t_step"].max()) / float(mean_from["t_step"].mean()) if len(mean_from) else math.nan,
                   steps=int(g["steps"].iloc[0]), warmup=int(g["warmup"].iloc[0]))
        for net in ("here", "fdr"):
            per_rank = g["t_step"] + g[f"t_halo_modelled_{net}"]
            slow = int(np.argmax(per_rank.values))
            reduction = float(g[f"t_reduction_modelled_{net}"].iloc[0])
            row[f"t_step_{net}"] = float(per_rank.iloc[slow]) + reduction
            row[f"t_comm_{net}"] = float(g[f"t_halo_modelled_{net}"].iloc[slow]) + reduction
            row[f"overhead_pct_{net}"] = 100.0 * row[f"t_comm_{net}"] / row[f"t_step_{net}"]
        out.append(row)
    med = pd.DataFrame(out)
    med["nodes"] = med["ranks"] / per_node
    series = ["experiment", "shape", "search", "resolver", "n", "seed", "protocol", "grid_rule", "fixed_blocks",
              "concurrent"]
    fewest = med.groupby(series)["ranks"].transform("min")
    med["base_nodes"] = fewest / per_node
    for net in ("here", "fdr"):
        base = med[med["ranks"] == fewest].set_index(series)[f"t_step_{net}"]
        ref = med.set_index(series).index.map(lambda k: base.get(k, math.nan))
        med[f"speedup_{net}"] = np.asarray(ref, float) / med[f"t_step_{net}"]
        med[f"efficiency_{net}"] = med[f"speedup_{net}"] / (med["nodes"] / med["base_nodes"])
    return med.sort_values(SYSTEM_KEY).reset_index(drop=True)


def spec_from_flags(spec_path=None, shape=None, n=None, tile=None, tiles=None, ranks=None, nodes=None,
                    searches=None, resolvers=None, grid=None, steps=None, warmup=None, repeats=None, out=None,
                    experiment=None, weak=False) -> EmulateSpec:
    """The spec of `dembench emulate`'s flags: a spec file's, or one [[scale]] from --shape, --n or --tiles,
    --tile, --ranks or --nodes (SceneError, one line)."""
    data = load_toml(spec_path) if spec_path else {}
    if not spec_path:
        if shape is None:
            raise SceneError("--shape: missing (or give --spec)")
        scale = {"shape": shape, "tile": tile if tile is not None else 5000}
        for key, v in (("n", n), ("tiles", tiles), ("ranks", ranks), ("nodes", nodes), ("search", searches),
                       ("resolver", resolvers), ("steps", steps), ("warmup", warmup)):
            if v is not None:
                scale[key] = v
        if grid is not None:
            scale["grid"] = grid
        if weak:
            scale["weak"] = True
        if "ranks" not in scale and "nodes" not in scale:
            raise SceneError("--ranks: missing (or --nodes)")
        if not weak and "n" not in scale and "tiles" not in scale:
            scale["tiles"] = [1, 1]
        data["scale"] = [scale]
    for key, v in (("repeats", repeats), ("name", experiment), ("out", out)):
        if v is not None:
            data[key] = v
    if out is None and experiment is not None:
        from ..paths import study_csv

        data["out"] = str(study_csv("emulated_" + experiment.replace("-", "_")))
    return spec_from_dict(data, name=Path(spec_path).stem if spec_path else "emulated-adhoc")


def parse_tiles(value: str | None):
    """--tiles KXxKY (e.g. 20x10) as [kx, ky]; SceneError otherwise."""
    if value is None:
        return None
    try:
        tiles = [int(v) for v in value.lower().split("x")]
    except ValueError:
        tiles = []
    if len(tiles) != 2:
        raise SceneError(f"--tiles = {value!r}: must be KXxKY, e.g. 20x10")
    return tiles


def parse_grid(value: str | None):
    """--grid: "mpi", "least-halo" or PXxPYxPZ (e.g. 4x2x2); a list [px, py, pz] for the latter."""
    if value is None or value in GRID_RULES:
        return value
    try:
        dims = [int(v) for v in value.lower().split("x")]
    except ValueError:
        dims = []
    if len(dims) != 3:
        raise SceneError(f"--grid = {value!r}: allowed: {', '.join(GRID_RULES)} or PXxPYxPZ (e.g. 4x2x2)")
    return dims


def plan(spec: EmulateSpec) -> list[str]:
    """Every point checked before any work (check_points: a line each) and the communication calibration
    read (comm_row); a point that cannot run, or no calibration, raises InputError in one line."""
    from ..validate import InputError

    try:
        lines = check_points(spec)
        comm_row(spec.comm)
    except ValueError as exc:
        raise exc if isinstance(exc, InputError) else InputError(str(exc)) from None
    return lines


def outcome(spec: EmulateSpec) -> tuple[str, list[str], str | None]:
    """(the emulated P-rank steps of the spec's experiment as a table, or "", one line per failed point, the
    error to end on or None), from the rows in spec.out."""
    rows = read_rows(spec.out)
    system = system_rows(rows[rows["experiment"] == spec.name]) if len(rows) else rows
    table = ""
    if len(system):
        cols = ["shape", "search", "resolver", "n", "ranks", "grid", "t_compute", "t_step_here", "t_step_fdr",
                "imbalance_own", "imbalance_step"]
        table = ("emulated P-rank steps (s; communication modelled):\n"
                 + system[cols].to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    failed = rows[rows["status"] == "failed"] if len(rows) else rows
    lines = [f"failed: {r['shape']} n={r['n']} ranks={r['ranks']} {r['search']} {r['resolver']}: {r['reason']}"
             for _, r in failed.iterrows()]
    return table, lines, (f"{len(failed)} points failed (stored in {spec.out}; a rerun tries them again)"
                          if len(failed) else None)

"""`dembench model` as a function: read the measured studies and the communication calibration, predict the
spec's scales and every measured multi-rank point, write both CSVs."""
from __future__ import annotations

from pathlib import Path

import pandas as pd

from ..config import REQUIRED, SceneError, _Table, load_toml
from ..io.meta import metadata
from ..io.atomic import atomic_write_text
from ..io.store import ResultsError, ok_rows, read_rows, read_sweep_rows
from .comm import CommModel
from .compute import ComputeTable
from .predict import measured_jitter
from .scales import MODEL_COLUMNS, REFERENCE_N, bed_geometry, crossovers, leave_one_cg_out, scale_rows, validation_rows

STUDIES = ("paper_serial", "parallel_strong", "parallel_weak")


def load_inputs(spec_path, src, comm_path=None) -> tuple[dict, pd.DataFrame, CommModel]:
    """(spec, the measured rows of the three studies, the communication model) from the results folder
    `src` and the calibration `comm_path` (default src/comm.csv); ResultsError or SceneError, one line, when a
    file is missing or malformed."""
    src = Path(src)
    comm_path = Path(comm_path) if comm_path else src / "comm.csv"
    spec = model_spec(load_toml(spec_path))
    missing = [str(src / f"{n}.csv") for n in STUDIES if not (src / f"{n}.csv").exists()]
    missing += [str(comm_path)] if not comm_path.exists() else []
    if missing:
        raise ResultsError(f"no {', '.join(missing)} (the measured tables: `make tables`, `make "
                           "parallel`; comm.csv: `mpiexec -n 2 python -m dembench.model.calibrate`)")
    measured = pd.concat([read_sweep_rows(src / f"{name}.csv") for name in STUDIES], ignore_index=True)
    try:
        comm = CommModel.from_row(read_rows(comm_path).iloc[-1])
    except (KeyError, IndexError) as exc:
        raise ResultsError(f"{comm_path}: not a communication calibration ({exc})") from None
    return spec, measured, comm


def model_spec(data: dict) -> dict:
    """The model's scales validated (SceneError, one line naming the field): n and nodes non-empty lists of
    positive integers, ranks_per_node >= 1, series non-empty [shape, resolver] pairs the engine has,
    searches among brute and cells, measured_n and measured_ranks as the measured study's."""
    from ..paper import SHAPES
    from ..shapes import RESOLVERS
    from ..validate import MAX_BODIES, MAX_RANKS

    def ints(key, lo, hi):
        v = t.raw(key)
        if (not isinstance(v, list) or not v or
                not all(isinstance(c, int) and not isinstance(c, bool) and lo <= c <= hi for c in v)):
            raise SceneError(f"{key} = {v!r}: must be a non-empty list of integers in [{lo}, {hi:,}]")
        return v

    t = _Table(data, "")
    series = t.raw("series")
    if (not isinstance(series, list) or not series or not all(
            isinstance(x, list) and len(x) == 2 and x[0] in SHAPES and x[1] in RESOLVERS for x in series)):
        raise SceneError(f"series = {series!r}: must be a non-empty list of [shape, resolver] pairs (shapes: "
                         f"{', '.join(SHAPES)}; resolvers: {', '.join(RESOLVERS)})")
    searches = t.raw("searches")
    if not isinstance(searches, list) or not searches or not all(s in ("brute", "cells") for s in searches):
        raise SceneError(f"searches = {searches!r}: must be a non-empty list from brute, cells")
    spec = {"n": ints("n", 2, MAX_BODIES), "nodes": ints("nodes", 1, 10 ** 6),
            "ranks_per_node": t.number("ranks_per_node", REQUIRED, lo=1, hi=MAX_RANKS, integer=True),
            "series": series, "searches": searches,
            "measured_n": t.number("measured_n", REQUIRED, lo=2, hi=MAX_BODIES, integer=True),
            "measured_ranks": ints("measured_ranks", 1, MAX_RANKS)}
    t.finish()
    return spec


def beds_needed(spec: dict, measured: pd.DataFrame) -> list[tuple]:
    """(shape, n, seed) of every bed the model reads: the reference bed of each series, and each measured
    multi-rank point's."""
    points = ok_rows(measured[measured["ranks"] > 1]).drop_duplicates(["shape", "n"])
    return ([(shape, REFERENCE_N, 1) for shape, _ in spec["series"]]
            + [(r.shape, int(r.n), 1) for r in points.itertuples()])


def run_model(spec: dict, measured: pd.DataFrame, comm: CommModel, out, validation, loo=None) -> tuple:
    """Predict the spec's scales and beside every measured multi-rank point; both CSVs written atomically, and
    with `loo` the leave-one-CG-out test (scales.leave_one_cg_out). Returns (predictions, validation rows, the
    measured rank jitter, crossovers) as DataFrames and a float."""
    table = ComputeTable.from_rows(measured)
    jitter = measured_jitter(measured, comm.allreduce)
    meta = metadata()
    rows = []
    per_node = int(spec["ranks_per_node"])
    ranks = [per_node * k for k in spec["nodes"]]
    for shape, resolver in spec["series"]:
        geometry = bed_geometry(shape)
        for search in spec["searches"]:
            rows += scale_rows(table, comm, shape, resolver, search, spec["n"], ranks, per_node, geometry, jitter)
            rows += scale_rows(table, comm, shape, resolver, search, [spec["measured_n"]], spec["measured_ranks"],
                               per_node, geometry, jitter)
    frame = pd.DataFrame(rows, columns=MODEL_COLUMNS).assign(**meta)
    atomic_write_text(out, frame.to_csv(index=False))
    check = pd.DataFrame(validation_rows(table, comm, measured, jitter)).assign(**meta)
    atomic_write_text(validation, check.to_csv(index=False))
    if loo is not None:
        atomic_write_text(loo, pd.DataFrame(leave_one_cg_out(measured, comm)).assign(**meta).to_csv(index=False))
    return frame, check, jitter, crossovers(frame)


def model_command(spec_path="experiments/model.toml", src=None, comm=None, out=None, validation=None, loo=None,
                  log=print) -> list[str]:
    """`dembench model`, callable with its option names: every output checked first (no input replaced, none
    of another kind replaced, writable), the inputs read (load_inputs), the beds it needs announced through
    `log`, the model run (run_model); returns the lines it ends with (predictions, the validation's largest
    error, the measured jitter, the crossovers). Defaults: src the committed results/, comm comm.csv where
    `make model` calibrated it, out paths.model_csv(), validation and loo beside it."""
    from .. import paths
    from ..bench.beds import to_deposit
    from ..io.outputs import guard, guard_kind, require_writable

    src = src or str(paths.REFERENCE)
    comm = comm or (str(paths.comm_csv()) if paths.comm_csv().is_file() else None)
    out = out or str(paths.model_csv())
    validation = validation or str(Path(out).with_name("model_validation.csv"))
    loo = loo or str(Path(validation).with_name("model_loo.csv"))
    guard({"--out": out, "--validation": validation, "--loo": loo},
          {"--spec": spec_path, "--comm": comm, "--from": [Path(src) / f"{n}.csv" for n in STUDIES]})
    guard_kind("--out", out, tuple(MODEL_COLUMNS), "model predictions")
    guard_kind("--validation", validation, ("t_measured", "t_model"), "the model's validation")
    guard_kind("--loo", loo, ("t_measured", "t_model"), "the model's leave-one-CG-out test")
    for path, what in ((out, "--out"), (validation, "--validation"), (loo, "--loo")):
        require_writable(path, what)
    try:
        spec, measured, comm_model = load_inputs(spec_path, src, comm)
    except (SceneError, ResultsError) as exc:
        raise type(exc)(f"model: {exc}") from None
    needed = beds_needed(spec, measured)
    beds_first = to_deposit(needed)
    log(f"model: {len(spec['series'])} series at {len(spec['n'])} sizes, and beside the measured multi-rank "
        f"points on {len(needed) - len(spec['series'])} beds"
        + (f"; first {len(beds_first)} beds to deposit (not shipped, not cached): {'; '.join(beds_first)}"
           if beds_first else ""))
    frame, check, jitter, found = run_model(spec, measured, comm_model, out, validation, loo)
    per_node = int(spec["ranks_per_node"])
    lines = [f"{len(frame)} predictions -> {out}; {len(check)} measured points beside the model -> {validation} "
             f"(largest error {100 * check['error'].abs().max():.1f}%); rank jitter {100 * jitter:.2g}% (measured)"]
    for _, c in found.iterrows():
        where = (f"brute faster from {int(c['ranks'])} ranks ({c['ranks'] / per_node:g} nodes, CG {c['cg']:.0f})"
                 if c["ranks"] == c["ranks"] else "cells faster at every rank count")
        lines.append(f"  {c['shape']} ({c['resolver']}), n = {int(c['n']):,}: {where}")
    return lines

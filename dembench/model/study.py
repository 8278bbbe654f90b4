"""`dembench model` as a function: read the measured studies and the communication calibration, predict the
spec's scales and every measured multi-rank point, write both CSVs."""
from __future__ import annotations

from pathlib import Path

import pandas as pd

from ..config import load_toml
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
    spec = load_toml(spec_path)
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

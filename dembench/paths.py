"""Every location dembench reads or writes, in one place.

Two folders, never confused:
- the **reference**, REFERENCE = CHECKOUT/results: the committed studies (REFERENCE_STUDIES), their tables,
  figures and RESULTS.md. Only the targets that define them write there (`make tables`, `make parallel`,
  `make emulate`, ..., `make reproduce REPRO=results`): each sets $DEMBENCH_RESULTS=results.
- the **runs folder**, results_dir(): where any other command writes, `--results DIR`, else
  $DEMBENCH_RESULTS, else ./runs. A user's sweep, model or table lands there; a file a command reads and
  finds neither given nor there is read from the reference (reference_csv).
"""
from __future__ import annotations

import os
from pathlib import Path

CHECKOUT = Path(__file__).resolve().parents[1]
REFERENCE = CHECKOUT / "results"
RUNS = "runs"
# the study whose CSV defines each table
TABLE_STUDY = {**dict.fromkeys((1, 2, 3, 4, 5), "paper_serial"), 6: "parallel_strong", 7: "parallel_weak"}
# The committed studies the report reads, and only these (a CSV beside them is not read: a test checks that
# every committed results/*.csv is named here). emulated_*: the emulation's rows, read only by its accessors.
REFERENCE_STUDIES = (
    "paper_serial", "paper_protocol", "verlet_sweep", "parallel_strong", "parallel_weak",
    "parallel_weak_replicated", "parallel_strong_seeds", "parallel_strong_20000_seeds", "comm", "model", "model_validation", "model_loo",
    "search_bench", "resolver_cost", "resolver_cost_octant_pairs", "resolver_accuracy", "timestep", "skin",
    "resting", "bed_stability", "impact", "energy_drift", "representation", "hertz_radius_life",
    "hertz_radius_energy", "threshold_bed", "peer_liggghts", "peer_ellipsoid", "reliability",
    "reliability_before", "paper_code_beds", "emulate_check", "emulate_check_measured", "cache_study", "drift", "emulated_check", "emulated_scale", "emulated_sharing",
    "step_before_after", "memory", "resolver_accuracy_superquadric", "resolver_cost_superquadric", "peer_blocky")


def results_dir(given=None) -> Path:
    """The folder a command writes: `given`, else $DEMBENCH_RESULTS, else ./runs (never the reference unless
    asked for by name)."""
    return Path(given or os.environ.get("DEMBENCH_RESULTS") or RUNS)


def study_csv(name: str, results=None) -> Path:
    """The CSV a study or sweep `name` (paper_serial, parallel_strong, adhoc, ...) writes."""
    return results_dir(results) / f"{name}.csv"


def tables_dir(results=None) -> Path:
    """The folder the tables are written to: results_dir(results)/tables."""
    return results_dir(results) / "tables"


def figures_dir(results=None) -> Path:
    """The folder the figures are written to: results_dir(results)/figures."""
    return results_dir(results) / "figures"


def model_csv(results=None) -> Path:
    """The performance model's predictions (`dembench model`)."""
    return results_dir(results) / "model.csv"


def validation_csv(results=None) -> Path:
    """The model beside every measured multi-rank point."""
    return results_dir(results) / "model_validation.csv"


def comm_csv(results=None) -> Path:
    """The communication calibration (python -m dembench.model.calibrate)."""
    return results_dir(results) / "comm.csv"


def baseline(results=None) -> Path:
    """The bands of `dembench check` that `--update` writes."""
    return results_dir(results) / "baseline" / "ratios.toml"


def reference_baseline() -> Path:
    """The bands `dembench check` reads: the runs folder's where `check --update` wrote some, else the
    reference's."""
    own = baseline()
    return own if own.is_file() else REFERENCE / "baseline" / "ratios.toml"


def reference_csv(name: str) -> Path | None:
    """A CSV to read: in the runs folder (a user's own), else the reference's; None if neither."""
    for folder in (results_dir(), REFERENCE):
        if (folder / name).is_file():
            return folder / name
    return None


def reference_studies(folder: Path) -> list[Path]:
    """The committed studies' CSVs under `folder` (a reference-like folder), by name."""
    return [folder / f"{name}.csv" for name in sorted(REFERENCE_STUDIES) if (folder / f"{name}.csv").is_file()]

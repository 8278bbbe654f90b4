"""Every location under the results folder, in one place. The results folder a command reads and writes is
$DEMBENCH_RESULTS, or ./results; the committed reference results of the checkout dembench runs from are
CHECKOUT/results (for estimates made anywhere)."""
from __future__ import annotations

import os
from pathlib import Path

CHECKOUT = Path(__file__).resolve().parents[1]
# the study whose CSV defines each table
TABLE_STUDY = {**dict.fromkeys((1, 2, 3, 4, 5), "paper_serial"), 6: "parallel_strong", 7: "parallel_weak"}


def results_dir(given=None) -> Path:
    """The results folder: `given`, else $DEMBENCH_RESULTS, else ./results."""
    return Path(given or os.environ.get("DEMBENCH_RESULTS") or "results")


def study_csv(name: str, results=None) -> Path:
    """The CSV of a study or sweep `name` (paper_serial, parallel_strong, adhoc, ...)."""
    return results_dir(results) / f"{name}.csv"


def tables_dir(results=None) -> Path:
    return results_dir(results) / "tables"


def figures_dir(results=None) -> Path:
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
    """The bands of `dembench check`."""
    return results_dir(results) / "baseline" / "ratios.toml"


def reference_csv(name: str) -> Path | None:
    """A committed study's CSV: in the results folder, else in the checkout's results/; None if neither."""
    for folder in (results_dir(), CHECKOUT / "results"):
        if (folder / name).is_file():
            return folder / name
    return None

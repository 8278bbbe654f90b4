"""Where results live: the results folder a command reads and writes ($DEMBENCH_RESULTS, or ./results), and
the committed reference results of the checkout dembench runs from (for estimates made anywhere)."""
from __future__ import annotations

import os
from pathlib import Path

CHECKOUT = Path(__file__).resolve().parents[1]


def results_dir(given=None) -> Path:
    """The results folder: `given`, else $DEMBENCH_RESULTS, else ./results."""
    return Path(given or os.environ.get("DEMBENCH_RESULTS") or "results")


def reference_csv(name: str) -> Path | None:
    """A committed study's CSV: in the results folder, else in the checkout's results/; None if neither."""
    for folder in (results_dir(), CHECKOUT / "results"):
        if (folder / name).is_file():
            return folder / name
    return None

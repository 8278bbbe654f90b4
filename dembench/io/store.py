"""The sweep result store: a CSV file of rows, rewritten atomically (temporary file + rename) on every
append under an exclusive lock, so an interrupted sweep never leaves a half-written file, never loses a
finished row, and two sweeps appending to one file both keep theirs."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from ..validate import InputError
from .atomic import atomic_write_text, locked

__all__ = ["ResultsError", "append_rows", "measured_rows", "ok_rows", "read_rows", "read_sweep_rows", "update_rows"]

# what a file must hold to be read as sweep rows (a table or the model is built from them)
SWEEP_COLUMNS = ("shape", "search", "resolver", "cg", "t_step")
MODEL_ONLY = ("t_compute", "t_wait", "kappa")      # the model's predictions have these (model/scales.py)
SWEEP_NUMBERS = ("n", "ranks", "cg", "steps", "t_neighbor", "t_resolution", "t_force", "t_integrate", "t_comm",
                 "t_step", "nsf", "pairs", "contacts")


class ResultsError(InputError):
    """A results file cannot be read as the rows asked for (message: one line naming the file)."""


def ok_rows(rows: pd.DataFrame) -> pd.DataFrame:
    """The rows that measured (or predicted) something: status "ok", or no status (older rows)."""
    if "status" not in rows.columns:
        return rows
    return rows[rows["status"].fillna("ok") == "ok"]


def measured_rows(rows: pd.DataFrame) -> pd.DataFrame:
    """The rows that were measured, not emulated (bench/emulate.py rows carry emulated = true)."""
    if "emulated" not in rows.columns or not len(rows):
        return rows
    flag = rows["emulated"].astype(str).str.lower().isin(("true", "1", "1.0"))
    return rows[~flag.values]


def read_rows(path) -> pd.DataFrame:
    """The CSV's rows (empty when the file is missing or empty); ResultsError when it is not a CSV. What the
    rows must hold is checked by their reader (check_sweep_frame for sweep rows)."""
    path = Path(path)
    if not path.exists() or path.stat().st_size == 0:
        return pd.DataFrame()
    try:
        with open(path, "rb") as fh:
            head = fh.read(65536)
        if b"\x00" in head:
            raise ResultsError(f"{path}: not a CSV file of result rows (binary)")
        return pd.read_csv(path)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise ResultsError(f"{path}: not a CSV file of result rows ({' '.join(str(exc).split())[:100]})") from None


TIMES = ("t_neighbor", "t_resolution", "t_force", "t_integrate", "t_comm", "t_step")     # s, >= 0


def check_sweep_frame(frame, where="rows") -> pd.DataFrame:
    """`frame` if it holds sweep rows as a table reads them, else ResultsError naming `where`, the column
    and the row: a DataFrame with the sweep columns, its timings and counts numbers, every time finite and
    >= 0 (s), NSF in [0, 1] (empty cells, a failed point's, are allowed)."""
    if not isinstance(frame, pd.DataFrame):
        raise ResultsError(f"{where}: must be a pandas DataFrame of sweep rows (got {type(frame).__name__})")
    missing = [c for c in SWEEP_COLUMNS if c not in frame.columns]
    if missing and len(frame.columns):
        raise ResultsError(f"{where}: not sweep rows (no column {missing[0]}; a sweep's CSV has "
                           f"{', '.join(SWEEP_COLUMNS)}, ...)")
    if all(c in frame.columns for c in MODEL_ONLY):
        raise ResultsError(f"{where}: the performance model's predictions (columns {', '.join(MODEL_ONLY)}), not "
                           "measured sweep rows")
    for c in SWEEP_NUMBERS:
        if c not in frame.columns:
            continue
        values = pd.to_numeric(frame[c], errors="coerce")
        text = (values.isna() & frame[c].notna()).values
        if text.any():
            k = int(text.argmax())
            raise ResultsError(f"{where}: column {c} holds a non-number ({frame[c].iloc[k]!r} in row {k + 1})")
        lo, hi = (0.0, 1.0) if c == "nsf" else (0.0, float("inf"))
        bad = values.notna() & ~((values >= lo) & (values <= hi) & np.isfinite(values))
        if bad.any():
            k = int(bad.values.argmax())
            what = "a fraction in [0, 1]" if c == "nsf" else ("a finite time >= 0 (s)" if c in TIMES
                                                                  else "a finite number >= 0")
            raise ResultsError(f"{where}: column {c} holds {frame[c].iloc[k]!r} in row {k + 1}: must be {what}")
    return frame


def read_sweep_rows(path) -> pd.DataFrame:
    """read_rows with the sweep columns required and their timings and counts numeric and in range
    (check_sweep_frame): measured rows only (an emulated row, bench/emulate.py, is never read as a
    measurement)."""
    return measured_rows(check_sweep_frame(read_rows(path), str(path)))


def append_rows(path, rows: list[dict], columns: list[str], key: list[str] | None = None):
    """Append rows (dicts with at least `columns`) to the CSV at path, atomically and under its lock; with
    `key` (column names), stored rows with the same key values as a new row are replaced by it."""
    new = pd.DataFrame(rows)

    def merge(old):
        if key and len(old):
            new_keys = set(map(tuple, new[key].astype(str).values.tolist()))
            old = old[[k not in new_keys for k in map(tuple, old[key].astype(str).values.tolist())]]
        both = pd.concat([old, new], ignore_index=True) if len(old) else new
        return both.reindex(columns=list(columns) + [c for c in both.columns if c not in columns])

    update_rows(path, merge)


def update_rows(path, change):
    """Rewrite the CSV at path as change(stored rows) -> rows, atomically, holding its lock across the read
    and the write (no other writer's rows are lost in between)."""
    with locked(path):
        atomic_write_text(path, change(read_rows(path)).to_csv(index=False))

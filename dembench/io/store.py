"""The sweep result store: a CSV file of rows, rewritten atomically (temporary file + rename) on every
append under an exclusive lock, so an interrupted sweep never leaves a half-written file, never loses a
finished row, and two sweeps appending to one file both keep theirs."""
from __future__ import annotations

from pathlib import Path

import pandas as pd

from .atomic import atomic_write_text, locked

__all__ = ["append_rows", "atomic_write_text", "read_rows", "update_rows"]


def read_rows(path) -> pd.DataFrame:
    path = Path(path)
    if not path.exists() or path.stat().st_size == 0:
        return pd.DataFrame()
    return pd.read_csv(path)


def append_rows(path, rows: list[dict], columns: list[str], key: list[str] | None = None):
    """Append rows (dicts with at least `columns`) to the CSV at path, atomically and under its lock; with
    `key` (column names), stored rows with the same key values as a new row are replaced by it."""
    new = pd.DataFrame(rows)

    def merge(old):
        if key and len(old):
            new_keys = set(map(tuple, new[key].astype(str).values.tolist()))
            old = old[[k not in new_keys for k in map(tuple, old[key].astype(str).values.tolist())]]
        both = pd.concat([old, new], ignore_index=True) if len(old) else new
        return both[[c for c in columns if c in both.columns] + [c for c in both.columns if c not in columns]]

    update_rows(path, merge)


def update_rows(path, change):
    """Rewrite the CSV at path as change(stored rows) -> rows, atomically, holding its lock across the read
    and the write (no other writer's rows are lost in between)."""
    with locked(path):
        atomic_write_text(path, change(read_rows(path)).to_csv(index=False))

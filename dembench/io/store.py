"""The sweep result store: a CSV file of rows, rewritten atomically (temporary file + rename) on every
append, so an interrupted sweep never leaves a half-written file and never loses a finished row."""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

import pandas as pd


def atomic_write_text(path, text: str):
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def read_rows(path) -> pd.DataFrame:
    path = Path(path)
    if not path.exists() or path.stat().st_size == 0:
        return pd.DataFrame()
    return pd.read_csv(path)


def append_rows(path, rows: list[dict], columns: list[str], key: list[str] | None = None):
    """Append rows (dicts with at least `columns`) to the CSV at path, atomically; with `key` (column
    names), stored rows with the same key values as a new row are replaced by it."""
    old = read_rows(path)
    new = pd.DataFrame(rows)
    if key and len(old):
        new_keys = set(map(tuple, new[key].astype(str).values.tolist()))
        old = old[[k not in new_keys for k in map(tuple, old[key].astype(str).values.tolist())]]
    both = pd.concat([old, new], ignore_index=True) if len(old) else new
    order = [c for c in columns if c in both.columns] + [c for c in both.columns if c not in columns]
    atomic_write_text(path, both[order].to_csv(index=False))

"""Between-sitting drift (issue 32, item 2): how far one point's median step time moves from one sitting to
another on the same machine, from results/drift.csv (make drift: a fixed subset of the serial points, each
sitting an invocation of its own). A sitting is one invocation of a study command on one machine (io/meta
sitting); rows written before sittings were recorded stand for theirs by host, CPU and commit (`sitting_of`).
"""
from __future__ import annotations

from functools import cached_property, lru_cache
from pathlib import Path

import pandas as pd

POINT = ["shape", "resolver", "search", "cg"]


def sitting_of(rows: pd.DataFrame) -> pd.Series:
    """Each row's sitting: the recorded one, else 'unrecorded: HOST / CPU @ GIT' (rows from before sittings were
    recorded; one such label may hold several sittings of one commit)."""
    legacy = pd.Series("unrecorded", index=rows.index)
    for column, sep in (("host", ": "), ("cpu", " / "), ("git", " @ ")):
        if column in rows.columns:
            legacy = legacy + sep + rows[column].astype(str)
    if "sitting" not in rows.columns:
        return legacy
    recorded = rows["sitting"]
    return recorded.where(recorded.notna() & (recorded.astype(str) != ""), legacy).astype(str)


class Drift:
    """results/drift.csv: per point and sitting the median step; per point the largest over the smallest
    sitting median (its drift factor)."""

    def __init__(self, path: Path):
        self.path = Path(path)

    @cached_property
    def rows(self) -> pd.DataFrame:
        """The file's ok rows, each with its sitting (sitting_of); none when the file does not exist."""
        from ..io.store import ok_rows, read_rows

        rows = ok_rows(read_rows(self.path)) if self.path.is_file() else pd.DataFrame(columns=POINT + ["t_step"])
        return rows.assign(sitting=sitting_of(rows)) if len(rows) else rows.assign(sitting=[])

    @cached_property
    def medians(self) -> pd.DataFrame:
        """(point x sitting) median step time, s."""
        return self.rows.groupby(POINT + ["sitting"])["t_step"].median().unstack("sitting")

    def sittings(self) -> list[str]:
        """The rows' sittings, sorted."""
        return sorted(self.rows["sitting"].unique())

    def factors(self) -> pd.Series:
        """Per point, the largest sitting median over the smallest (1 with one sitting)."""
        m = self.medians
        return m.max(axis=1) / m.min(axis=1)

    @property
    def factor(self) -> float:
        """The largest drift factor over the points: what an interval comparing rows of two sittings is widened
        by (1.0 while fewer than two sittings are recorded)."""
        f = self.factors()
        return float(f.max()) if len(self.sittings()) > 1 and len(f) else 1.0

    def gaps_minutes(self) -> list[float]:
        """Minutes between consecutive sittings' first rows."""
        t = pd.to_datetime(self.rows.groupby("sitting")["timestamp"].min()).sort_values()
        return [float(x) for x in (t.diff().dropna().dt.total_seconds() / 60).tolist()]

    def words(self) -> str:
        """The drift in words: the sittings, how many minutes apart, and the largest and the median drift factor
        over the points (with fewer than two sittings: none measured yet)."""
        n = len(self.sittings())
        if n < 2:
            return f"{n} sitting so far: no drift measured yet"
        f = self.factors()
        gaps = self.gaps_minutes()
        apart = f"{min(gaps):.0f}" if round(min(gaps)) == round(max(gaps)) else f"{min(gaps):.0f}–{max(gaps):.0f}"
        return (f"{n} sittings ({', '.join(s.split('/')[0] for s in self.sittings())}; {apart} min apart), {len(f)} "
                "points: a point's sitting medians lie up to "
                f"{f.max():.2f}× apart (median over points {f.median():.2f}×)")


@lru_cache(maxsize=4)
def measured_factor(path: str) -> float:
    """Drift(path).factor, read once."""
    return Drift(Path(path)).factor

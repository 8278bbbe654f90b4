"""The accessor every study's text builds on: a result CSV read once (its measured rows), filtered by column
values, its medians, spans and provenance in words, for the placeholders of results/RESULTS.in.md."""
from __future__ import annotations

from functools import cached_property
from pathlib import Path

import numpy as np
import pandas as pd

from ..io.store import ok_rows
from . import words
from .formats import commits, from_reason, span


class Csv:
    """The ok rows of one result CSV, read when first used."""

    def __init__(self, path: Path):
        self.path = path

    @cached_property
    def rows(self) -> pd.DataFrame:
        """The file's ok rows (io.store.ok_rows); FileNotFoundError when it does not exist."""
        if not self.path.exists():
            raise FileNotFoundError(f"{self.path} does not exist")
        return ok_rows(pd.read_csv(self.path))

    def _matching(self, rows: pd.DataFrame, match: dict) -> pd.DataFrame:
        # one mask over the matched columns, then one take: the text asks ~1,000 of these of wide frames
        mask = np.ones(len(rows), dtype=bool)
        for k, v in match.items():
            mask &= (rows[k] == v).to_numpy()
        if not mask.any():
            raise KeyError(f"{self.path.name}: no rows with {match}")
        return rows[mask]

    def provenance(self) -> str:
        """Where the rows were measured (report.tables.provenance)."""
        from .tables import provenance

        return provenance(self.rows)

    def where(self, **match) -> pd.DataFrame:
        """The ok rows whose columns equal `match` (column=value), at least one."""
        return self._matching(self.rows, match)

    def one(self, column: str, **match):
        """The value of `column` in the one row matching (the median when several match)."""
        v = self.where(**match)[column]
        return v.iloc[0] if len(v) == 1 else float(v.median())

    @cached_property
    def every(self) -> pd.DataFrame:
        """Every row, whatever its status (the runs a guard stopped included)."""
        return pd.read_csv(self.path)

    def where_any(self, **match) -> pd.DataFrame:
        """The rows of any status whose columns equal `match`, at least one."""
        return self._matching(self.every, match)

    def row(self, **match) -> pd.Series:
        """The first row of any status matching (the one row of a point measured once)."""
        return self.where_any(**match).iloc[0]

    def reason(self, field: str, **match) -> float:
        """A number from the reason of the one stopped row matching (from_reason's fields)."""
        return from_reason(self.where_any(**match)["reason"].iloc[0], field)

    def span(self, column: str, **match) -> tuple[float, float]:
        """(min, max) of `column` over the ok rows matching."""
        return span(self.where(**match)[column])

    def ratio_of(self, col: str, a: dict, b: dict) -> tuple[float, float, float]:
        """(ratio, lo, hi): `col`'s median over the rows matching `a` over the rows matching `b`, and the 95%
        interval of that ratio (report/intervals.ratio_interval)."""
        from .intervals import ratio_interval

        return ratio_interval(self.where(**a), self.where(**b), col)

    def compare(self, col: str, a: dict, b: dict, above: str = "above", below: str = "below",
                level: str = "not told apart from") -> str:
        """The word for `col`'s median over the rows matching `a` against the rows matching `b` (docs/words.md):
        `above` when the 95% interval of their ratio (report/intervals.ratio_interval) excludes 1 from above,
        `below` from below, else `level`."""
        _, lo, hi = self.ratio_of(col, a, b)
        s = words.side(lo, hi)
        return above if s == "above" else below if s == "below" else level

    def all_say(self, col: str, pairs, want: str) -> str:
        """For comparisons (a, b) of `col` (compare's): "every" when each one's interval says `want` ("above" or
        "below"), "not every" when one says the other side, else "unresolved"."""
        said = [self.compare(col, a, b) for a, b in pairs]
        return ("every" if all(w == want for w in said) else
                "not every" if any(w in ("above", "below") and w != want for w in said) else "unresolved")

    @property
    def commits(self) -> str:
        """The commits the ok rows were measured at, in words (commits)."""
        return commits(self.rows)

    @property
    def machines(self) -> str:
        """The machines the ok rows were measured on, in words: host and CPU of each (host, cpu) pair."""
        m = self.rows[["host", "cpu"]].drop_duplicates()
        return "; ".join(f"host `{h}`, {c}" for h, c in m.itertuples(index=False))

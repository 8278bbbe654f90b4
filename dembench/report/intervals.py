"""Bootstrap 95% intervals for the ratios the findings rest on (brute / cells at a CG, one shape's time over
another's): a ratio of medians, its spread from resampling what was measured.

Rows are grouped by bed seed when they carry one (`seed`): each resample draws seeds with replacement, then
repeats within each drawn seed (a two-level bootstrap, so a spread between beds counts as well as the
spread between repeats on one bed). With one seed it is the repeats' bootstrap alone, which understates
the spread between beds: say so beside it.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

RESAMPLES = 4000
LEVEL = 0.95


def _draws(rows: pd.DataFrame, value: str, rng, resamples: int) -> np.ndarray:
    """(resamples,) medians of `value` over two-level bootstrap resamples of rows (seeds, then repeats)."""
    groups = [g[value].to_numpy(float) for _, g in rows.groupby("seed")] if "seed" in rows.columns \
        else [rows[value].to_numpy(float)]
    k = len(groups)
    picked = rng.integers(0, k, (resamples, k))                     # seeds drawn
    if len({len(g) for g in groups}) == 1:                          # equal repeats: all resamples at once
        m = len(groups[0])
        data = np.stack(groups)                                     # (k, m)
        within = rng.integers(0, m, (resamples, k, m))              # repeats drawn within each drawn seed
        return np.median(data[picked[:, :, None], within].reshape(resamples, k * m), axis=1)
    out = np.empty(resamples)
    for r in range(resamples):
        sample = np.concatenate([g[rng.integers(0, len(g), len(g))] for g in (groups[p] for p in picked[r])])
        out[r] = np.median(sample)
    return out


def ratio_interval(a: pd.DataFrame, b: pd.DataFrame, value: str = "t_step", seed: int = 0,
                   resamples: int = RESAMPLES) -> tuple[float, float, float]:
    """(median(a) / median(b), lo, hi): the ratio of the medians of `value` over rows a and b and its
    bootstrap 95% percentile interval (a and b resampled independently; fixed seed: the same rows give the
    same interval)."""
    if a.empty or b.empty:
        raise ValueError("a ratio of no rows")
    rng = np.random.default_rng(seed)
    ra = _draws(a, value, rng, resamples)
    rb = _draws(b, value, rng, resamples)
    ratios = ra / rb
    tail = 100.0 * (1.0 - LEVEL) / 2.0
    lo, hi = np.percentile(ratios, [tail, 100.0 - tail])
    return float(a[value].median() / b[value].median()), float(lo), float(hi)


def verdict(lo: float, hi: float, against: float = 1.0) -> str:
    """'above' / 'below' when the interval [lo, hi] excludes `against` on that side, else 'level'."""
    return "above" if lo > against else "below" if hi < against else "level"

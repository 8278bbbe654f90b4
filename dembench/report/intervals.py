"""Bootstrap 95% intervals for the ratios the findings rest on (brute / cells at a CG, one shape's time over
another's): a ratio of medians, its spread from resampling what was measured.

Rows are grouped by bed seed when they carry one (`seed`): each resample draws seeds with replacement, the
same seeds for both sides of the ratio (brute and cells ran on the same beds, so the beds' effect cancels in
it as in the measurement), then repeats within each drawn seed on each side. With one seed it is the
repeats' bootstrap alone, which understates the spread between beds: say so beside it. With fewer than
MIN_SAMPLES rows a side a percentile interval means nothing (with 3, the resampled median is the minimum
over a quarter of the time): the interval is then the min-max envelope of the ratio, and `kind` says so.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

RESAMPLES = 4000
LEVEL = 0.95
MIN_SAMPLES = 5


def _groups(rows: pd.DataFrame, value: str) -> dict:
    return ({s: g[value].to_numpy(float) for s, g in rows.groupby("seed")} if "seed" in rows.columns
            else {None: rows[value].to_numpy(float)})


def _draws(groups: list, picked: np.ndarray, rng) -> np.ndarray:
    """(resamples,) medians over two-level bootstrap resamples: the seeds `picked` (resamples, k) of
    `groups` (k arrays of repeats), then repeats drawn within each."""
    resamples, k = picked.shape
    if len({len(g) for g in groups}) == 1:                          # equal repeats: all resamples at once
        m = len(groups[0])
        data = np.stack(groups)                                     # (k, m)
        within = rng.integers(0, m, (resamples, k, m))              # repeats drawn within each drawn seed
        return np.median(data[picked[:, :, None], within].reshape(resamples, k * m), axis=1)
    lens = np.array([len(g) for g in groups])            # unequal repeats: pad with NaN, drawn only below each length
    m = int(lens.max())
    data = np.full((len(groups), m), np.nan)
    for i, g in enumerate(groups):
        data[i, :len(g)] = g
    have = lens[picked][:, :, None]                                  # (resamples, k, 1)
    within = np.minimum((rng.random((resamples, k, m)) * have).astype(np.int64), have - 1)
    drawn = np.where(np.arange(m)[None, None, :] < have, data[picked[:, :, None], within], np.nan)
    return np.nanmedian(drawn.reshape(resamples, k * m), axis=1)


def interval_kind(a: pd.DataFrame, b: pd.DataFrame) -> str:
    """'95%' when both sides have MIN_SAMPLES rows or more (a bootstrap interval), else 'range'."""
    return "95%" if min(len(a), len(b)) >= MIN_SAMPLES else "range"


def ratio_interval(a: pd.DataFrame, b: pd.DataFrame, value: str = "t_step", seed: int = 0,
                   resamples: int = RESAMPLES, drift: float | None = None) -> tuple[float, float, float]:
    """(median(a) / median(b), lo, hi): the ratio of the medians of `value` over rows a and b and its
    bootstrap 95% percentile interval, seeds drawn alike for a and b (fixed seed: the same rows give the
    same interval); with fewer than MIN_SAMPLES rows a side, the envelope min(a)/max(b) .. max(a)/min(b).
    When a and b come from different sittings (report/drift.sitting_of) the interval is widened by the
    between-sitting drift factor, `drift` or the one measured in the committed drift.csv: lo / f, hi x f."""
    if a.empty or b.empty:
        raise ValueError("a ratio of no rows")
    ratio, lo, hi = _ratio_interval(a, b, value, seed, resamples)
    if across_sittings(a, b):
        f = drift if drift is not None else committed_drift()
        lo, hi = lo / f, hi * f
    return ratio, lo, hi


def across_sittings(a: pd.DataFrame, b: pd.DataFrame) -> bool:
    """Whether rows a and b were measured in different sittings (not the same set of them)."""
    from .drift import sitting_of

    return set(sitting_of(a)) != set(sitting_of(b))


def committed_drift() -> float:
    """The between-sitting drift factor measured in the committed results/drift.csv (1.0 before two sittings)."""
    from ..paths import REFERENCE
    from .drift import measured_factor

    return measured_factor(str(REFERENCE / "drift.csv"))


def _ratio_interval(a, b, value, seed, resamples) -> tuple[float, float, float]:
    ratio = float(a[value].median() / b[value].median())
    if interval_kind(a, b) == "range":
        return ratio, float(a[value].min() / b[value].max()), float(a[value].max() / b[value].min())
    rng = np.random.default_rng(seed)
    ga, gb = _groups(a, value), _groups(b, value)
    seeds = sorted(set(ga) & set(gb), key=str) or [None]
    if set(ga) != set(gb):                              # not the same beds: resample each side's own
        pa = rng.integers(0, len(ga), (resamples, len(ga)))
        pb = rng.integers(0, len(gb), (resamples, len(gb)))
        ra, rb = _draws(list(ga.values()), pa, rng), _draws(list(gb.values()), pb, rng)
    else:
        picked = rng.integers(0, len(seeds), (resamples, len(seeds)))
        ra = _draws([ga[s] for s in seeds], picked, rng)
        rb = _draws([gb[s] for s in seeds], picked, rng)
    tail = 100.0 * (1.0 - LEVEL) / 2.0
    lo, hi = np.percentile(ra / rb, [tail, 100.0 - tail])
    return ratio, float(lo), float(hi)


def paired_ratio_interval(a: np.ndarray, b: np.ndarray, seed: int = 0,
                          resamples: int = RESAMPLES) -> tuple[float, float, float]:
    """(median of a / b, lo, hi) for paired measurements (a[k] and b[k] timed side by side, as in
    experiments/step_before_after.py): the median of the ratios and its bootstrap 95% interval, the pairs
    resampled."""
    r = np.asarray(a, float) / np.asarray(b, float)
    draws = np.median(r[np.random.default_rng(seed).integers(0, len(r), (resamples, len(r)))], axis=1)
    tail = 100.0 * (1.0 - LEVEL) / 2.0
    lo, hi = np.percentile(draws, [tail, 100.0 - tail])
    return float(np.median(r)), float(lo), float(hi)


def verdict(lo: float, hi: float, against: float = 1.0) -> str:
    """'above' / 'below' when the interval [lo, hi] excludes `against` on that side, else 'level'."""
    return "above" if lo > against else "below" if hi < against else "level"

"""Bootstrap intervals of ratios (report/intervals.py): exact where nothing varies, covering the ratio, wider
when the beds differ than when only the repeats do, and the verdict that reads them."""
import numpy as np
import pandas as pd

from dembench.report.intervals import ratio_interval, verdict


def _rows(values, seeds=None):
    d = {"t_step": np.asarray(values, float)}
    if seeds is not None:
        d["seed"] = seeds
    return pd.DataFrame(d)


def test_no_spread_gives_the_ratio_itself():
    r, lo, hi = ratio_interval(_rows([2.0, 2.0, 2.0]), _rows([1.0, 1.0, 1.0]))
    assert r == lo == hi == 2.0


def test_the_interval_holds_the_ratio_and_is_repeatable():
    a, b = _rows([2.1, 1.9, 2.0, 2.05, 1.95]), _rows([1.0, 1.02, 0.98, 1.01, 0.99])
    r, lo, hi = ratio_interval(a, b)
    assert lo < r < hi and lo > 1.8 and hi < 2.2
    assert ratio_interval(a, b) == (r, lo, hi)


def test_a_spread_between_bed_seeds_widens_the_interval():
    repeats = [1.0, 1.01, 0.99]
    b = _rows([1.0] * 9, seeds=[1, 1, 1, 2, 2, 2, 3, 3, 3])
    one_bed = _rows([1.2 * v for v in repeats] * 3, seeds=[1, 1, 1, 2, 2, 2, 3, 3, 3])
    beds_differ = _rows([f * v for f in (1.0, 1.2, 1.4) for v in repeats], seeds=[1, 1, 1, 2, 2, 2, 3, 3, 3])
    _, lo1, hi1 = ratio_interval(one_bed, b)
    _, lo2, hi2 = ratio_interval(beds_differ, b)
    assert hi2 - lo2 > 5 * (hi1 - lo1)


def test_verdict_reads_which_side_the_interval_excludes():
    assert verdict(1.01, 1.03) == "above" and verdict(0.9, 0.99) == "below" and verdict(0.99, 1.02) == "level"


def test_three_repeats_give_the_envelope_and_say_so():
    from dembench.report.intervals import interval_kind

    a, b = _rows([2.0, 2.2, 1.9]), _rows([1.0, 1.1, 0.95])
    assert interval_kind(a, b) == "range"
    r, lo, hi = ratio_interval(a, b)
    assert (lo, hi) == (1.9 / 1.1, 2.2 / 0.95) and r == 2.0 / 1.0


def test_a_bed_effect_both_sides_share_cancels_in_the_ratio():
    seeds = [1, 1, 1, 2, 2, 2, 3, 3, 3]
    bed = [f * v for f in (1.0, 1.2, 1.4) for v in (1.0, 1.01, 0.99)]
    _, lo, hi = ratio_interval(_rows([2 * x for x in bed], seeds), _rows(bed, seeds))
    assert hi - lo < 0.1, (lo, hi)          # unpaired, the beds' 40% would widen it several times


def test_seeds_of_unequal_repeats_are_resampled_as_a_plain_loop_would():
    """The padded, vectorized two-level draw (seeds of 5, 3 and 3 repeats) has the distribution of the
    obvious loop: seeds with replacement, then each drawn seed's repeats with replacement."""
    from dembench.report.intervals import _draws

    rng = np.random.default_rng(7)
    groups = [rng.normal(1.0, 0.2, 5), rng.normal(1.3, 0.2, 3), rng.normal(0.8, 0.2, 3)]
    picked = rng.integers(0, 3, (20000, 3))
    fast = _draws(groups, picked, np.random.default_rng(1))
    loop_rng = np.random.default_rng(2)
    slow = np.array([np.median(np.concatenate([groups[p][loop_rng.integers(0, len(groups[p]), len(groups[p]))]
                                               for p in row])) for row in picked])
    assert np.allclose(np.percentile(fast, [2.5, 25, 50, 75, 97.5]), np.percentile(slow, [2.5, 25, 50, 75, 97.5]),
                       atol=0.02)

"""Between-sitting drift: sittings told apart, a point's drift factor, and intervals across sittings widened."""
import numpy as np
import pandas as pd

from dembench.report.drift import Drift, sitting_of
from dembench.report.intervals import across_sittings, ratio_interval


def _rows(sitting, scale, search="cells", n=5):
    return pd.DataFrame({"shape": "sphere", "resolver": "analytic", "search": search, "cg": 150, "status": "ok",
                         "t_step": scale * (1 + 0.01 * np.arange(n)), "sitting": sitting, "host": "h", "cpu": "c",
                         "git": "g", "timestamp": "2026-12-25T01:00:00+00:00" if sitting == "A" else
                         "2026-12-25T02:00:00+00:00"})


def test_the_drift_factor_is_the_largest_ratio_of_a_points_sitting_medians(tmp_path):
    path = tmp_path / "drift.csv"
    _rows("A", 1.0).to_csv(path, index=False)
    assert Drift(path).factor == 1.0 and "no drift measured yet" in Drift(path).words()
    pd.concat([_rows("A", 1.0), _rows("B", 1.25)]).to_csv(path, index=False)
    d = Drift(path)
    assert abs(d.factor - 1.25) < 1e-12 and d.gaps_minutes() == [60.0] and "1.25×" in d.words()


def test_rows_without_a_recorded_sitting_stand_for_theirs_by_machine_and_commit():
    rows = _rows("", 1.0).assign(sitting=np.nan)
    assert set(sitting_of(rows)) == {"unrecorded: h / c @ g"}


def test_a_ratio_across_sittings_is_widened_by_the_drift_and_one_within_a_sitting_is_not():
    a, b = _rows("A", 2.0, "brute"), _rows("A", 1.0)
    same = ratio_interval(a, b, drift=1.3)
    assert not across_sittings(a, b) and same == ratio_interval(a, b, drift=1.0)
    other = _rows("B", 1.0)
    r, lo, hi = ratio_interval(a, other, drift=1.3)
    _, lo1, hi1 = ratio_interval(a, other, drift=1.0)
    assert across_sittings(a, other) and abs(lo - lo1 / 1.3) < 1e-12 and abs(hi - hi1 * 1.3) < 1e-12

"""Every search strategy returns the contract's pairs, identical to a NumPy reference (hypothesis), on
clouds, flat sheets, lines and a moving bed; the verlet rebuild rule; the auto rule."""
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from dembench.search import STRATEGIES, sort_pairs
from dembench.search.auto import CANDIDATES, AutoSearch, _estimate, calibration, calibration_cloud, choose
from dembench.search.verlet import VerletList

from .reference import pairs_reference

# auto over a fixed table that switches brute -> tree -> cells with n, so every path is exercised
TABLE = {"n": [10, 100, 1000], "spread": [1.0], "seconds": {"brute": [[1, 9, 9]], "tree": [[9, 1, 9]],
                                                            "cells": [[9, 9, 1]]}}


def _strategies():
    """Fresh instances of every registered strategy (auto on TABLE, verlet on each base)."""
    out = {name: make() for name, make in STRATEGIES.items() if name != "auto"}
    out["auto"] = AutoSearch(TABLE)
    out["verlet-tree"] = VerletList("tree")
    return out


def _cloud(seed, n, ratio, layout, density):
    """n centres and radii in [1, ratio]: a uniform or clustered cloud, a flat sheet (z = 0) or a line."""
    rng = np.random.default_rng(seed)
    r = rng.uniform(1.0, ratio, n) if n else np.zeros(0)
    side = max((n * 4.19 / density) ** (1 / 3), 1.0)
    if layout == "clustered" and n:
        centres = rng.uniform(0, side, (max(n // 50, 1), 3))
        x = centres[rng.integers(0, len(centres), n)] + rng.normal(0, side / 20, (n, 3))
    elif layout == "flat":
        x = rng.uniform(0, side * max(n, 1) ** (1 / 6), (n, 3))
        x[:, 2] = 0.0
    elif layout == "line":
        x = np.zeros((n, 3))
        x[:, 0] = rng.uniform(0, 2.0 * n / density ** (1 / 3), n)
    else:
        x = rng.uniform(0, side, (n, 3))
    return x, r


def _assert_contract(name, got, want, what):
    assert got.dtype == np.int64 and got.shape == (len(want), 2), f"{name}: {what}"
    assert np.all(got[:, 0] < got[:, 1]), f"{name}: i < j violated, {what}"
    order = np.lexsort((got[:, 1], got[:, 0]))
    assert np.array_equal(order, np.arange(len(got))), f"{name}: not sorted by (i, j), {what}"
    have = set(map(tuple, got.tolist()))
    assert have == want, f"{name}: {what}; missing {sorted(want - have)[:5]}, extra {sorted(have - want)[:5]}"


@settings(max_examples=50, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**31), n=st.one_of(st.integers(0, 300), st.integers(300, 5000)),
       ratio=st.floats(1.0, 5.0), layout=st.sampled_from(["uniform", "clustered", "flat", "line"]),
       density=st.sampled_from([0.05, 0.3, 0.6]))
def test_strategies_match_reference(seed, n, ratio, layout, density):
    x, r = _cloud(seed, n, ratio, layout, density)
    want = pairs_reference(x, r)
    for name, strategy in _strategies().items():
        _assert_contract(name, strategy.pairs(x, r), want, f"seed={seed} n={n} {layout}")


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**31), n=st.integers(0, 600), frac=st.floats(0.0, 1.0))
def test_halo_pairs_are_never_both_halo(seed, n, frac):
    x, r = _cloud(seed, n, 1.5, "uniform", 0.4)
    n_owned = int(round(frac * n))
    want = pairs_reference(x, r, n_owned)
    for name, strategy in _strategies().items():
        have = set(map(tuple, strategy.pairs(x, r, n_owned).tolist()))
        assert have == want, f"{name}: seed={seed} n={n} n_owned={n_owned}"


def test_verlet_over_a_moving_bed_is_brute_at_every_step():
    """1,000 steps of a jostling polydisperse cloud, some particles jumping, the halo boundary moving
    once: the verlet list equals brute every step, and is reused most steps."""
    rng = np.random.default_rng(3)
    x, r = _cloud(7, 400, 3.0, "uniform", 0.4)
    v = rng.normal(0.0, 0.004, x.shape)
    verlet = {base: VerletList(base) for base in ("cells", "tree", "brute")}
    brute = STRATEGIES["brute"]()
    for step in range(1000):
        x = x + v
        if step % 97 == 0:
            x[rng.integers(0, len(x))] += rng.normal(0.0, 0.5, 3)   # a jump past the skin
        n_owned = 400 if step < 500 else 350
        want = brute.pairs(x, r, n_owned)
        for base, s in verlet.items():
            got = s.pairs(x, r, n_owned)
            assert np.array_equal(got, want), f"verlet over {base}: step {step}"
    for s in verlet.values():
        assert 10 < s.builds < 500, f"{s.builds} builds in 1,000 steps"


def test_verlet_builds_exactly_when_two_rows_could_have_closed_the_skin():
    x = np.array([[0.0, 0.0, 0.0], [5.0, 0.0, 0.0], [10.0, 0.0, 0.0]])
    r = np.ones(3)
    s = VerletList("cells", skin=1.0)
    s.pairs(x, r)
    x[0, 0] += 0.3
    x[1, 0] -= 0.3          # 0.6 closed: within the skin, reused
    s.pairs(x, r)
    assert s.builds == 1
    x[2, 0] -= 0.45         # the two largest displacements now sum to 0.75: still reused
    s.pairs(x, r)
    assert s.builds == 1
    x[2, 0] -= 0.3          # 0.75 + 0.3: past the skin
    s.pairs(x, r)
    assert s.builds == 2
    r2 = r.copy()
    r2[1] += 1.01           # a bounding radius that grows counts as closing
    s.pairs(x, r2)
    assert s.builds == 3


def test_verlet_rejects_a_bad_base_or_skin():
    with pytest.raises(ValueError, match="verlet base = 'verlet'"):
        VerletList("verlet")
    with pytest.raises(ValueError, match="skin"):
        VerletList("cells", skin=0.0)


def test_auto_follows_its_rule():
    table = {"n": [16, 256, 4096], "spread": [1.0, 4.0],
             "seconds": {"brute": [[1.0, 5.0, 90.0], [1.0, 6.0, 99.0]],
                         "cells": [[2.0, 4.0, 10.0], [2.0, 7.0, 30.0]],
                         "tree": [[3.0, 4.5, 12.0], [3.0, 5.0, 20.0]]}}
    assert choose(table, 1, 1.0) == "brute"
    assert choose(table, 20, 1.0) == "brute"
    assert choose(table, 200, 1.2) == "cells"      # spread 1; log-log between n = 16 and 256
    assert choose(table, 300, 3.0) == "tree"       # nearest spread 4
    assert choose(table, 10 ** 6, 1.0) == "cells"  # past the largest calibrated n: proportional to n
    assert choose(table, 10 ** 6, 5.0) == "tree"
    assert _estimate([10, 100], [1.0, 20.0], 30) == pytest.approx(20 ** (math.log(3) / math.log(10)))
    assert _estimate([10, 100], [1.0, 20.0], 5) == pytest.approx(0.5)
    auto = AutoSearch(table)
    x, r = _cloud(1, 300, 1.0, "uniform", 0.3)
    auto.pairs(x, r)
    assert auto.choice == "cells"


@pytest.mark.slow
def test_calibration_times_every_candidate_at_every_point():
    table = calibration()          # this machine's, measured now unless cached
    for name in CANDIDATES:
        times = np.array(table["seconds"][name])
        assert times.shape == (len(table["spread"]), len(table["n"])) and np.all(times > 0)
    x, r = calibration_cloud(500, 10.0)
    assert len(x) == 500 and np.sum(r == 10.0) == 5 and np.sum(r == 1.0) == 495


def test_touching_pair_is_included_and_far_pair_is_not():
    x = np.array([[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [10.0, 0.0, 0.0]])
    r = np.ones(3)
    for strategy in _strategies().values():
        assert strategy.pairs(x, r).tolist() == [[0, 1]]


def test_far_flung_particles_do_not_blow_up_the_cell_grid():
    x = np.array([[0.0, 0.0, 0.0], [1e6, 1e6, 1e6], [1e6 + 1.5, 1e6, 1e6]])
    for name in ("cells", "tree"):
        assert STRATEGIES[name]().pairs(x, np.ones(3)).tolist() == [[1, 2]]


def test_bad_input_names_the_argument():
    for strategy in _strategies().values():
        with pytest.raises(ValueError, match="x must be"):
            strategy.pairs(np.zeros((3, 2)), np.ones(3))
        with pytest.raises(ValueError, match="n_owned"):
            strategy.pairs(np.zeros((3, 3)), np.ones(3), n_owned=5)


def test_sort_pairs_orders_by_i_then_j():
    p = np.array([[3, 7], [0, 5], [3, 4], [0, 2], [1, 9]], dtype=np.int64)
    assert sort_pairs(p, 10).tolist() == [[0, 2], [0, 5], [1, 9], [3, 4], [3, 7]]


def test_a_fixed_interval_verlet_rule_rebuilds_on_schedule_and_can_miss_pairs():
    """`every`: the rule some codes offer, kept to measure it. It rebuilds every N calls whatever moved,
    so a pair that closes in between is missed; the displacement rule never misses it."""
    import pytest

    from dembench.search import STRATEGIES
    from dembench.search.verlet import VerletList

    x = np.array([[0.0, 0.0, 0.0], [3.0, 0.0, 0.0]])
    r = np.array([1.0, 1.0])
    fixed, safe = VerletList(skin=0.2, every=3), VerletList(skin=0.2)
    for step in range(6):
        x[1, 0] = 3.0 - 0.5 * step                  # closes 0.5 per call, faster than the skin
        exact = STRATEGIES["brute"]().pairs(x, r)
        assert np.array_equal(safe.pairs(x, r), exact)
        got = fixed.pairs(x, r)
        if step == 2:                                  # listed at step 0 (gap 1.0 > skin): missed now
            assert len(exact) == 1 and len(got) == 0
    assert fixed.builds == 2 and fixed.calls == 6      # calls 0 and 3
    with pytest.raises(ValueError, match="verlet every = 0: must be an integer >= 1"):
        VerletList(every=0)

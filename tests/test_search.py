"""Every search strategy returns the contract's pairs, identical to a NumPy reference (hypothesis)."""
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from dembench.search import STRATEGIES, sort_pairs

from .reference import pairs_reference


def _cloud(seed, n, spread, clustered, density):
    rng = np.random.default_rng(seed)
    r = rng.uniform(1.0 - spread, 1.0 + spread, n) if n else np.zeros(0)
    side = max((n * 4.19 / density) ** (1 / 3), 1.0)
    if clustered and n:
        centres = rng.uniform(0, side, (max(n // 50, 1), 3))
        x = centres[rng.integers(0, len(centres), n)] + rng.normal(0, side / 20, (n, 3))
    else:
        x = rng.uniform(0, side, (n, 3))
    return x, r


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**31), n=st.integers(0, 2000), spread=st.floats(0.0, 0.9),
       clustered=st.booleans(), density=st.sampled_from([0.05, 0.3, 0.6]))
def test_strategies_match_reference(seed, n, spread, clustered, density):
    x, r = _cloud(seed, n, spread, clustered, density)
    want = pairs_reference(x, r)
    for name, strategy in STRATEGIES.items():
        got = strategy.pairs(x, r)
        assert got.dtype == np.int64 and got.shape == (len(want), 2), f"{name}: seed={seed} n={n}"
        assert np.all(got[:, 0] < got[:, 1]), f"{name}: i < j violated, seed={seed}"
        order = np.lexsort((got[:, 1], got[:, 0]))
        assert np.array_equal(order, np.arange(len(got))), f"{name}: not sorted by (i, j), seed={seed}"
        have = set(map(tuple, got.tolist()))
        assert have == want, (f"{name}: seed={seed} n={n}; missing {sorted(want - have)[:5]}, "
                              f"extra {sorted(have - want)[:5]}")


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**31), n=st.integers(0, 600), frac=st.floats(0.0, 1.0))
def test_halo_pairs_are_never_both_halo(seed, n, frac):
    x, r = _cloud(seed, n, 0.3, False, 0.4)
    n_owned = int(round(frac * n))
    want = pairs_reference(x, r, n_owned)
    for name, strategy in STRATEGIES.items():
        have = set(map(tuple, strategy.pairs(x, r, n_owned).tolist()))
        assert have == want, f"{name}: seed={seed} n={n} n_owned={n_owned}"


def test_touching_pair_is_included_and_far_pair_is_not():
    x = np.array([[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [10.0, 0.0, 0.0]])
    r = np.ones(3)
    for strategy in STRATEGIES.values():
        assert strategy.pairs(x, r).tolist() == [[0, 1]]


def test_far_flung_particles_do_not_blow_up_the_cell_grid():
    x = np.array([[0.0, 0.0, 0.0], [1e6, 1e6, 1e6], [1e6 + 1.5, 1e6, 1e6]])
    assert STRATEGIES["cells"].pairs(x, np.ones(3)).tolist() == [[1, 2]]


def test_bad_input_names_the_argument():
    with pytest.raises(ValueError, match="x must be"):
        STRATEGIES["cells"].pairs(np.zeros((3, 2)), np.ones(3))
    with pytest.raises(ValueError, match="n_owned"):
        STRATEGIES["brute"].pairs(np.zeros((3, 3)), np.ones(3), n_owned=5)


def test_sort_pairs_orders_by_i_then_j():
    p = np.array([[3, 7], [0, 5], [3, 4], [0, 2], [1, 9]], dtype=np.int64)
    assert sort_pairs(p, 10).tolist() == [[0, 2], [0, 5], [1, 9], [3, 4], [3, 7]]

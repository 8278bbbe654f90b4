"""The link-block decomposition: every particle owned once; three forwarded sweeps deliver exactly the
particles within one border width of each block (faces, edges and corners)."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dembench.parallel.decomposition import BlockGrid, forwarded_halo, grid_dims


def _expected_halo(grid, x, width, rank):
    lo, hi = grid.block(rank)
    c = grid.coords(rank)
    inside = np.ones(len(x), dtype=bool)
    for a in range(3):
        low = -np.inf if c[a] == 0 else lo[a] - width
        high = np.inf if c[a] == grid.dims[a] - 1 else hi[a] + width
        inside &= (x[:, a] >= low) & (x[:, a] < high)
    return np.nonzero(inside & (grid.owner(x) != rank))[0]


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**31), n=st.integers(0, 400),
       dims=st.tuples(st.integers(1, 3), st.integers(1, 3), st.integers(1, 3)), frac=st.floats(0.05, 1.0))
def test_every_particle_has_one_owner_and_the_sweeps_deliver_exactly_the_border(seed, n, dims, frac):
    rng = np.random.default_rng(seed)
    x = rng.uniform(0.0, 1.0, (n, 3)) * np.array([1.0, 0.7, 1.3])
    grid = BlockGrid.around(x, dims, margin=1e-9)
    edge = (np.array(grid.hi) - np.array(grid.lo)) / np.array(grid.dims)
    width = frac * edge[np.array(grid.dims) > 1].min() if max(dims) > 1 else frac
    owner = grid.owner(x)
    assert np.all((owner >= 0) & (owner < grid.size))
    halo = forwarded_halo(grid, x, width)
    for r in range(grid.size):
        assert np.array_equal(halo[r], _expected_halo(grid, x, width, r)), f"rank {r} of {dims}"


def test_particles_outside_the_box_belong_to_edge_blocks_and_thin_blocks_are_refused():
    grid = BlockGrid((2, 1, 1), (0.0, 0.0, 0.0), (1.0, 1.0, 1.0))
    assert grid.owner(np.array([[-5.0, 0.5, 0.5], [7.0, 0.5, 0.5], [0.5, 0.5, 0.5]])).tolist() == [0, 1, 1]
    assert grid.neighbour(0, 0, -1) is None and grid.neighbour(0, 0, 1) == 1
    with pytest.raises(ValueError, match="thinner than the border"):
        forwarded_halo(grid, np.zeros((3, 3)), 0.6)


def test_grid_dims_balance_the_ranks_or_take_the_given_grid():
    assert sorted(grid_dims(4)) == [1, 2, 2] and grid_dims(1) == (1, 1, 1)
    assert grid_dims(6, (1, 2, 3)) == (1, 2, 3)
    with pytest.raises(ValueError, match="product"):
        grid_dims(4, (1, 1, 3))


def test_before_a_migration_own_pairs_springs_are_copied_to_the_other_body():
    """Keys are partner id * SUB_STRIDE + the clump member pair; a copy keeps the pair, names the other id."""
    from dembench.physics import ContactHistory
    from dembench.physics.history import SUB_STRIDE as S

    h = ContactHistory(4, 0, slots=2)
    ids = np.array([5, 2, 9, 7])              # rows 0-2 own, row 3 a halo copy
    h.count[:] = [2, 1, 0, 0]
    h.partner[0, :2], h.spring[0, :2], h.radius[0, :2] = [9 * S + 65, 7 * S], [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]], \
        [0.1, 0.2]
    h.partner[1, 0], h.spring[1, 0], h.radius[1, 0] = 5 * S + 3, [7.0, 8.0, 9.0], 0.3
    h.share_own_pairs(ids, 3)
    assert list(h.count) == [3, 1, 1, 0] and h.slots >= 3          # row 0 grew past its 2 slots
    assert h.partner[2, 0] == 5 * S + 65 and np.array_equal(h.spring[2, 0], [1.0, 2.0, 3.0]) and h.radius[2, 0] == 0.1
    assert h.partner[0, 2] == 2 * S + 3 and np.array_equal(h.spring[0, 2], [7.0, 8.0, 9.0]) and h.radius[0, 2] == 0.3
    assert list(h.partner[0, :2]) == [9 * S + 65, 7 * S]          # the originals stay; no copy to the halo row

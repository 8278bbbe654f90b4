"""Weak scaling on replicated beds: mirror copies of the cg bed, one per rank's block, the same work on each."""
import numpy as np
import pandas as pd
import pytest

from dembench.bench import beds
from dembench.bench.scaling import with_scaling
from dembench.bench.spec import spec_from_dict
from dembench.config import SceneError
from dembench.parallel.decomposition import BlockGrid


@pytest.mark.parametrize("copies, layout", [(1, (1, 1)), (2, (2, 1)), (3, (3, 1)), (4, (2, 2)), (6, (3, 2)),
                                            (8, (4, 2)), (16, (4, 4))])
def test_the_copies_are_laid_out_as_near_square_as_their_factors_allow(copies, layout):
    assert beds.replica_layout(copies) == layout


@pytest.mark.parametrize("shape", ["sphere", "poly-ellipsoid"])
@pytest.mark.parametrize("copies", [2, 3, 8])
def test_each_block_of_the_fixed_grid_holds_one_whole_copy_of_the_bed(shape, copies):
    scene, tile, _ = beds.settled_bed(shape, 50, 1)
    big, bodies, info = beds.replicated_bed(shape, 50, copies, 1)
    px, py = beds.replica_layout(copies)
    assert info["grid"] == [px, py, 1] and info["n"] == bodies.n == 50 * copies and info["tile_n"] == 50
    assert np.array_equal(bodies.id, np.arange(bodies.n))
    lo, hi = np.array(scene["box"]["lo"]), np.array(scene["box"]["hi"])
    assert np.allclose(big["box"]["hi"], lo + (hi - lo) * [px, py, 1]) and big["generate"]["count"] == bodies.n
    grid = BlockGrid(tuple(info["grid"]), tuple(big["box"]["lo"]), tuple(big["box"]["hi"]))
    owner = grid.owner(bodies.x)
    for rank in range(copies):
        mine = owner == rank
        assert mine.sum() == 50, (rank, mine.sum())
        # a copy: the same heights and bodies (mirroring moves x and y only)
        assert np.array_equal(np.sort(bodies.x[mine, 2]), np.sort(tile.x[:, 2]))
        assert np.allclose(np.sort(bodies.mass[mine]), np.sort(tile.mass), rtol=1e-13, atol=0)   # a mirrored
        assert np.allclose(np.sort(bodies.axes[mine].sum(axis=1)), np.sort(tile.axes.sum(axis=1)),   # poly's
                           rtol=1e-13, atol=0)                                   # octants sum in another order


def test_one_copy_is_the_bed_itself():
    scene, tile, _ = beds.settled_bed("sphere", 50, 1)
    same_scene, same, info = beds.replicated_bed("sphere", 50, 1, 1)
    assert same_scene == scene and np.array_equal(same.x, tile.x) and info["grid"] == [1, 1, 1]


def test_a_replicated_sweep_is_weak_scaling_and_reads_only_the_cg_bed():
    spec = spec_from_dict({"shapes": ["sphere"], "cg": [150], "ranks": [1, 2], "replicate": True})
    assert [(p.n, p.ranks, p.replicated, p.bed) for p in spec.points() if p.search == "cells"] == [
        (150, 1, True, ("sphere", 150, 1, 1)), (300, 2, True, ("sphere", 150, 1, 1))]
    with pytest.raises(SceneError, match="replicate = true: weak scaling only"):
        spec_from_dict({"shapes": ["sphere"], "n": [150], "ranks": [1, 2], "replicate": True})
    assert all(not p.replicated and p.bed[1] == p.n for p in spec_from_dict({"shapes": ["sphere"], "cg": [150], "ranks": [2]}).points())


def test_speedups_compare_a_point_with_the_one_rank_point_on_the_same_bed():
    def row(ranks, t, seed=1, replicated=False):
        return dict(experiment="e", scaling="weak", shape="sphere", search="cells", resolver="analytic", cg=150,
                    n=150 * ranks, ranks=ranks, seed=seed, protocol=1, replicated=replicated, t_step=t, status="ok")
    rows = pd.DataFrame([row(1, 1.0), row(2, 1.25), row(1, 2.0, seed=2), row(2, 2.0, seed=2),
                         row(1, 4.0, replicated=True), row(2, 5.0, replicated=True)])
    out = with_scaling(rows)
    assert out["efficiency"].round(6).tolist() == [1.0, 0.8, 1.0, 1.0, 1.0, 0.8]
    legacy = with_scaling(rows[rows.seed == 1].drop(columns=["seed", "protocol", "replicated"]).iloc[:2])
    assert legacy["efficiency"].round(6).tolist() == [1.0, 0.8]


def test_table_7_is_built_from_one_kind_of_weak_bed():
    from dembench.report.tables import table

    rows = pd.DataFrame([dict(experiment="e", scaling="weak", shape="sphere", search=search, resolver="analytic",
                              cg=150, n=150 * ranks, ranks=ranks, seed=1, protocol=1, replicated=replicated,
                              t_step=1e-3 * ranks, t_neighbor=1e-4, halo_mean=10.0 * (ranks - 1), t_comm=0.0,
                              status="ok")
                         for search in ("brute", "cells") for ranks in (1, 2) for replicated in (False, True)])
    with pytest.raises(ValueError, match="deposited whole and on replicated ones"):
        table(7, rows)

"""Settled beds, the sweep runner's rows and resume, the atomic result store, and the CLI."""
import os

import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner

from dembench.bench import beds
from dembench.bench.runner import COLUMNS, sweep
from dembench.bench.spec import spec_from_dict
from dembench.cli import main
from dembench.io.store import append_rows, read_rows


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    path = tmp_path_factory.mktemp("cache")
    old = os.environ.get("DEMBENCH_CACHE")
    os.environ["DEMBENCH_CACHE"] = str(path)
    yield path
    if old is None:
        del os.environ["DEMBENCH_CACHE"]
    else:
        os.environ["DEMBENCH_CACHE"] = old


def test_bed_is_settled_packed_and_cached(cache, monkeypatch):
    scene, particles, info = beds.settled_bed("sphere", 40, seed=1, shipped=False)
    assert particles.n == 40 and np.array_equal(particles.id, np.arange(40))
    assert np.all(np.sqrt((particles.v ** 2).sum(axis=1)) < 0.05)
    assert info["coordination"] > 2.0, info
    assert 0.45 < info["packing_fraction"] < 0.70, info
    assert 1.0e-3 * 0.999 <= particles.r_bound.min() and particles.r_bound.max() <= 1.4e-3 * 1.001

    def never(*a, **k):
        raise AssertionError("the cached bed was deposited again")
    monkeypatch.setattr(beds, "deposit", never)
    _, again, _ = beds.settled_bed("sphere", 40, seed=1, shipped=False)
    assert np.array_equal(again.x, particles.x)


def test_mirrored_bodies_are_the_mirror_images():
    from dembench.particles import Particles
    from dembench.quaternion import random_unit
    from dembench.shapes import body_frames, shape_frames

    rng = np.random.default_rng(3)
    n = 6
    axes = rng.uniform(0.5e-3, 1.5e-3, (n, 6))
    p = Particles.build(np.arange(n), axes, rng.normal(size=(n, 3)) * 1e-2, 2650.0, v=rng.normal(size=(n, 3)),
                        w=rng.normal(size=(n, 3)), q=random_unit(rng, n))
    for axis in range(3):
        m = beds.mirrored(p, axis, 2650.0)
        P = np.ones(3)
        P[axis] = -1.0
        M, o = shape_frames(p.x, body_frames(p.q, p.axes)[0], p.shape_q, p.shape_offset)
        Mm, om = shape_frames(m.x, body_frames(m.q, m.axes)[0], m.shape_q, m.shape_offset)
        s = rng.normal(size=(n, 3)) * 1e-3                   # points in each body's shape frame
        assert np.allclose((o + np.einsum("nij,nj->ni", M, s)) * P,
                           om + np.einsum("nij,nj->ni", Mm, s * [-1, 1, 1]), atol=1e-15, rtol=0)
        assert np.allclose(m.mass, p.mass) and np.allclose(m.inertia, p.inertia)
        assert np.allclose(m.v, p.v * P) and np.allclose(m.w, -p.w * P)


def test_large_bed_is_tiled_from_a_settled_smaller_one(cache, monkeypatch):
    monkeypatch.setattr(beds, "TILE_MAX", 40)
    scene, particles, info = beds.settled_bed("sphere", 150, seed=1, shipped=False)   # 2 x 2 copies of the 38 bed
    tile_scene, _, _ = beds.settled_bed("sphere", 38, seed=1, shipped=False)
    assert info["tiles"] == [2, 2] and info["tile_n"] == 38
    assert particles.n == 150 and np.array_equal(particles.id, np.arange(150))
    width = np.asarray(scene["box"]["hi"]) - np.asarray(scene["box"]["lo"])
    tile_width = np.asarray(tile_scene["box"]["hi"]) - np.asarray(tile_scene["box"]["lo"])
    assert np.allclose(width, tile_width * [2, 2, 1])
    assert np.all(particles.x[:, :2] > 0) and np.all(particles.x[:, :2] < width[:2])
    halves = [np.count_nonzero((particles.x[:, 0] < width[0] / 2) == side) for side in (True, False)]
    assert min(halves) >= 70, halves                       # both columns of copies are there
    assert np.all(np.sqrt((particles.v ** 2).sum(axis=1)) < 0.05)
    assert info["coordination"] > 2.0, info


def _spec(out, **kw):
    return spec_from_dict({"shapes": ["sphere"], "cg": [40], "search": ["brute", "cells"], "steps": 5,
                           "warmup": 2, "repeats": 1, "out": str(out), **kw})


def test_sweep_rows_and_resume(cache, tmp_path):
    out = tmp_path / "rows.csv"
    rows = sweep(_spec(out))
    stored = read_rows(out)
    assert len(rows) == 2 and len(stored) == 2
    assert list(stored.columns[: len(COLUMNS)]) == COLUMNS
    assert set(stored.search) == {"brute", "cells"}
    assert (stored.nsf > 0).all() and (stored.nsf < 1).all()
    assert (stored.pairs == stored.pairs.iloc[0]).all(), "both searches must see the same candidate pairs"
    assert (stored.ranks == 1).all() and (stored.cg == 40).all() and (stored.host.str.len() > 0).all()
    assert (stored.status == "ok").all() and (stored.cores >= 1).all() and (stored.cpu_neighbor > 0).all()
    before = out.read_bytes()
    again = sweep(_spec(out))
    assert len(again) == 0 and out.read_bytes() == before, "resume re-measured finished points"
    stored[stored.search == "brute"].to_csv(out, index=False)     # lose one point
    third = sweep(_spec(out))
    assert list(third.search) == ["cells"] and len(read_rows(out)) == 2
    forced = sweep(_spec(out), force=True)                        # remeasured, each row replacing its old one
    after = read_rows(out)
    assert len(forced) == 2 and len(after) == 2 and set(after.timestamp) >= set(forced.timestamp)


def test_store_append_is_atomic(tmp_path, monkeypatch):
    out = tmp_path / "r.csv"
    append_rows(out, [{"a": 1, "b": 2}], ["a", "b"])
    before = out.read_bytes()

    def crash(*a, **k):
        raise KeyboardInterrupt
    monkeypatch.setattr(os, "replace", crash)
    with pytest.raises(KeyboardInterrupt):
        append_rows(out, [{"a": 3, "b": 4}], ["a", "b"])
    assert out.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == [".r.csv.lock", "r.csv"], "temporary file left behind"
    monkeypatch.undo()
    append_rows(out, [{"a": 3, "b": 4}], ["a", "b"])
    assert pd.read_csv(out).a.tolist() == [1, 3]


def test_cli_run_prints_summary_and_refuses_bad_scenes(tmp_path):
    from importlib import resources
    runner = CliRunner()
    scene = str(resources.files("dembench") / "examples" / "two_spheres.toml")
    res = runner.invoke(main, ["run", scene, "--steps", "50"])
    assert res.exit_code == 0, res.output
    assert "steps/s" in res.output and "phase times" in res.output and "max overlap" in res.output
    bad = tmp_path / "bad.toml"
    bad.write_text((resources.files("dembench") / "examples" / "two_spheres.toml").read_text()
                   .replace("poisson_ratio = 0.25", "poisson_ratio = 0.9"))
    res = runner.invoke(main, ["run", str(bad)])
    assert res.exit_code == 2
    assert res.output.strip().splitlines() == ["dembench: material.poisson_ratio = 0.9: must be in [0.0, 0.5)"]


def test_cli_sweep_writes_rows(cache, tmp_path):
    out = tmp_path / "s.csv"
    res = CliRunner().invoke(main, ["sweep", "--shape", "sphere", "--cg", "40", "--search", "cells",
                                    "--steps", "3", "--warmup", "1", "--repeats", "1", "--out", str(out)])
    assert res.exit_code == 0, res.output
    assert len(read_rows(out)) == 1
    assert f"-> {out}" in res.output and f"rows in {out}" in res.output
    for args, message in ((["--search", "octree"], "dembench: search = 'octree': allowed: brute, cells, tree"),
                          (["--shape", "cube"], "dembench: shapes = 'cube': allowed: sphere, ellipsoid"),
                          (["--resolver", "newton"], "dembench: resolver = 'newton': allowed: paper, fast"),
                          (["--cg", "0"], "dembench: cg = 0: must be >= 2"),
                          (["--cg", "-5,50"], "dembench: cg = -5: must be >= 2")):
        res = CliRunner().invoke(main, ["sweep", *args])
        assert res.exit_code == 2 and len(res.output.strip().splitlines()) == 1, res.output
        assert res.output.startswith(message), res.output
    spec = tmp_path / "bad.toml"
    spec.write_text('shapes = ["sphere"\n')
    res = CliRunner().invoke(main, ["sweep", "--spec", str(spec)])
    assert res.exit_code == 2 and len(res.output.strip().splitlines()) == 1
    assert "not valid TOML" in res.output
    spec.write_text('shapes = ["sphere"]\ncg = [50]\nrepeat = 3\n')
    res = CliRunner().invoke(main, ["sweep", "--spec", str(spec)])
    assert res.output.strip() == "dembench: repeat: unknown key (allowed: cg, interleave, name, out, per_rank, protocol, ranks, " \
                                 "repeats, replicate, resolver, search, seed, shapes, steps, timeout, warmup)"


def test_spec_points_for_weak_and_strong_scaling():
    weak = spec_from_dict({"shapes": ["sphere"], "cg": [100], "ranks": [1, 2, 4], "search": ["cells"]})
    assert [(p.n, p.cg, p.ranks) for p in weak.points()] == [(100, 100, 1), (200, 100, 2), (400, 100, 4)]
    strong = spec_from_dict({"shapes": ["ellipsoid"], "n": [20000], "ranks": [1, 2], "search": ["cells"],
                             "resolver": ["fast"]})
    assert [(p.n, p.cg, p.ranks, p.resolver) for p in strong.points()] == [(20000, 20000, 1, "support"),
                                                                          (20000, 10000, 2, "support")]
    with pytest.raises(Exception, match="cg and n: give one"):
        spec_from_dict({"shapes": ["sphere"], "cg": [100], "n": [100]})


def test_a_deposition_says_so_and_estimates_its_time_from_the_beds_already_made(tmp_path):
    import json

    import h5py

    from dembench.bench.beds import BED_PROTOCOL, TILE_MAX, deposit_estimate

    assert deposit_estimate("sphere", 500, tmp_path, shipped=False).startswith("no estimate")
    with h5py.File(tmp_path / f"sphere-n100-seed1-p{BED_PROTOCOL}.h5", "w") as h:
        h.attrs["info"] = json.dumps({"n": 100, "build_seconds": 30.0})
    assert deposit_estimate("sphere", 100, tmp_path, shipped=False) == "about 30 s"
    assert deposit_estimate("sphere", 800, tmp_path, shipped=False).startswith("about 8 min (a 100-body bed took 0.5 min")
    assert deposit_estimate("ellipsoid", 800, tmp_path, shipped=False).startswith("no estimate")
    assert deposit_estimate("sphere", TILE_MAX + 1, tmp_path).startswith("tiled from")

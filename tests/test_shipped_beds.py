"""The shipped beds: the format keeps every bit, the manifest's sums and statistics hold, a damaged bed is
refused, and a sweep, a table and a figure come from them with an empty cache, depositing nothing."""
import os
import subprocess
import sys
from dataclasses import fields
from pathlib import Path

import h5py
import numpy as np
import pytest
from click.testing import CliRunner

from dembench.bench import beds, shipped_beds
from dembench.cli import main
from dembench.io.hdf5 import SnapshotError
from dembench.particles import Particles
from dembench.quaternion import random_unit

SHIPPED = shipped_beds.manifest()
SCENE = {"material": {"density": 2650.0}, "box": {"lo": [0, 0, 0], "hi": [1, 1, 1]}}


def _bodies(axes_of_one, n=7, seed=0):
    rng = np.random.default_rng(seed)
    axes = np.array(axes_of_one, float)[None, :] * rng.uniform(0.9, 1.1, (n, 1))
    axes = np.repeat(axes, 6 // axes.shape[1], axis=1)
    return Particles.build(np.arange(n), axes, rng.uniform(0, 1e-2, (n, 3)), 2650.0, v=rng.normal(size=(n, 3)),
                           w=rng.normal(size=(n, 3)), q=random_unit(rng, n))


@pytest.mark.parametrize("axes", [[1e-3], [1.2e-3, 0.9e-3, 0.7e-3], [1.2e-3, 1e-3, 0.9e-3, 0.8e-3, 0.7e-3, 0.6e-3]],
                         ids=["sphere", "ellipsoid", "poly-ellipsoid"])
def test_a_bed_reads_back_to_the_same_bits_save_its_velocities_to_float32(tmp_path, axes):
    p = _bodies(axes, n=12)
    tile = np.arange(p.n) % 4                    # bodies that share semi-axes, as a tiled bed's copies do
    p = Particles.build(p.id, p.axes[tile], p.x, 2650.0, v=p.v, w=p.w, q=p.q)
    shipped_beds.write(tmp_path / "b.h5", SCENE, p, {"n": p.n})
    scene, back, info = shipped_beds.read(tmp_path / "b.h5")
    assert scene == SCENE and info == {"n": p.n}
    differ = [f.name for f in fields(Particles) if not np.array_equal(getattr(p, f.name), getattr(back, f.name))]
    assert differ == ["v", "w"]
    for name in differ:
        assert np.array_equal(getattr(back, name), getattr(p, name).astype(np.float32).astype(np.float64))
        assert np.allclose(getattr(back, name), getattr(p, name), rtol=1e-7, atol=0.0)
    with h5py.File(tmp_path / "b.h5") as h:
        assert len(h["axes_rows"]) == 4 and h["v"].dtype == np.float32


def test_a_damaged_bed_or_manifest_is_refused_in_one_line(tmp_path):
    p = _bodies([1e-3])
    info = {"shape": "sphere", "n": p.n, "seed": 1, "protocol": 1}
    stats = {"packing_fraction": 0.5, "coordination": 3.0, "pairs_per_particle": 1.5, "wall_contacts": 2}
    entry = shipped_beds.add(SCENE, p, info, stats, directory=tmp_path)
    assert shipped_beds.find("sphere", p.n, 1, 1, tmp_path) == entry
    path = tmp_path / entry["file"]
    data = bytearray(path.read_bytes())
    data[-100] ^= 0x01
    path.write_bytes(bytes(data))
    with pytest.raises(SnapshotError, match="does not match its sha256 in manifest.json") as exc:
        shipped_beds.read(path, entry)
    assert "\n" not in str(exc.value)
    path.unlink()
    assert "missing" in shipped_beds.verify(entry, tmp_path, statistics=False)[0]
    (tmp_path / "manifest.json").write_text("{not json")
    with pytest.raises(SnapshotError, match="not a bed manifest"):
        shipped_beds.manifest(tmp_path)


def test_every_shipped_bed_matches_its_manifest_and_all_fit_in_30_mb():
    assert SHIPPED, "no shipped beds"
    assert shipped_beds.sizes() <= 30e6
    for entry in SHIPPED.values():
        assert shipped_beds.verify(entry, statistics=False) == [], entry["file"]
        assert not str(entry["deposited"]["git"]).endswith("+"), entry["file"]


@pytest.mark.parametrize("name", [n for n, e in SHIPPED.items() if e["n"] <= 500])
def test_the_statistics_of_a_shipped_bed_are_what_it_gives_when_loaded(name):
    assert shipped_beds.verify(SHIPPED[name]) == []


def test_a_shipped_bed_is_read_before_the_cache_and_nothing_is_deposited(tmp_path, monkeypatch):
    entry = next(e for e in SHIPPED.values() if e["shape"] == "sphere")

    def never(*a, **k):
        raise AssertionError("a shipped bed was deposited")
    monkeypatch.setattr(beds, "deposit", never)
    monkeypatch.setenv("DEMBENCH_CACHE", str(tmp_path / "cache"))
    scene, p, info = beds.settled_bed("sphere", entry["n"], entry["seed"])
    assert p.n == entry["n"] and info["n"] == entry["n"] and scene["material"]["density"] == 2650.0
    assert not (tmp_path / "cache").exists()


def test_dembench_beds_list_and_verify():
    res = CliRunner().invoke(main, ["beds", "list"])
    assert res.exit_code == 0, res.output
    assert f"{len(SHIPPED)} shipped beds" in res.output and "poly-ellipsoid" in res.output
    res = CliRunner().invoke(main, ["beds", "verify", "--no-statistics"])
    assert res.exit_code == 0 and "match the manifest (sha256 only)" in res.output, res.output


def test_dembench_beds_ship_refuses_a_bed_from_a_dirty_tree(tmp_path, monkeypatch):
    monkeypatch.setenv("DEMBENCH_CACHE", str(tmp_path))
    p = _bodies([1e-3], n=3)
    beds.write_particles(tmp_path / "beds" / "sphere-n3-seed1-p1.h5", p,
                         {"scene": SCENE, "info": {"shape": "sphere", "n": 3, "seed": 1, "protocol": 1, "git": "abc+"}})
    res = CliRunner().invoke(main, ["beds", "ship", "--shape", "sphere", "--n", "3"])
    assert res.exit_code == 1 and "not a clean tree" in res.output, res.output


@pytest.mark.long
def test_a_table_and_a_figure_from_the_shipped_beds_with_an_empty_cache(tmp_path):
    """As on a clean checkout: a sweep of shipped beds (two shapes, two CGs), its table and its figures;
    no bed lands in the (empty) cache (the machine's measured bandwidth may) and nothing says 'depositing'."""
    dembench = str(Path(sys.executable).parent / "dembench")
    env = dict(os.environ, DEMBENCH_CACHE=str(tmp_path / "cache"))
    sweep = subprocess.run([dembench, "sweep", "--shape", "sphere,ellipsoid", "--cg", "50,150", "--search", "brute,cells",
                            "--steps", "20", "--warmup", "2", "--repeats", "1", "--out", "my.csv"],
                           cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600)
    assert sweep.returncode == 0, sweep.stderr[-2000:]
    assert "depositing" not in sweep.stdout + sweep.stderr
    table = subprocess.run([dembench, "table", "1", "--from", "my.csv"], cwd=tmp_path, env=env, capture_output=True,
                           text=True, timeout=120)
    assert table.returncode == 0 and "| ellipsoid |" in table.stdout, table.stderr
    figures = subprocess.run([dembench, "figures", "--from", "my.csv"], cwd=tmp_path, env=env, capture_output=True,
                             text=True, timeout=300)
    assert figures.returncode == 0, figures.stderr
    assert (tmp_path / "my-table1.md").exists() and (tmp_path / "my-figures" / "fig06_nsf.png").stat().st_size > 10_000
    beds_cached = tmp_path / "cache" / "beds"
    assert not beds_cached.exists() or not any(beds_cached.iterdir()), "a bed was deposited into the cache"
    assert len((tmp_path / "my.csv").read_text().splitlines()) == 1 + 8


def test_a_job_names_the_beds_it_must_deposit_first(tmp_path):
    shipped = next(e for e in SHIPPED.values() if e["shape"] == "sphere")
    beds.write_particles(tmp_path / "beds" / "sphere-n7-seed1-p1.h5", _bodies([1e-3]), {"scene": SCENE, "info": {}})
    first = beds.to_deposit([("sphere", shipped["n"], 1), ("sphere", 7, 1), ("ellipsoid", 333, 1)], tmp_path / "beds")
    assert len(first) == 1 and first[0].startswith("ellipsoid 333 (")


@pytest.mark.long
def test_dembench_beds_deposit_rebuilds_a_bed_and_compares_it_with_the_shipped_one(tmp_path, monkeypatch):
    monkeypatch.setenv("DEMBENCH_CACHE", str(tmp_path))
    res = CliRunner().invoke(main, ["beds", "deposit", "--shape", "sphere", "--n", "40"])
    assert res.exit_code == 0, res.output
    assert (tmp_path / "beds" / "sphere-n40-seed1-p1.h5").exists()
    lines = {ln.split()[0]: ln.split() for ln in res.output.splitlines() if ln.split()}
    for k in shipped_beds.STATISTICS:
        deposited, shipped = float(lines[k][1]), float(lines[k][2])
        assert shipped == pytest.approx(SHIPPED["sphere-n40-seed1-p1.h5"]["statistics"][k], abs=1e-4)
        assert deposited == pytest.approx(shipped, rel=0.2)       # another packing of the same protocol

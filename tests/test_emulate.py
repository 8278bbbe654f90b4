"""The emulation of a P-rank run (issue 31): the layout of every rank computed in one process is what the
forwarded sweeps give (decomposition.forwarded_halo) and what a real mpiexec run holds, row for row; a
mosaic is the mirror tiling bit for bit; an emulated rank resolves the contacts the real rank resolves;
the rank sample keeps the busiest ranks; bad points are refused in one line before any work; emulated rows
never reach a reader of measurements."""
import json
import os
import subprocess
import sys
from dataclasses import fields
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings, strategies as st

from dembench.bench import emulate as em
from dembench.bench.beds import mirror_copies, settled_bed
from dembench.bench.mosaic import Mosaic
from dembench.config import SceneError, scene_from_dict
from dembench.parallel.decomposition import BlockGrid, forwarded_halo, halo_width
from dembench.parallel.emulated import EmulatedRank
from dembench.parallel.layout import Layout
from dembench.particles import Particles
from dembench.search.verlet import default_skin
from dembench.simulation import System

ROOT = Path(__file__).resolve().parents[1]
MPIEXEC = Path(sys.executable).parent / "mpiexec"


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10_000), dims=st.sampled_from([(2, 1, 1), (2, 2, 1), (3, 2, 1), (2, 2, 2), (3, 3, 2),
                                                          (4, 1, 3), (1, 1, 3)]))
def test_layout_halo_is_the_forwarded_sweeps(seed, dims):
    rng = np.random.default_rng(seed)
    x = rng.uniform(0.0, 1.0, (400, 3)) * np.array([1.0, 0.8, 0.6])
    width = 0.12
    layout = Layout.of(x, width, int(np.prod(dims)), dims)
    reference = forwarded_halo(layout.grid, x, width)
    own, halo = layout.counts()
    assert own.sum() == len(x)
    for r in range(layout.size):
        h = layout.halo(r)
        assert len(np.unique(h)) == len(h)                     # no row arrives twice
        assert np.array_equal(np.sort(h), reference[r])
        assert halo[r] == len(h)
        assert np.array_equal(layout.own(r), np.nonzero(layout.owner == r)[0])
        # what one rank sends a neighbour is what that neighbour receives from it
        for m in layout.messages(r):
            if m.to is not None:
                back = [q for q in layout.messages(m.to) if q.axis == m.axis and q.step == m.step]
                assert back and back[0].received == m.sent


def test_boundary_classes():
    x = np.random.default_rng(0).uniform(0.0, 1.0, (100, 3))
    layout = Layout(BlockGrid((3, 3, 3), (0.0, 0.0, 0.0), (1.0, 1.0, 1.0)), 0.1, x)
    classes = [layout.boundary_class(r) for r in range(27)]
    assert classes.count("corner") == 8 and classes.count("edge") == 12 and classes.count("face") == 6
    assert classes[13] == "interior"
    flat = Layout(BlockGrid((3, 3, 1), (0.0, 0.0, 0.0), (1.0, 1.0, 1.0)), 0.1, x)
    assert [flat.boundary_class(r) for r in range(9)].count("edge") == 4


@pytest.mark.parametrize("shape", ["sphere", "poly-ellipsoid"])
def test_mosaic_is_the_mirror_tiling(shape):
    m = Mosaic.of(shape, 150, 3, 2)
    scene, whole = mirror_copies(m.scene, m.tile, 3, 2)
    every = m.particles(np.arange(m.n))
    for f in fields(Particles):
        assert np.array_equal(getattr(every, f.name), getattr(whole, f.name)), f.name
    assert np.array_equal(m.positions(), whole.x)
    assert np.array_equal(m.r_bound(), whole.r_bound) and m.r_max() == whole.r_bound.max()
    lo, hi = m.bounds()
    assert np.array_equal(lo, whole.x.min(axis=0)) and np.array_equal(hi, whole.x.max(axis=0))
    assert m.scene_dict()["box"] == scene["box"]
    rows = np.random.default_rng(1).permutation(m.n)[:57]
    some = m.particles(rows)
    for f in fields(Particles):
        assert np.array_equal(getattr(some, f.name), getattr(whole, f.name)[rows]), f.name


def _real_run(shape, n, ranks, tmp_path):
    out = tmp_path / f"layout{ranks}.json"
    cmd = [str(MPIEXEC), "-n", str(ranks), sys.executable, "-m", "tests.mpi_layout", shape, str(n), str(out)]
    proc = subprocess.run(cmd, cwd=ROOT, env={**os.environ, "NUMBA_NUM_THREADS": "1"}, stdin=subprocess.DEVNULL,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    return json.loads(out.read_text())


@pytest.mark.slow
@pytest.mark.mpi
@pytest.mark.parametrize("ranks", [4, 8])
def test_emulated_layout_is_what_mpiexec_runs_hold(ranks, tmp_path):
    """Oversubscribed here (timings meaningless): every rank's rows (own then halo, in order), its halo
    refresh (rows and bytes per message) and its contacts at the start are the emulation's, exactly."""
    real = _real_run("ellipsoid", 500, ranks, tmp_path)
    scene, p, _ = settled_bed("ellipsoid", 500)
    sc = scene_from_dict({**scene, "search": "cells"})
    width = halo_width(float(p.r_bound.max()), sc.skin or default_skin(p.r_bound))
    layout = Layout.of(p.x, width, ranks)
    system = System.of(p)
    for rec in real:
        r = rec["rank"]
        own, halo = layout.own(r), layout.halo(r)
        assert rec["n_owned"] == len(own)
        assert rec["ids"] == p.id[np.concatenate([own, halo])].tolist()
        plan = [[m.to, m.source, m.sent, m.received] for m in layout.messages(r)]
        assert rec["plan"] == plan
        sim = EmulatedRank(sc, p.take(own), p.take(halo), system).run(0)
        ids, con = sim.particles.id, sim.contacts
        assert rec["contacts"] == sorted([int(ids[i]), int(ids[j])] for i, j in zip(con.i[:con.count],
                                                                                      con.j[:con.count]))


def test_sample_keeps_the_busiest_and_every_class():
    m = Mosaic.of("sphere", 2000, 2, 2)
    x = m.positions()
    layout = Layout.of(x, halo_width(float(m.tile.r_bound.max())), 48, (4, 4, 3))
    own, halo = layout.counts()
    sample = em.sample_ranks(layout, own, halo)
    ranks = [r for r, _ in sample]
    assert len(ranks) == len(set(ranks))
    assert int(np.argmax(own)) in ranks and int(np.argmax(halo)) in ranks
    assert {layout.boundary_class(r) for r in ranks} == {"corner", "edge", "face", "interior"}
    assert sum(1 for _, why in sample if why == "random") == em.RANDOM_RANKS
    small = Layout.of(x, halo_width(float(m.tile.r_bound.max())), 16, (4, 4, 1))
    assert em.sample_ranks(small, *small.counts()) == [(r, "all") for r in range(16)]


@pytest.mark.parametrize("scale, words", [
    ({"shape": "cube", "tile": 500, "ranks": [2]}, "shape = 'cube'"),
    ({"shape": "sphere", "tile": 500, "n": 700, "ranks": [2]}, "not a whole number of tiles"),
    ({"shape": "sphere", "tile": 777, "ranks": [2]}, "no such settled bed"),
    ({"shape": "sphere", "tile": 500, "ranks": [4], "grid": [2, 1, 1]}, "product"),
    ({"shape": "sphere", "tile": 500, "ranks": [600]}, "more than the bed's 500 bodies"),
    ({"shape": "sphere", "tile": 500, "ranks": [64], "grid": [64, 1, 1]}, "thinner than the border"),
    ({"shape": "sphere", "tile": 500, "ranks": [2], "grid": "best"}, "grid = 'best'"),
])
def test_bad_points_are_refused_before_any_work(scale, words):
    with pytest.raises((SceneError, ValueError)) as err:
        spec = em.spec_from_dict({"out": "/tmp/emulated_x.csv", "scale": [scale]}, table=None)
        em.check_points(spec)
    assert words in str(err.value) and "\n" not in str(err.value)


def test_emulated_rows_only_in_their_own_files():
    with pytest.raises(SceneError, match="emulated_"):
        em.spec_from_dict({"out": "/tmp/adhoc.csv", "scale": [{"shape": "sphere", "tile": 500, "ranks": [2]}]},
                          table=None)


def test_a_point_end_to_end(tmp_path):
    """One point through its own process: a row per rank with the decomposition's counts, modelled
    communication, and the P-rank step from them."""
    spec = em.spec_from_dict({"name": "t", "out": str(tmp_path / "emulated_t.csv"), "scale": [
        {"shape": "sphere", "tile": 500, "tiles": [2, 1], "ranks": [4], "search": ["cells"], "steps": 3,
         "warmup": 2}]}, table=None)
    em.emulate(spec)
    rows = pd.read_csv(spec.out)
    assert sorted(rows["rank"]) == [0, 1, 2, 3] and rows["emulated"].all() and (rows["ranks"] == 4).all()
    assert rows["own"].sum() == 1000 and (rows["halo"] > 0).all()
    assert (rows["messages"] == 4).all() and (rows["bytes_sent"] == rows["rows_sent"] * 104).all()
    assert (rows["t_halo_modelled_here"] > 0).all() and (rows["halo_drift"] < rows["halo_drift_bound"]).all()
    system = em.system_rows(rows)
    assert len(system) == 1 and system["t_step_here"].iloc[0] > system["t_compute"].iloc[0]
    again = em.emulate(spec)                 # resumes: nothing left to measure
    assert len(again) == 0 and len(pd.read_csv(spec.out)) == 4


def test_measured_readers_ignore_emulated_rows(tmp_path):
    """An emulated row beside measured ones changes no measured table, fit or report scan."""
    from dembench.io.store import read_sweep_rows
    from dembench.model.compute import ComputeTable
    from dembench.model.predict import measured_jitter
    from dembench.report import results_text
    from dembench.report.tables import table

    measured = pd.read_csv(ROOT / "results" / "paper_serial.csv")
    strong = pd.read_csv(ROOT / "results" / "parallel_strong.csv")
    fake = measured.iloc[:1].assign(emulated=True, t_step=1e3, t_neighbor=1e3, ranks=1)
    fake2 = strong[strong["ranks"] == 2].iloc[:1].assign(emulated=True, t_reduction=9.0)
    (tmp_path / "paper_serial.csv").write_text(pd.concat([measured, fake]).to_csv(index=False))
    (tmp_path / "parallel_strong.csv").write_text(pd.concat([strong, fake2]).to_csv(index=False))
    both = read_sweep_rows(tmp_path / "paper_serial.csv")
    assert len(both) == len(measured)
    assert table(1, both) == table(1, measured.assign(emulated=False))
    assert ComputeTable.from_rows(both).points.keys() == ComputeTable.from_rows(measured).points.keys()
    for k, (c, t) in ComputeTable.from_rows(both).points.items():
        assert np.array_equal(t, ComputeTable.from_rows(measured).points[k][1])
    mixed = read_sweep_rows(tmp_path / "parallel_strong.csv")
    assert measured_jitter(mixed, 6e-6) == measured_jitter(strong, 6e-6)
    (tmp_path / "emulated_scale.csv").write_text(fake.to_csv(index=False))
    assert all(not p.name.startswith("emulated_") for p in results_text.measured_csvs(tmp_path))


def _row(rank, t, repeat=0, ranks=4, sample="all", halo_here=1e-5, **kw):
    base = dict(experiment="x", shape="sphere", search="cells", resolver="analytic", n=1000, ranks=ranks, seed=1,
                protocol=1, grid_rule="mpi", fixed_blocks=False, concurrent=2, repeat=repeat, rank=rank, t_step=t,
                t_halo_modelled_here=halo_here, t_halo_modelled_fdr=halo_here / 2, t_reduction_modelled_here=2e-6,
                t_reduction_modelled_fdr=1e-6, sample=sample, grid="2x2x1", tiles="1x1", tile_n=1000, own_max=260,
                own_mean=250.0, halo_max=90, halo_mean=80.0, steps=3, warmup=1, status="ok")
    return {**base, **kw}


def test_system_rows_take_each_ranks_least_repeat_then_the_slowest_rank():
    rows = pd.DataFrame([_row(0, 1.0e-3), _row(0, 1.8e-3, repeat=1), _row(1, 1.2e-3), _row(1, 1.1e-3, repeat=1),
                         _row(2, 0.9e-3), _row(3, 1.0e-3),
                         _row(-1, float("nan"), status="infeasible", ranks=64)])
    s = em.system_rows(rows)
    assert len(s) == 1
    r = s.iloc[0]
    assert r["t_compute"] == pytest.approx(1.1e-3)           # rank 1's least repeat is the slowest rank
    assert r["t_compute_median"] == pytest.approx(1.4e-3)     # rank 0's median (1.0, 1.8)
    assert r["t_step_here"] == pytest.approx(1.1e-3 + 1e-5 + 2e-6)
    assert r["t_comm_fdr"] == pytest.approx(0.5e-5 + 1e-6)
    assert r["imbalance_own"] == pytest.approx(260 / 250)
    assert r["imbalance_step"] == pytest.approx(1.1e-3 / np.mean([1.0e-3, 1.1e-3, 0.9e-3, 1.0e-3]))
    assert r["repeats"] == 1 and r["speedup_here"] == pytest.approx(1.0)


def test_speedup_is_against_the_series_fewest_nodes():
    rows = pd.DataFrame([_row(r, 4e-3, ranks=16) for r in range(16)] + [_row(r, 1e-3, ranks=32, sample="random")
                                                                        for r in range(20)])
    s = em.system_rows(rows).set_index("ranks")
    assert s.loc[32, "speedup_here"] == pytest.approx((4e-3 + 1e-5 + 2e-6) / (1e-3 + 1e-5 + 2e-6))
    assert s.loc[32, "efficiency_here"] == pytest.approx(s.loc[32, "speedup_here"] / 2)
    assert (s["base_nodes"] == 1).all()


def test_network_model_counts_node_boundaries_and_rounds():
    from dembench.model.comm import FDR_LATENCY, Network
    from dembench.parallel.layout import Message

    row = {"latency": 4e-6, "bandwidth": 5e9, "allreduce": 6e-6, "halo_per_row": 4e-8}
    here, fdr = Network.here(row), Network.fdr(row)
    gamma = 0.5 * (4e-8 - 104 / 5e9)
    inside = Message(0, 1, 1, None, 100, 0)          # rank 0 to rank 1: the same node of 16
    across = Message(0, 1, 16, None, 100, 50)        # rank 0 to rank 16: the next node
    assert here.refresh(0, [inside]) == pytest.approx(4e-6 + 100 * 104 / 5e9 + gamma * 100)
    assert fdr.refresh(0, [inside]) == here.refresh(0, [inside])
    assert fdr.refresh(0, [across]) == pytest.approx(FDR_LATENCY + 100 * 104 / 6.82e9 + gamma * 150)
    assert here.allreduce(1) == 0.0 and here.allreduce(2) == pytest.approx(6e-6)
    assert here.allreduce(64) == pytest.approx(6 * 6e-6)
    assert fdr.allreduce(64) == pytest.approx(4 * 6e-6 + 2 * FDR_LATENCY)   # 4 rounds in the node, 2 across


def test_check_compares_rank_steps_less_their_communication():
    from dembench.bench.emulate_check import compare

    measured = pd.DataFrame([dict(shape="sphere", search="cells", resolver="analytic", rank=r, n=20000, ranks=2,
                                  steps=10, warmup=2, repeat=k, t_neighbor=1e-3, t_resolution=1e-3, t_force=1e-3,
                                  t_integrate=1e-4, t_step=4e-3 + 1e-3 * k, t_comm=1e-3 * k, pairs=100.0,
                                  contacts=50.0, status="ok")
                             for r in (0, 1) for k in range(3)])
    emulated = pd.DataFrame([dict(shape="sphere", search="cells", resolver="analytic", rank=r, repeat=k,
                                  t_neighbor=1.1e-3, t_resolution=1e-3, t_force=1e-3, t_integrate=1e-4,
                                  t_step=4.4e-3, pairs=100.0, contacts=50.0, status="ok") for r in (0, 1) for k in range(3)])
    c = compare(measured, emulated)
    step = c[c["phase"] == "step"]
    assert len(step) == 2 and step["error"].values == pytest.approx([0.1, 0.1])
    assert c[c["phase"] == "neighbor"]["error"].values == pytest.approx([0.1, 0.1])
    assert (step["measured_self_error"] == 0).all() and (step["pairs_emulated"] == step["pairs_measured"]).all()


def test_a_bed_of_ten_million_is_laid_out_never_built():
    """The paper's largest bed: its geometry and grid resolve from the tile alone (no 10^7-body scene is
    built or refused for memory); a grid too thin for the border is reported infeasible, not an error."""
    p = em.EmulatedPoint("ellipsoid", 5000, (50, 40), "cells", "yan2010", 16384, "least-halo")
    mosaic, scene, skin, width, blocks, dims = em.point_geometry(p)
    assert mosaic.n == 10_000_000 and np.prod(dims) == 16384 and dims[2] == 1
    assert scene.generate.count == 5000                  # the tile's generator: the bed is never built whole
    thin = em.EmulatedPoint("ellipsoid", 2500, (1, 1), "cells", "yan2010", 1024, "least-halo")
    assert "thinner than the border" in em.infeasible(thin)
    assert em.infeasible(p) is None


def _scale(tmp_path, ratios, eff_brute=None):
    """An emulated_*.csv of 10^6 ellipsoids whose brute / cells step at 1, 2, 4 ... nodes is `ratios`."""
    rows = []
    for k, q in enumerate(ratios):
        nodes = 2 ** k
        for search, t in (("cells", 1e-3 / nodes), ("brute", q * 1e-3 / nodes)):
            rows.append(_row(0, t, ranks=16 * nodes, shape="ellipsoid", search=search, resolver="yan2010",
                             n=1_000_000, halo_here=0.0, t_reduction_modelled_here=0.0, t_reduction_modelled_fdr=0.0))
    path = tmp_path / "emulated_scale.csv"
    pd.DataFrame(rows).to_csv(path, index=False)
    from dembench.report.emulated_text import EmulatedScale

    return EmulatedScale(path)


def test_report_words_need_a_difference_beyond_the_emulations_level(tmp_path):
    from dembench.report.emulated_text import LEVEL

    s = _scale(tmp_path, [2.0, 1.3, 1.05, 0.95, 0.85])
    assert LEVEL == 0.10
    assert s.crossover("ellipsoid", 1_000_000) == 16                 # 0.95 is within the level: not a crossover
    assert s.crossover("ellipsoid", 1_000_000, below=1 + LEVEL) == 4
    assert s.crossover_words("ellipsoid", 1_000_000).startswith("from 16 nodes")
    flat = _scale(tmp_path, [1.5, 1.05, 0.95])
    assert "within 10%" in flat.crossover_words("ellipsoid", 1_000_000)
    table = flat.crossover_table()
    assert "| ellipsoid | 1,000,000 | 1–4 | 1.50 | 0.95 | 2 | never |" in table
    assert flat.superlinear_words("ellipsoid", 1_000_000) == "brute superlinear, the other not"   # 1.43 and 1
    near = _scale(tmp_path, [1.0, 0.95])                   # brute's efficiency 1.05: within the level
    assert near.superlinear_words("ellipsoid", 1_000_000) == "neither superlinear"


def test_cache_study_jump_and_bend_rules(tmp_path):
    from dembench.report.emulated_text import CacheStudy

    cgs = [50, 500, 5000, 20000]
    rows = [dict(shape="ellipsoid", search="cells", resolver="yan2010", cg=cg, cache=cache, rows=cg, halo=0,
                 ll_bytes=2 ** 21 if cache == "paper" else 2 ** 24, ll_ways=16, steps=1, Ir_per_particle_step=1e5,
                 ll_misses_per_particle_step=m)
            for cache, ms in (("here", [1, 1.5, 2.5, 9]), ("paper", [1, 3, 4, 5])) for cg, m in zip(cgs, ms)]
    (tmp_path / "cache_study.csv").write_text(pd.DataFrame(rows).to_csv(index=False))
    serial = pd.DataFrame([dict(shape="ellipsoid", search="cells", resolver="yan2010", n=cg, ranks=1, t_step=t * cg,
                                status="ok", repeat=0)
                           for cg, t in zip(cgs, [1e-5, 1.05e-5, 1.08e-5, 1.5e-5])])
    serial.to_csv(tmp_path / "serial.csv", index=False)
    c = CacheStudy(tmp_path / "cache_study.csv", tmp_path / "serial.csv", tmp_path / "none.csv", tmp_path / "no.csv")
    assert c.jump("cells", "here") == 20000 and c.jump("cells", "paper") == 500
    assert c.bend("cells") == 20000                                   # 1.08 -> 1.5: beyond 10%; 1.05 is not
    assert c.words("cells").endswith("the bend sits where this machine's misses jump")


def test_a_crossover_holds_at_every_node_count_after_it(tmp_path):
    s = _scale(tmp_path, [2.0, 0.8, 1.2, 0.85, 0.8])        # faster at 2 nodes, slower again at 4
    assert s.crossover("ellipsoid", 1_000_000) == 8

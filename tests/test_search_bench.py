"""bench-search: peers filtered to the search contract, rows, resume, the Markdown table."""
import numpy as np
import pytest

from dembench.bench import search_bench as sb
from dembench.search import STRATEGIES


@pytest.mark.parametrize("peer", sb.PEERS)
def test_peer_pairs_are_the_contract_pairs(peer):
    if not sb.peer_available(peer):
        pytest.skip(f"{peer} not installed (pip install -e '.[peers]')")
    x, r = sb.cloud_input(400)
    want = STRATEGIES["brute"]().pairs(x, r)
    assert np.array_equal(sb.peer_call(peer, x, r)(), want)


def test_bench_rows_resume_and_table(tmp_path, monkeypatch):
    monkeypatch.setattr(sb, "BUDGET", 0.002)
    monkeypatch.setattr(sb, "default_methods", lambda n: ["brute", "cells", "verlet", "verlet-static"])
    out = tmp_path / "bench.csv"
    rows = sb.bench(["cloud"], [60, 300], out=out, repeats=1)
    assert {(r["n"], r["method"]) for r in rows} == {(n, m) for n in (60, 300)
                                                    for m in ("brute", "cells", "verlet", "verlet-static")}
    assert all(r["seconds_per_call"] > 0 and r["pairs"] > 0 for r in rows)
    verlet = next(r for r in rows if r["method"] == "verlet" and r["n"] == 300)
    assert 0 < verlet["builds_per_call"] < 1          # drifting: rebuilt now and then, not every call
    assert sb.bench(["cloud"], [60, 300], out=out, repeats=1) == []      # finished points are skipped
    text = sb.markdown(sb.read_rows(out).to_dict("records"))
    assert "| 300 |" in text and "Crossover" in text


def test_bed_input_tiles_the_largest_bed_beyond_it(monkeypatch):
    import dembench.bench.beds as beds
    from dembench.particles import Particles

    rng = np.random.default_rng(0)
    small = Particles.build(np.arange(10), np.full((10, 6), 1e-3), rng.uniform(0, 0.01, (10, 3)), 2650.0)
    monkeypatch.setattr(beds, "settled_bed", lambda shape, n, seed, log=None: ({}, small, {}))
    monkeypatch.setattr(sb, "BED_MAX", 10)
    x, r = sb.bed_input(35)
    assert x.shape == (35, 3) and len(np.unique(x, axis=0)) == 35 and np.all(r == 1e-3)

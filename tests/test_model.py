"""The performance model (issue 11) on synthetic inputs with known answers."""
import math

import numpy as np
import pandas as pd
import pytest

from dembench.model.comm import ROW_BYTES, CommModel
from dembench.model.compute import ComputeTable
from dembench.model.halo import halo_rows, halo_volume, messages_per_step
from dembench.model.predict import best_dims, expected_max, measured_jitter, predict


def test_the_halo_of_a_box_split_in_two_is_one_slab_of_border_width_per_rank():
    sides = (2.0, 1.0, 1.0)
    assert halo_volume(sides, (1, 1, 1), 0.1) == 0.0
    assert halo_volume(sides, (2, 1, 1), 0.1) == pytest.approx(0.1 * 1.0 * 1.0)   # one face neighboured
    assert halo_rows(1000, sides, (2, 1, 1), 0.1) == pytest.approx(1000 / 2.0 * 0.1)
    assert messages_per_step((2, 1, 1)) == 1.0 and messages_per_step((1, 1, 1)) == 0.0


def test_ranks_grow_their_blocks_by_the_border_on_their_neighboured_sides_on_average():
    w = 0.1
    # 3 x 3 x 3 blocks of side 1: along each axis of 3 blocks, 4 neighboured faces among the 3 ranks' 6
    assert halo_volume((3.0, 3.0, 3.0), (3, 3, 3), w) == pytest.approx((1 + 4 / 3 * w) ** 3 - 1)
    assert messages_per_step((3, 3, 3)) == pytest.approx(3 * 4 / 3)


def _table():
    rows = pd.DataFrame([dict(shape="s", search="brute", resolver="r", cg=cg, t_step=1e-9 * cg ** 2, ranks=1,
                              status="ok") for cg in (100, 1000, 10000)]
                        + [dict(shape="s", search="cells", resolver="r", cg=cg, t_step=t, ranks=1, status="ok")
                           for cg, t in ((100, 1e-4), (1000, 2e-3), (10000, 1e-2))])
    return ComputeTable.from_rows(rows)


def test_compute_is_exact_at_the_measured_points_and_a_power_law_between_and_beyond():
    t = _table()
    assert t(("s", "brute", "r"), 1000) == pytest.approx(1e-3)
    assert t(("s", "brute", "r"), 3000) == pytest.approx(1e-9 * 3000 ** 2)        # the n^2 law recovered
    assert t(("s", "brute", "r"), 1e5) == pytest.approx(1e-9 * 1e10)               # and extrapolated
    assert t(("s", "cells", "r"), 3000) == pytest.approx(2e-3 * 3 ** math.log10(5))   # the segment's power law
    with pytest.raises(KeyError, match="no measured compute"):
        t(("x", "brute", "r"), 10)


def test_communication_is_latency_per_message_plus_bytes_over_bandwidth_and_log_p_reductions():
    c = CommModel(latency=2e-6, bandwidth=1e9, allreduce=3e-6)
    assert c.halo(1000, 2) == pytest.approx(2 * 2e-6 + 1000 * ROW_BYTES / 1e9)
    assert c.halo(1000, 0) == 0.0
    assert c.reduction(1) == 0.0 and c.reduction(2) == pytest.approx(3e-6) and c.reduction(1024) == pytest.approx(3e-5)
    slow = CommModel.from_row({"latency": 2e-6, "bandwidth": 1e10, "allreduce": 3e-6, "halo_per_row": 2e-8})
    assert slow.halo(1000, 1) == pytest.approx(2e-6 + 1000 * 2e-8)      # packing dominates the wire's 1e-8


def test_a_prediction_adds_the_halo_to_the_rank_load_and_shows_brute_superlinear():
    t, c = _table(), CommModel(1e-6, 1e10, 1e-6)
    one = predict(t, c, ("s", "brute", "r"), 10000, 1, (1.0, 1.0, 1.0), 0.01)
    two = predict(t, c, ("s", "brute", "r"), 10000, 2, (1.0, 1.0, 1.0), 0.01)
    assert one.halo == 0.0 and one.comm == 0.0 and one.t_step == pytest.approx(0.1)
    assert two.cg == 5000 and two.halo == pytest.approx(10000 * 0.01)
    assert two.compute == pytest.approx(1e-9 * 5100 ** 2)
    assert one.t_step / two.t_step > 2.0                                # superlinear: n^2 per rank


def test_the_best_grid_splits_a_flat_bed_along_its_long_sides_and_refuses_blocks_thinner_than_the_border():
    sides = (1.0, 1.0, 0.1)
    assert best_dims(4, sides, 0.01) == (2, 2, 1)                        # not across the thin side
    assert best_dims(8, (1.0, 1.0, 1.0), 0.01) == (2, 2, 2)
    assert best_dims(64, sides, 0.2) is None                             # 1/8 = 0.125 < 0.2 along x or y
    with pytest.raises(ValueError, match="thinner than the border"):
        predict(_table(), CommModel(1e-6, 1e10, 1e-6), ("s", "cells", "r"), 1000, 64, sides, 0.2)


def test_the_wait_for_the_slowest_rank_grows_with_the_expected_maximum_of_the_ranks():
    assert expected_max(1) == 0.0 and expected_max(2) == pytest.approx(0.564, abs=0.03)   # exact 1/sqrt(pi)
    assert expected_max(1024) == pytest.approx(3.2, abs=0.1)
    t, c = _table(), CommModel(1e-6, 1e10, 1e-6)
    quiet = predict(t, c, ("s", "cells", "r"), 10000, 16, (1.0, 1.0, 1.0), 0.01)
    noisy = predict(t, c, ("s", "cells", "r"), 10000, 16, (1.0, 1.0, 1.0), 0.01, jitter=0.02)
    assert noisy.wait == pytest.approx(0.02 * expected_max(16) * quiet.compute)
    assert noisy.comm - quiet.comm == pytest.approx(noisy.wait)


def test_jitter_is_read_back_from_a_measured_wait():
    rows = pd.DataFrame([dict(experiment="e", shape="s", search="cells", resolver="r", n=1000, ranks=2, status="ok",
                              t_step=0.1 + 0.002 + 0.564 * 0.03 * 0.1, t_comm=0.002 + 0.564 * 0.03 * 0.1,
                              t_reduction=0.001 + 0.564 * 0.03 * 0.1)])
    assert measured_jitter(rows, allreduce=0.001) == pytest.approx(0.03 * 0.564 / expected_max(2), rel=1e-6)


def test_the_model_table_6_reports_speedup_relative_to_one_node_beside_the_papers_ratio():
    from dembench.report import model_table6

    rows = [dict(shape="ellipsoid", resolver="yan2010", n=1_000_000, search=s, nodes=k, ranks=16 * k,
                 cg=1_000_000 / (16 * k), t_step=t, overhead_pct=5.0, status="ok")
            for s, k, t in (("brute", 1, 4.0), ("brute", 2, 1.0), ("cells", 1, 2.0), ("cells", 2, 1.0))]
    text = model_table6(pd.DataFrame(rows))
    line = [ln for ln in text.splitlines() if ln.startswith("| 2 |")][0].split("|")
    assert line[6].strip() == "4" and line[8].strip() == "2"            # brute speedup 4, efficiency 2
    assert line[12].strip() == "1.00" and line[13].strip() == "1.17"    # ours, the paper's brute / cells
    with pytest.raises(ValueError, match="no valid rows"):
        model_table6(pd.DataFrame(rows).assign(status="invalid"))


def test_dembench_model_writes_predictions_and_the_validation_from_the_tables(tmp_path, monkeypatch):
    """End to end on synthetic tables and a fake cached bed: predictions at the spec's scales, one
    validation row per measured multi-rank point, the crossover line."""
    from click.testing import CliRunner

    from dembench.bench.beds import BED_PROTOCOL
    from dembench.cli import main
    from dembench.io.hdf5 import write_particles
    from dembench.particles import Particles

    monkeypatch.setenv("DEMBENCH_CACHE", str(tmp_path / "cache"))
    beds = tmp_path / "cache" / "beds"
    beds.mkdir(parents=True)
    rng = np.random.default_rng(0)
    for n in (2000, 20000):
        box = {"lo": [0.0, 0.0, 0.0], "hi": [0.05 * (n / 2000) ** 0.5, 0.05 * (n / 2000) ** 0.5, 0.01]}
        x = rng.uniform(box["lo"], box["hi"], (n, 3))
        write_particles(beds / f"sphere-n{n}-seed1-p{BED_PROTOCOL}.h5",
                        Particles.build(np.arange(n), np.full((n, 6), 1e-3), x, 2650.0), {"scene": {"box": box},
                                                                                            "info": {}})
    src = tmp_path / "results"
    src.mkdir()
    phases = dict(t_neighbor=0.4, t_resolution=0.3, t_force=0.2, t_integrate=0.05)
    serial = [dict(experiment="s", shape="sphere", search=s, resolver="analytic", n=cg, ranks=1, cg=cg, status="ok",
                   t_step=f * cg ** e, **{k: v * f * cg ** e for k, v in phases.items()})
              for s, f, e in (("brute", 1e-9, 2.0), ("cells", 1e-7, 1.0)) for cg in (50, 500, 5000, 20000)]
    pd.DataFrame(serial).to_csv(src / "paper_serial.csv", index=False)
    par = [dict(experiment="parallel-strong", shape="sphere", search="cells", resolver="analytic", n=2000, ranks=2,
                cg=1000, status="ok", t_step=1.1e-4, t_comm=1e-5, t_reduction=5e-6, halo_mean=100)]
    pd.DataFrame(par).to_csv(src / "parallel_strong.csv", index=False)
    pd.DataFrame(columns=list(par[0])).to_csv(src / "parallel_weak.csv", index=False)
    pd.DataFrame([dict(latency=2e-6, bandwidth=1e10, allreduce=3e-6, halo_per_row=2e-8)]).to_csv(src / "comm.csv",
                                                                                                   index=False)
    spec = tmp_path / "model.toml"
    spec.write_text('n = [2000, 100000]\nnodes = [1, 2]\nranks_per_node = 4\nmeasured_n = 20000\n'
                    'measured_ranks = [1, 2]\nseries = [["sphere", "analytic"]]\nsearches = ["brute", "cells"]\n')
    out, check = tmp_path / "model.csv", tmp_path / "check.csv"
    res = CliRunner().invoke(main, ["model", "--spec", str(spec), "--from", str(src), "--out", str(out),
                                    "--validation", str(check)])
    assert res.exit_code == 0, res.output
    model = pd.read_csv(out)
    assert set(model["n"]) == {2000, 100000, 20000} and set(model["search"]) == {"brute", "cells"}
    ok = model[model["status"] == "ok"]
    assert (ok[ok["ranks"] == 1]["speedup"] == 1.0).all() and (ok["kappa"] == ok["t_step"] - ok["phi"] / ok["ranks"]).all()
    val = pd.read_csv(check)
    assert len(val) == 1 and val["error"].notna().all()
    assert "sphere (analytic), n = 100,000:" in res.output

"""Tables 1-5 from sweep rows: medians, ratios and the paper's values in the right cells."""
import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner

from dembench import paths

from dembench.cli import main
from dembench.report import table


def _rows():
    rows = []
    for shape, resolver in (("sphere", "analytic"), ("ellipsoid", "yan2010"), ("ellipsoid", "support"),
                            ("poly-ellipsoid", "yan2010"), ("poly-ellipsoid", "support")):
        scale = {"sphere": 1.0, "ellipsoid": 10.0, "poly-ellipsoid": 15.0 if resolver == "yan2010" else 3.0}[shape]
        for cg in (50, 2000):
            for search, nb in (("brute", 4.0), ("cells", 1.0)):
                for repeat, jitter in enumerate((1.0, 1.1, 0.9)):
                    t_nb = nb * cg * 1e-7 * jitter
                    t_res = scale * cg * 1e-7
                    rows.append(dict(experiment="t", shape=shape, resolver=resolver, search=search, cg=cg,
                                     repeat=repeat, t_neighbor=t_nb, t_resolution=t_res, t_step=t_nb + t_res,
                                     nsf=t_nb / (t_nb + t_res), pairs=1, contacts=1, status="ok", host="h",
                                     cpu="c", version="v", git="g"))
    rows.append({**rows[0], "repeat": 3, "t_step": 12345.0, "status": "failed"})     # ignored
    return pd.DataFrame(rows)


def test_table2_has_medians_ratios_and_the_papers_values():
    text = table(2, _rows())
    line = next(l for l in text.splitlines() if l.startswith("| ellipsoid | yan2010 | brute |"))
    # median step at CG 2000: (4 + 10) * 2000e-7 s = 2.8 ms; the paper's ellipsoid brute at 2000: 271 ms
    assert "2.8 (271)" in line
    ratio = next(l for l in text.splitlines() if l.startswith("| ellipsoid | yan2010 | **brute / cells** |"))
    cell = ratio.split("|")[5].strip()                      # CG 2000: ratio [bootstrap interval] (paper's)
    value, interval, theirs = cell.split(" ", 1)[0], cell[cell.index("[") + 1:cell.index("]")], cell.split("(")[1]
    assert value == f"{14 / 11:.3f}" and theirs == "1.155)"            # the ratio the paper prints
    lo, hi = (float(v) for v in interval.split(", "))
    assert lo <= 14 / 11 <= hi and hi - lo < 0.5
    support = next(l for l in text.splitlines() if l.startswith("| ellipsoid | support | brute |"))
    assert "(" not in support.split("|")[4], "the paper's values belong to its own resolver's rows only"
    assert "12,345" not in text


def test_table1_is_nsf_in_percent_and_table5_has_shape_ratios():
    t1 = table(1, _rows())
    line = next(l for l in t1.splitlines() if l.startswith("| poly-ellipsoid | yan2010 | cells |"))
    assert f"{100 / 16:.2f} (0.30)" in line
    fast = next(l for l in t1.splitlines() if l.startswith("| poly-ellipsoid | support | cells |"))
    assert f"{100 / 4:.2f} |" in fast and "(" not in fast, "the paper's values beside its own method's rows only"
    t5 = table(5, _rows())
    ratio = next(l for l in t5.splitlines() if l.startswith("| **poly-ellipsoid / ellipsoid** | paper's | cells |"))
    assert f"{16 / 11:.2f}" in ratio


def test_table_command_reads_a_csv_and_writes_markdown(tmp_path):
    src = tmp_path / "rows.csv"
    _rows().to_csv(src, index=False)
    res = CliRunner().invoke(main, ["table", "3", "--from", str(src), "--out", str(tmp_path / "tables")])
    assert res.exit_code == 0, res.output
    assert "Table 3" in res.output and (tmp_path / "tables" / "table3.md").exists()
    res = CliRunner().invoke(main, ["table", "7", "--from", str(src)])
    assert res.exit_code == 2 and "no weak-scaling rows" in res.output


def test_a_table_reads_the_study_that_defines_it_and_a_users_csv_writes_beside_it(tmp_path, monkeypatch):
    results = tmp_path / "results"
    results.mkdir()
    _rows().to_csv(results / "paper_serial.csv", index=False)
    (results / "zz_newer.csv").write_text((results / "paper_serial.csv").read_text().replace("paper", "other"))
    res = CliRunner().invoke(main, ["table", "1", "--results", str(results)])
    assert res.exit_code == 0, res.output
    assert f"from {results / 'paper_serial.csv'}" in res.output and (results / "tables" / "table1.md").exists()
    monkeypatch.setenv("DEMBENCH_RESULTS", str(results))
    mine = tmp_path / "mine.csv"
    _rows().to_csv(mine, index=False)
    before = (results / "tables" / "table1.md").read_bytes()
    res = CliRunner().invoke(main, ["table", "2", "--from", str(mine)])
    assert res.exit_code == 0, res.output
    assert (tmp_path / "mine-table2.md").exists() and not (results / "tables" / "table2.md").exists()
    assert (results / "tables" / "table1.md").read_bytes() == before
    res = CliRunner().invoke(main, ["table", "6", "--results", str(results)])
    assert res.exit_code == 2 and "parallel_strong.csv: no such file" in res.output
    res = CliRunner().invoke(main, ["table", "6"])            # not in the runs folder: the committed study
    assert res.exit_code == 0, res.output
    assert f"from {paths.REFERENCE / 'parallel_strong.csv'}" in res.output
    assert (results / "tables" / "table6.md").exists()


def test_unknown_table_is_refused():
    with pytest.raises(ValueError, match="table = 8: allowed: 1, 2, 3, 4, 5, 6, 7"):
        table(8, _rows())
    with pytest.raises(ValueError, match="table = 6: no strong-scaling rows"):
        table(6, _rows())


def _scaling_rows(mode):
    """brute and cells on 1, 2 and 4 ranks; one rank 8 (brute) and 4 (cells) ms per step, 3 repeats."""
    rows = []
    for search, t1 in (("brute", 8e-3), ("cells", 4e-3)):
        for p, speedup in ((1, 1.0), (2, 1.6), (4, 2.0)):
            for repeat, jitter in enumerate((1.0, 1.1, 0.9) if p == 1 else (1.0, 1.0, 1.0)):
                n = 20000 if mode == "strong" else 5000 * p
                t = t1 * jitter / speedup if mode == "strong" else t1 * jitter * speedup
                rows.append(dict(experiment="x", scaling=mode, shape="ellipsoid", resolver="support",
                                 search=search, n=n, ranks=p, cg=n // p, repeat=repeat, t_step=t, t_step_mean=t,
                                 t_neighbor=0.5 * t, t_comm=0.1 * t, t_comm_mean=0.25 * t if p > 1 else 0.0,
                                 halo_mean=1000.0 * (p > 1), status="ok", oversubscribed=p > 2, host="h",
                                 cpu="c", version="v", git="g", cores=2))
    return pd.DataFrame(rows)


def test_scaling_columns_follow_the_definitions():
    from dembench.bench.scaling import with_scaling

    strong = with_scaling(_scaling_rows("strong"))
    two = strong[(strong.ranks == 2) & (strong.search == "cells")].iloc[0]
    assert two.speedup == pytest.approx(1.6) and two.efficiency == pytest.approx(0.8)
    assert two.overhead_pct == pytest.approx(25.0)
    one = strong[(strong.ranks == 1)]
    assert one.overhead_pct.eq(0.0).all() and np.allclose(one.speedup, [1.0, 1 / 1.1, 1 / 0.9] * 2)
    weak = with_scaling(_scaling_rows("weak"))          # time per step grows 1.6x at 2 ranks
    two = weak[(weak.ranks == 2) & (weak.search == "brute")].iloc[0]
    assert two.efficiency == pytest.approx(1 / 1.6) and two.speedup == pytest.approx(2 / 1.6)


def test_table6_has_speedups_efficiencies_the_pair_argument_and_the_papers_table():
    text = table(6, _scaling_rows("strong"))
    line = next(l for l in text.splitlines() if l.startswith("| ellipsoid | support | 20,000 | 2 |"))
    cells = [c.strip() for c in line.split("|")[1:-1]]
    assert cells[4:14] == ["10,000", "5", "2.5", "1.6", "1.6", "0.8", "0.8", "25.0", "25.0", "2"], cells
    own, halo = 10000, 1000.0
    assert cells[14] == f"1.60 ({20000 * 19999 / 2 / (own * (own - 1) / 2 + own * halo):.2f})"
    assert "| 4 (oversubscribed) |" in text
    assert "| 64 | 1,024 | 976 | 134.3 | 171.9 |" in text        # the paper's 1M-ellipsoid table below
    weak = table(7, _scaling_rows("weak"))
    line = next(l for l in weak.splitlines() if l.startswith("| ellipsoid | support | 5,000 | 2 |"))
    assert "| 10,000 | 12.8 | 6.4 | 0.625 | 0.625 |" in line


def test_the_committed_tables_are_what_the_committed_csvs_give():
    """results/tables/table1.md ... table7.md: rebuilt from the study that defines each (make tables, make
    parallel); a table edited by hand, or left behind by a changed CSV or table builder, fails here."""
    from dembench import paths
    from dembench.io.store import read_sweep_rows

    results = paths.CHECKOUT / "results"
    beside = read_sweep_rows(results / "paper_code_beds.csv")
    for k in range(1, 8):
        rows = read_sweep_rows(paths.study_csv(paths.TABLE_STUDY[k], results))
        committed = (results / "tables" / f"table{k}.md").read_text()
        assert committed == table(k, rows, beside if k <= 5 else None) + "\n", \
            f"table{k}.md differs from what its CSV gives: make tables"
    from dembench.io.store import read_rows
    from dembench.report import model_table6
    from dembench.report.tables import emulated_table6

    model = read_rows(results / "model.csv")
    for n, name in ((1_000_000, "table6_model.md"), (150_000, "table6_model_150000.md")):
        assert (results / "tables" / name).read_text() == model_table6(model, n=n) + "\n", \
            f"{name} differs from what model.csv gives: make model-reference"
    emulated = emulated_table6(read_rows(results / "emulated_scale.csv"), model, "ellipsoid", "yan2010", 1_000_000)
    assert (results / "tables" / "table6_emulated.md").read_text() == emulated + "\n", \
        "table6_emulated.md differs from what emulated_scale.csv gives: make emulate"


def test_a_table_of_rows_on_two_bed_protocols_is_refused():
    rows = pd.DataFrame(_rows())
    mixed = pd.concat([rows.assign(protocol=1), rows.assign(protocol=2)], ignore_index=True)
    with pytest.raises(ValueError, match="rows on beds of protocols 1, 2: a table is built from one protocol's rows"):
        table(2, mixed)
    assert table(2, rows.assign(protocol=2))

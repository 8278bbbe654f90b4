"""Tables 1-5 from sweep rows: medians, ratios and the paper's values in the right cells."""
import pandas as pd
import pytest
from click.testing import CliRunner

from dembench.cli import main
from dembench.report import table


def _rows():
    rows = []
    for shape, resolver in (("sphere", "analytic"), ("ellipsoid", "yan2010"), ("ellipsoid", "support"),
                            ("poly-ellipsoid", "support")):
        scale = {"sphere": 1.0, "ellipsoid": 10.0, "poly-ellipsoid": 15.0}[shape]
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
    assert f"{14 / 11:.3f} ({0.271 / 0.235:.3f})" in ratio
    support = next(l for l in text.splitlines() if l.startswith("| ellipsoid | support | brute |"))
    assert "(" not in support.split("|")[4], "the paper's values belong to its own resolver's rows only"
    assert "12,345" not in text


def test_table1_is_nsf_in_percent_and_table5_has_shape_ratios():
    t1 = table(1, _rows())
    line = next(l for l in t1.splitlines() if l.startswith("| poly-ellipsoid | support | cells |"))
    assert f"{100 / 16:.2f} (0.30)" in line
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
    assert res.exit_code == 2


def test_unknown_table_is_refused():
    with pytest.raises(ValueError, match="table = 6"):
        table(6, _rows())

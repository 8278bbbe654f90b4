"""The paper's numbers as data: shapes of the tables and the ratios the paper states in its text."""
from pathlib import Path

import pytest

from dembench import paper


def test_tables_have_every_cell():
    assert len(paper.table(1)) == 4 * 5 and len(paper.table(2)) == 4 * 5
    for k in (3, 4, 5):
        assert len(paper.table(k)) == 6 * 4
    assert len(paper.table(6)) == 12
    with pytest.raises(ValueError, match="allowed: 1, 2, 3, 4, 5, 6"):
        paper.table(7)


PAPER_TEXT = Path(__file__).resolve().parents[2] / "shared" / "paper" / "yan-regueiro-neighbor-search.md"
PRINTED = Path(__file__).resolve().parent / "data" / "paper_table_rows.txt"


def test_every_paper_number_is_the_papers_printed_digits():
    """paper.py's strings rebuild the paper's table rows exactly (tests/data/paper_table_rows.txt holds them as the
    paper prints them), no tolerance; where the paper's text is at hand, every row is found in it, as printed."""
    rows = PRINTED.read_text().splitlines()
    assert paper.printed_lines() == rows
    if PAPER_TEXT.is_file():
        text = PAPER_TEXT.read_text().splitlines()
        missing = [r for r in rows if r not in text]
        assert not missing, f"not in the paper's text as printed: {missing}"


def test_the_crossovers_are_the_papers_words():
    if not PAPER_TEXT.is_file():
        pytest.skip(f"the paper's text is not at {PAPER_TEXT}")
    text = PAPER_TEXT.read_text().splitlines()
    for (shape, n), nodes in paper.CROSSOVER_NODES.items():
        line = next(l for l in text if f"plotted in {paper.CROSSOVER_FIGURE[shape]}" in l)
        size = "150k" if n == 150_000 else "1M"
        said = line.split(f"particles for {size}")[0] if size == "150k" else line.split("for 150k particles")[1]
        assert f"but faster using {nodes} nodes" in said, (shape, n)


def test_a_changed_digit_is_caught(monkeypatch):
    changed = dict(paper.OVERALL_RATIO, ellipsoid=("0.986",) + paper.OVERALL_RATIO["ellipsoid"][1:])
    monkeypatch.setattr(paper, "OVERALL_RATIO", changed)
    assert paper.printed_lines() != PRINTED.read_text().splitlines()


def test_ratios_the_paper_prints_and_those_derived():
    assert paper.printed_ratio(2, "ellipsoid", 50) == 0.984            # printed; its times give 0.986
    assert paper.printed_ratio(5, "poly-ellipsoid", 2000, "cells") == 5.5
    assert paper.printed_ratio(3, "ellipsoid", 150) is None             # Table 3 prints no brute / cells
    t6 = paper.table(6).set_index("nodes")
    assert t6.wall_ratio[1] == 1.49 and t6.wall_ratio[1024] == 0.87
    assert float(paper.TABLE6_AVERAGE["speedup_ratio"]) == 1.5


def test_the_readmes_python_example_runs(monkeypatch, capsys):
    """The README's "Use from Python" block, run as written from the repository root."""
    import re
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    readme = (root / "README.md").read_text()
    section = readme.split("## Use from Python", 1)[1]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    monkeypatch.chdir(root)
    exec(compile(code, "README.md", "exec"), {})
    out = capsys.readouterr().out.splitlines()
    v = [float(x) for x in out[0].strip("[]").split()]
    assert abs(v[0] - 0.075) < 0.005 and abs(v[1] - 0.425) < 0.005, out       # the collision happened
    assert abs(float(out[2].split()[0]) - 1e-5) < 1e-9 and "Table 1" in out[3], out

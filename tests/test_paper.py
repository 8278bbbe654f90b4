"""The paper's numbers as data: shapes of the tables and the ratios the paper states in its text."""
import pytest

from dembench import paper


def test_tables_have_every_cell():
    assert len(paper.table(1)) == 4 * 5 and len(paper.table(2)) == 4 * 5
    for k in (3, 4, 5):
        assert len(paper.table(k)) == 6 * 4
    assert len(paper.table(6)) == 12
    with pytest.raises(ValueError, match="allowed: 1, 2, 3, 4, 5, 6"):
        paper.table(7)


def test_text_ratios_follow_from_the_tables():
    t2 = paper.table(2).pivot_table(index=["shape", "cg"], columns="search", values="t_step")
    ratio = t2["brute"] / t2["cells"]
    assert ratio[("ellipsoid", 50)] == pytest.approx(0.984, abs=3e-3)  # the table rounds to 3 digits
    assert ratio[("ellipsoid", 5000)] == pytest.approx(1.401, abs=2e-3)
    t4 = paper.table(4).pivot_table(index=["search", "cg"], columns="shape", values="t_resolution")
    assert (t4["poly-ellipsoid"] / t4["ellipsoid"]).mean() == pytest.approx(5.5, abs=0.2)
    t6 = paper.table(6).set_index("nodes")
    assert (t6.wall_brute / t6.wall_cells)[1] == pytest.approx(1.49, abs=0.01)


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

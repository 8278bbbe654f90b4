"""`dembench figures` and `dembench render`: every figure from small fixture tables (subsets of the
committed result CSVs), byte-identical on a second run; a snapshot picture likewise."""
import shutil
from pathlib import Path

import numpy as np
import pytest
import pandas as pd
from click.testing import CliRunner

from dembench.cli import main
from dembench.report.figures import FIGURES

RESULTS = Path(__file__).resolve().parents[1] / "results"


def _fixture(tmp_path: Path) -> Path:
    src = tmp_path / "results"
    src.mkdir()
    serial = pd.read_csv(RESULTS / "paper_serial.csv")
    serial[serial["cg"].isin([150, 2000])].to_csv(src / "paper_serial.csv", index=False)
    for name in ("parallel_strong.csv", "parallel_weak.csv", "parallel_weak_replicated.csv", "resolver_cost.csv", "energy_drift.csv",
                 "resolver_accuracy.csv", "timestep.csv", "skin.csv", "resting.csv", "bed_stability.csv", "impact.csv", "representation.csv"):
        shutil.copy(RESULTS / name, src / name)
    for name in ("emulated_scale.csv", "cache_study.csv", "model.csv"):     # the emulation's, where committed
        if (RESULTS / name).exists():
            shutil.copy(RESULTS / name, src / name)
    weak = pd.read_csv(src / "parallel_weak.csv")
    weak[weak["shape"] == "sphere"].to_csv(src / "parallel_weak.csv", index=False)
    (src / "snapshots").mkdir()
    from dembench.io.hdf5 import read_particles, write_particles

    bed, attrs = read_particles(RESULTS / "snapshots" / "ellipsoid-bed-500.h5")
    write_particles(src / "snapshots" / "small.h5", bed.take(np.arange(60)), attrs)
    return src


def test_figures_are_drawn_from_the_tables_alone_without_overlapping_labels_and_repeat_byte_for_byte(
        tmp_path, monkeypatch):
    """One render of every figure from the fixture tables, each figure's texts' boxes checked pairwise as its
    PNG is drawn (figures.label_overlaps), then three figures drawn again, byte for byte the same."""
    import dembench.report.figures as figures
    import dembench.report.palette as palette

    src = _fixture(tmp_path)
    out = tmp_path / "figures"
    found, drawn = [], []
    original = palette.png_bytes

    def checked(fig):
        drawn.append(fig)
        found.extend(figures.label_overlaps(fig))
        return original(fig)

    monkeypatch.setattr(figures, "png_bytes", checked)        # figures.py's own name for it
    monkeypatch.setattr(palette, "png_bytes", checked)        # render.py reads it from palette when it draws
    res = CliRunner().invoke(main, ["figures", "--from", str(src), "--out", str(out)])
    assert res.exit_code == 0, res.output
    assert len(drawn) >= 16 and not found, f"overlapping labels: {found}"
    names = sorted(p.name for p in out.glob("*.png"))
    drawable = [name for name, inputs, _ in FIGURES if all((src / f).exists() for f in inputs if not f.startswith("?"))]
    assert len(drawable) >= 15 and names == sorted([f"{name}.png" for name in drawable] + ["bed_small.png"])
    first = {n: (out / n).read_bytes() for n in names}
    assert all(len(b) > 10_000 and b[:8] == b"\x89PNG\r\n\x1a\n" for b in first.values())
    for csv in src.glob("*.csv"):                    # the second run: three figures, not all of them again
        if csv.name not in ("paper_serial.csv", "parallel_strong.csv", "model.csv"):
            csv.unlink()
    res = CliRunner().invoke(main, ["figures", "--from", str(src), "--out", str(out)])
    assert res.exit_code == 0, res.output
    again = [n for n in names if n.startswith(("fig06", "fig11_wall", "bed_"))]
    assert len(again) == 3 and all((out / n).read_bytes() == first[n] for n in again), "a second run changed a figure"


def test_a_missing_table_skips_its_figures_and_says_so(tmp_path):
    src = _fixture(tmp_path)
    for csv in src.glob("*.csv"):                   # one cheap figure left to draw
        if csv.name != "skin.csv":
            csv.unlink()
    res = CliRunner().invoke(main, ["figures", "--from", str(src), "--out", str(tmp_path / "f")])
    assert res.exit_code == 0 and "fig17_weak_scaling: skipped (no parallel_weak_replicated.csv" in res.output
    assert (tmp_path / "f" / "skin_rule.png").exists()
    assert not (tmp_path / "f" / "fig17_weak_scaling.png").exists()


def test_render_colours_by_contacts_or_speed_and_refuses_other_fields(tmp_path):
    from dembench.report.render import contact_counts, render
    from dembench.io.hdf5 import read_particles

    src = _fixture(tmp_path)
    snap = src / "snapshots" / "small.h5"
    particles, _ = read_particles(snap)
    counts = contact_counts(particles)
    assert counts.shape == (60,) and counts.sum() % 2 == 0 and counts.max() > 0   # each contact twice
    a = render(snap, tmp_path / "a.png", color_by="speed").read_bytes()
    b = render(snap, tmp_path / "b.png", color_by="speed").read_bytes()
    assert a == b
    res = CliRunner().invoke(main, ["render", str(snap), "-o", str(tmp_path / "c.png"), "--color-by", "mass"])
    assert res.exit_code == 2 and "mass" in res.output


def test_a_figure_is_not_drawn_from_rows_of_two_kinds_of_bed(tmp_path):
    """A user's CSV with rows on beds of both protocols: the serial figures are skipped, saying why."""
    serial = pd.read_csv(RESULTS / "paper_serial.csv")
    rows = serial[(serial["cg"] == 150) & (serial["shape"] == "ellipsoid")]
    both = pd.concat([rows.assign(protocol=1), rows.assign(protocol=2)])
    both.to_csv(tmp_path / "mine.csv", index=False)
    res = CliRunner().invoke(main, ["figures", "--from", str(tmp_path / "mine.csv"), "--out", str(tmp_path / "f")])
    assert res.exit_code != 0 or "fig06_nsf.png" not in res.output, res.output
    assert "rows on beds of protocols 1, 2; a figure is drawn from one kind" in res.output, res.output


def test_two_labels_in_one_place_are_caught():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from dembench.report.figures import label_overlaps

    fig, ax = plt.subplots()
    ax.text(0.5, 0.5, "one label")
    ax.text(0.52, 0.5, "another label")
    assert label_overlaps(fig) == [("one label", "another label")]
    plt.close(fig)


@pytest.mark.long
def test_every_committed_figure_says_what_its_csvs_give(tmp_path):
    """Every figure drawn again from the committed CSVs says what the committed one says: its titles, labels,
    ticks, legend and footer (row count, commit, sittings) as results/figures/texts.json records them."""
    import json

    from dembench.report.figures import render_all

    render_all(RESULTS, tmp_path)
    committed = json.loads((RESULTS / "figures" / "texts.json").read_text())
    again = json.loads((tmp_path / "texts.json").read_text())
    assert sorted(again) == sorted(committed), "a figure is missing or new: make figures"
    stale = [name for name in committed if committed[name] != again[name]]
    assert not stale, f"figures whose texts are not what their CSVs give: {stale}: make figures"

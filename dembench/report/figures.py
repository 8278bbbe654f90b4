"""The paper's figures redrawn from measured tables, and the ones it lacked: each figure a pure function of
the result CSVs (no simulation is run), written as PNG deterministically (Agg, fixed fonts and sizes, no
timestamps in the file): the same CSVs give the same bytes.

    fig06_nsf                NSF vs CG, three shapes, brute and cells (the paper's Figs. 6 and 8)
    fig07_phase_shares       phase time shares at CG 2,000 per shape and search (Fig. 7)
    fig09_neighbor_time      neighbor-estimate time vs CG, ellipsoids and poly-ellipsoids (Fig. 9)
    fig10_resolution_time    contact-resolution time vs CG (Fig. 10)
    fig11_wall_vs_ranks      wall time per step vs ranks, log and log-log (Figs. 11-12)
    fig13_overhead           parallel overhead % vs ranks, by shape and by search (Figs. 13-14)
    fig15_speedup            speedup and efficiency vs ranks, with the ideal line (Figs. 15-16)
    fig17_weak_scaling       weak scaling: time per step and per-rank throughput vs ranks (Figs. 17-18)
    speed_accuracy           cost per candidate pair against energy error, per resolver (ours)
    resolver_pareto          cost against force error, and depth error against overlap, for every resolver
                             and its weaker variants (issue 10)
    timestep_accuracy        energy error against dt / dt_crit and against cost (issue 10)
    skin_rule                Verlet skin and rebuild rule against cost and missed contacts (issue 10)
    stability_map            outcome by shape, resolver and dt / dt_crit; resting pairs and beds by resolver
    impact_energy            energy change of elastic impacts by resolver, shape, pose and grain size
    representation_ladder    sphere / clumps / ellipsoid: contact error, and bulk error against cost
    superquadric_contact     the superquadric's depth error against overlap and cost per pair, beside the
                             ellipsoid's (issue 34)
    fig11_emulated ... fig17_emulated_weak, cache_study
                             the paper's Figs. 11-18 at its scales by emulation, and the cache study
                             (report/emulated_figures.py)
    bed_<snapshot>           a picture of each snapshot under snapshots/ (render.py)

The paper's figures are drawn by paper_figures.py, ours by accuracy_figures.py and emulated_figures.py, with
the parts they share in figure_parts.py; FIGURES below lists them all with the CSVs each reads.

Every figure names the machine and the repeats it was measured with; error bars span the repeats (min to
max around the median). The performance model (issue 11) adds its curves to Figs. 11 and 15 by writing
`model.csv` beside the sweep CSVs (columns shape, resolver, search, ranks, t_step, speedup, efficiency);
until then they show the measured points only. Inputs named "?file" are optional.
"""
from __future__ import annotations

from pathlib import Path

import pandas as pd

from ..io.atomic import atomic_write_bytes, atomic_write_text
from ..io.store import ok_rows
from .accuracy_figures import impact_energy, representation_ladder, resolver_pareto, skin_rule, speed_accuracy, stability_map, superquadric_contact, timestep_accuracy
from .emulated_figures import FIGURES as EMULATED_FIGURES
from .palette import RC, png_bytes
from .paper_figures import fig06_nsf, fig07_phase_shares, fig09_neighbor_time, fig10_resolution_time, fig11_wall_vs_ranks, fig13_overhead, fig15_speedup, fig17_weak_scaling


# ---- the registry and the writer ----------------------------------------------------------------------------
FIGURES = (
    ("fig06_nsf", ("paper_serial.csv",), fig06_nsf),
    ("fig07_phase_shares", ("paper_serial.csv",), fig07_phase_shares),
    ("fig09_neighbor_time", ("paper_serial.csv",), fig09_neighbor_time),
    ("fig10_resolution_time", ("paper_serial.csv",), fig10_resolution_time),
    ("fig11_wall_vs_ranks", ("parallel_strong.csv", "?model.csv"), fig11_wall_vs_ranks),
    ("fig13_overhead", ("parallel_strong.csv",), fig13_overhead),
    ("fig15_speedup", ("parallel_strong.csv", "?model.csv"), fig15_speedup),
    ("fig17_weak_scaling", ("parallel_weak_replicated.csv",), fig17_weak_scaling),
    ("speed_accuracy", ("resolver_cost.csv", "energy_drift.csv"), speed_accuracy),
    ("resolver_pareto", ("resolver_accuracy.csv", "resolver_cost.csv"), resolver_pareto),
    ("timestep_accuracy", ("timestep.csv",), timestep_accuracy),
    ("skin_rule", ("skin.csv",), skin_rule),
    ("stability_map", ("timestep.csv", "?resting.csv", "?bed_stability.csv"), stability_map),
    ("impact_energy", ("impact.csv",), impact_energy),
    ("representation_ladder", ("representation.csv",), representation_ladder),
    ("superquadric_contact", ("resolver_accuracy_superquadric.csv", "resolver_accuracy.csv",
                              "resolver_cost_superquadric.csv"), superquadric_contact),
) + tuple(EMULATED_FIGURES)


def label_overlaps(fig, slack: float = 1.0) -> list[tuple[str, str]]:
    """Pairs of the figure's visible, non-empty texts (titles, labels, tick labels, legend entries, notes)
    whose boxes overlap by more than `slack` pixels each way, drawn as the PNG will be."""
    from matplotlib.text import Text

    fig.draw_without_rendering()               # the layout and the texts' extents, no pixels
    renderer = fig.canvas.get_renderer()
    ticks, drawn = set(), []                   # tick labels: only those of ticks inside the view, as drawn
    for ax in fig.axes:
        if ax.name == "3d":                    # a bed picture: matplotlib lays out its projected axes' labels
            ticks.update(id(t) for t in ax.findobj(Text))
            continue
        for axis in (ax.xaxis, ax.yaxis):
            lo, hi = sorted(axis.get_view_interval())
            span = (hi - lo) * 1e-9
            for tick in axis.get_major_ticks() + axis.get_minor_ticks():
                for label in (tick.label1, tick.label2):
                    ticks.add(id(label))
                    if lo - span <= tick.get_loc() <= hi + span and tick.get_visible():
                        drawn.append(label)
    texts = [t for t in fig.findobj(Text) if id(t) not in ticks] + drawn
    boxes = []
    for t in texts:
        if t.get_visible() and t.get_text().strip() and t.get_alpha() != 0:
            b = t.get_window_extent(renderer)
            if b.width > 0 and b.height > 0:
                boxes.append((t.get_text().strip(), b))
    out = []
    for i, (ta, a) in enumerate(boxes):
        for tb, b in boxes[i + 1:]:
            w = min(a.x1, b.x1) - max(a.x0, b.x0)
            h = min(a.y1, b.y1) - max(a.y0, b.y0)
            if w > slack and h > slack:
                out.append((ta, tb))
    return out


def mixed_beds(rows: pd.DataFrame | None) -> str:
    """What sets rows apart that one curve must not pool, in words: beds of several protocols (bench/beds.py)
    or weak-scaling beds both deposited whole and replicated; empty when the rows are of one kind."""
    if rows is None or not len(rows):
        return ""
    said = []
    if "protocol" in rows.columns and rows["protocol"].fillna(1).nunique() > 1:
        said.append("beds of protocols " + ", ".join(str(int(v)) for v in sorted(rows["protocol"].fillna(1).unique())))
    if "replicated" in rows.columns:
        from ..bench.scaling import replicated_flags

        many = rows[rows["ranks"] > 1] if "ranks" in rows.columns else rows   # one rank: the same bed either way
        if replicated_flags(many["replicated"]).nunique() > 1:
            said.append("weak-scaling beds deposited whole and replicated")
    return " and ".join(said)


def _drawn(name, draw, tables, files):
    """(out name, PNG bytes, its texts) of one figure; rows it cannot be drawn from raise ResultsError naming the files,
    and so do rows of two kinds of bed (mixed_beds)."""
    import matplotlib.pyplot as plt

    from ..io.store import ResultsError

    mixed = "; ".join(filter(None, map(mixed_beds, tables)))
    if mixed:
        raise ResultsError(f"{', '.join(map(str, files))}: figure {name}: rows on {mixed}; a figure is drawn from "
                           "one kind (give --from a CSV of one)")
    try:
        fig = draw(*tables)
    except ResultsError as exc:                 # the figure says which rows it lacks
        plt.close("all")
        raise ResultsError(f"{', '.join(map(str, files))}: figure {name}: {exc}") from None
    except (KeyError, ValueError, TypeError, IndexError) as exc:
        plt.close("all")
        raise ResultsError(f"{', '.join(map(str, files))}: figure {name} cannot be drawn from it "
                           f"({type(exc).__name__}: {' '.join(str(exc).split())[:120]}): not the rows it "
                           "expects") from None
    data = png_bytes(fig)
    return f"{name}.png", data, figure_texts(fig)


def figure_texts(fig) -> list[str]:
    """Every visible text of a drawn figure (titles, labels, tick labels, legend entries, footer), in draw order:
    what a figure says, independent of how its pixels are rasterised."""
    from matplotlib.text import Text

    return [t.get_text() for t in fig.findobj(Text) if t.get_visible() and t.get_text().strip()]


def render_all(src: Path, out: Path, log=None) -> list[Path]:
    """Every figure whose CSVs are in the results folder `src`, written to `out`; returns the paths written.
    All are drawn before any is written, so a CSV a figure cannot be drawn from (ResultsError, naming the
    figure and the file) leaves every figure in `out` as it was."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..io.store import read_rows
    from .render import render

    src, out = Path(src), Path(out)
    drawn, notes = [], []
    with plt.rc_context(RC):
        for name, inputs, draw in FIGURES:
            paths = [(src / f.lstrip("?"), f.startswith("?")) for f in inputs]
            missing = [p.name for p, optional in paths if not optional and not p.exists()]
            if missing:
                notes.append(f"{name}: skipped (no {', '.join(missing)} in {src})")
                continue
            tables = [read_rows(p) if p.exists() else None for p, _ in paths]
            drawn.append(_drawn(name, draw, tables, [p for p, _ in paths if p.exists()]))
    written = _write(drawn, out)
    import json

    atomic_write_text(out / "texts.json", json.dumps({name[:-4]: texts for name, _, texts in drawn},
                                                     indent=0, ensure_ascii=False) + "\n")
    for snap in sorted((src / "snapshots").glob("*.h5")):     # pictures of the committed snapshots
        written.append(render(snap, out / f"bed_{snap.stem}.png"))
    if log:
        for line in notes + [f"{p.stem}: {p}" for p in written]:
            log(line)
    return written


def _scaling_rows(rows: pd.DataFrame, kind: str) -> pd.DataFrame:
    """The rows a sweep over rank counts marked `kind` (strong or weak); none unless it ran several counts."""
    if "scaling" not in rows or rows["ranks"].nunique() < 2:
        return rows.iloc[:0]
    return rows[rows["scaling"] == kind]


# which rows of a sweep CSV stand for each study's CSV
SWEEP_STUDIES = {"paper_serial.csv": lambda r: r[r["ranks"] == 1],
                 "parallel_strong.csv": lambda r: _scaling_rows(r, "strong"),
                 "parallel_weak_replicated.csv": lambda r: _scaling_rows(r, "weak")}


def render_sweep(csv: Path, out: Path, log=None) -> list[Path]:
    """The figures a sweep CSV of the user's can give (the serial ones from its one-rank rows, strong and weak
    scaling from rows a multi-rank sweep marked so), written to `out`; figures its rows cannot give are
    skipped with a note. ResultsError when it gives none."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..io.store import ResultsError, read_sweep_rows

    rows = read_sweep_rows(csv)
    rows = ok_rows(rows)
    drawn, notes = [], []
    with plt.rc_context(RC):
        for name, inputs, draw in FIGURES:
            needed = [f for f in inputs if not f.startswith("?")]
            if not all(f in SWEEP_STUDIES for f in needed):
                continue
            tables = [SWEEP_STUDIES[f](rows) if f in SWEEP_STUDIES else None for f in inputs]
            if any(t is not None and t.empty for t in tables):
                notes.append(f"{name}: skipped (no rows of its kind in {csv})")
                continue
            try:
                drawn.append(_drawn(name, draw, tables, [csv]))
            except ResultsError as exc:
                notes.append(f"{name}: skipped ({exc})")
    if not drawn:
        raise ResultsError(f"{csv}: no figure can be drawn from its rows ({'; '.join(notes)})")
    written = _write(drawn, Path(out))
    if log:
        for line in notes + [f"{p.stem}: {p}" for p in written]:
            log(line)
    return written


def _write(drawn, out: Path) -> list[Path]:
    for name, data, _ in drawn:
        atomic_write_bytes(out / name, data)
    return [out / name for name, _, _ in drawn]


def draw(src=None, results_dir=None, out=None, log=None) -> tuple[list[Path], Path]:
    """`dembench figures`: (the files written, the folder). `src` a results folder (every figure its CSVs give;
    default the committed results/) or a sweep CSV of the user's (render_sweep). Where they go unless `out`:
    beside a CSV as <stem>-figures; a folder's into <folder>/figures; the committed folder's (or any with
    `results_dir`) into paths.figures_dir(results_dir), never into the committed results/."""
    from .. import paths
    from ..io.outputs import require_writable
    from ..validate import InputError

    src = Path(src) if src else paths.REFERENCE
    if not src.exists():
        raise InputError(f"{src}: no such results folder; give --from a folder or a sweep CSV")
    own = src.is_file()
    if out is None and own:
        out = src.with_name(f"{src.stem}-figures")
    elif out is None:
        reference = src.resolve() == paths.REFERENCE.resolve()
        out = paths.figures_dir(results_dir) if reference or results_dir else src / "figures"
    out = Path(out)
    require_writable(out / "figure.png", "--out")
    return (render_sweep if own else render_all)(src, out, log=log), out

"""What every measured figure shares: the shapes' and searches' line styles, the model's (never a measurement's), the
medians and min-max bars over repeats, and the footer naming where and how often the rows were measured."""
from __future__ import annotations

import numpy as np
import pandas as pd

from .. import paper
from ..io.store import ok_rows
from .palette import COLOR


SHAPES = paper.SHAPES
STYLE = {"brute": "-", "cells": "--"}
MARK = {"brute": "o", "cells": "s"}
PHASES = ("neighbor", "resolution", "force", "integrate")
RESOLVER_COLOR = {("ellipsoid", "support"): "#ff7f0e",      # the fast resolver beside the paper's (red, green)
                  ("poly-ellipsoid", "support"): "#bcbd22"}
PAPER_RESOLVER = paper.PAPER_RESOLVER
# the performance model's lines: thin, and never a measurement's style (solid brute, dashed cells); one per search
MODEL = {"brute": {"ls": "-.", "lw": 0.8, "alpha": 0.85}, "cells": {"ls": ":", "lw": 0.9, "alpha": 0.85}}


def stats(rows: pd.DataFrame, keys: list[str], value: str) -> pd.DataFrame:
    """Median, min and max of `value` over repeats per `keys`, and the repeat count."""
    g = ok_rows(rows).groupby(keys)[value]
    return pd.DataFrame({"median": g.median(), "lo": g.min(), "hi": g.max(), "repeats": g.size()}).reset_index()


def measured_footer(fig, rows: pd.DataFrame, repeats: int, extra: str = "", bars: bool = True, what: str | None = None):
    """The footer of a measured figure: where its rows were measured, of how many repeats (or repeats x bed
    seeds) each point is the median (or `what` each point is, when given), whether bars span min-max, then
    `extra`."""
    from .tables import provenance

    if what is None:
        what = f"median of {repeats} repeats"
    if what.startswith("median") and "seed" in rows.columns and rows["seed"].nunique() > 1:      # points on several bed seeds
        keys = [k for k in ("shape", "resolver", "search", "cg", "ranks", "n") if k in rows.columns]
        n = ok_rows(rows).groupby(keys).size()
        count = f"{n.min()}" if n.min() == n.max() else f"{n.min()}–{n.max()}"
        what = f"median of {count} rows per point (repeats × bed seeds)"
    fig.text(0.01, 0.005, f"measured {provenance(rows)}\n"
             f"{what}{', bars: min-max' if bars else ''}{extra}", fontsize=7, color="0.35",
             ha="left", va="bottom", wrap=True)


def study_note(fig, rows: pd.DataFrame, text: str, sep: str = "\n"):
    """The footer of a study's figure: where its rows were measured (tables.provenance: several machines
    said so), then `text`."""
    from .tables import provenance

    fig.text(0.01, 0.005, f"measured {provenance(rows)}{sep}{text}", fontsize=7, color="0.35", ha="left",
             va="bottom")


def curve_color(shape: str, resolver: str) -> str:
    """A curve's colour: the shape's, or the fast resolver's beside the paper's (RESOLVER_COLOR)."""
    return RESOLVER_COLOR.get((shape, resolver), COLOR[shape])


def median_bars(ax, x, s: pd.DataFrame, **kw):
    """The medians of `s` (stats()) at x with min-max bars."""
    med = s["median"].to_numpy()
    err = np.vstack([med - s["lo"].to_numpy(), s["hi"].to_numpy() - med])
    kw = {"lw": 1.3, "ms": 4, **kw}
    ax.errorbar(x, med, yerr=err, capsize=2, **kw)

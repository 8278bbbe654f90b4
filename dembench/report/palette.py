"""The figures' look, shared by report/figures.py, report/emulated_figures.py and report/render.py: colours and
short names per shape, matplotlib's settings, and the PNG bytes (the same figure, the same bytes)."""
import io

from ..shapes.registry import SHAPES

COLOR = {s.name: s.color for s in SHAPES}         # each shape's own (shapes/registry.py)
SHORT = {s.name: s.name for s in SHAPES} | {"poly-ellipsoid": "poly"}
RC = {"font.family": "DejaVu Sans", "font.size": 9, "axes.titlesize": 10, "axes.labelsize": 9,
      "legend.fontsize": 8, "xtick.labelsize": 8, "ytick.labelsize": 8, "figure.dpi": 100,
      "savefig.dpi": 120, "axes.grid": True, "grid.alpha": 0.3, "path.simplify": False}


def png_bytes(fig) -> bytes:
    """The figure as PNG with no metadata that changes between runs (software version, dates); closes it."""
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format="png", metadata={"Software": None})
    plt.close(fig)
    return buf.getvalue()

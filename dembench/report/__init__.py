"""What the measurements become: the paper's tables (tables.py), every figure (figures.py) and pictures of
beds and snapshots (render.py), drawn from result CSVs and snapshots alone, no simulation run."""
from .tables import model_table6, table

__all__ = ["model_table6", "table"]

"""Parallel DEM on MPI (issue 8, in progress): the link-block decomposition (`decomposition.py`) and the
parallel step (`simulation.py`); see docs/parallel.md."""

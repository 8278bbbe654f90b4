"""Parallel DEM on MPI (issue 8, in progress): the link-block decomposition (`decomposition.py`)."""

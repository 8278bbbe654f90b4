"""Parallel DEM on MPI (issue 8, in progress): the link-block decomposition (`decomposition.py`) and the
parallel step (`simulation.py`); see docs/parallel.md."""
from __future__ import annotations

import os


def world():
    """MPI.COMM_WORLD when this process is one of several mpiexec ranks, else None (a serial run never
    initialises MPI)."""
    if int(os.environ.get("PMI_SIZE", os.environ.get("OMPI_COMM_WORLD_SIZE", "1"))) <= 1:
        return None
    from mpi4py import MPI

    return MPI.COMM_WORLD if MPI.COMM_WORLD.Get_size() > 1 else None

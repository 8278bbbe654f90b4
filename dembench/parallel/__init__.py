"""Parallel DEM on MPI: the link-block decomposition (`decomposition.py`) and the parallel step
(`simulation.py`); see docs/parallel.md."""
from __future__ import annotations

import os


def world():
    """MPI.COMM_WORLD when this process is one of several mpiexec ranks, else None (a serial run never
    initialises MPI)."""
    if int(os.environ.get("PMI_SIZE", os.environ.get("OMPI_COMM_WORLD_SIZE", "1"))) <= 1:
        return None
    from mpi4py import MPI

    return MPI.COMM_WORLD if MPI.COMM_WORLD.Get_size() > 1 else None


JOB_VARIABLES = ("PMI_", "PMIX_", "HYDI_", "HYDRA_", "MPI_LOCAL", "OMPI_")


def job_free_environment() -> dict:
    """This process's environment without the variables of the MPI job it may run in, so a child started
    from it (a sweep point, with or without its own mpiexec) is a job of its own, not a stray rank of ours."""
    return {k: v for k, v in os.environ.items() if not k.startswith(JOB_VARIABLES)}


def wait_for_all(comm):
    """Block until every rank of comm reaches this call, sleeping rather than spinning (a waiting rank must
    leave its core to the processes doing the work)."""
    import time

    request = comm.Ibarrier()
    while not request.Test():
        time.sleep(0.05)

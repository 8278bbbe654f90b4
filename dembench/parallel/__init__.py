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


MPIEXEC_ENV = "DEMBENCH_MPIEXEC"


def launcher(ranks: int, bind: bool = True) -> list[str]:
    """The command that starts `ranks` MPI processes (the program follows it): $DEMBENCH_MPIEXEC as given
    (e.g. "srun --mpi=pmi2" or a system MPI's mpiexec with its own binding flags; "-n ranks" appended), else
    the mpiexec beside this Python (the venv's mpich: bound to cores when `bind` and the ranks fit the
    cores), else the first mpiexec on PATH."""
    import shlex
    import shutil
    import sys
    from pathlib import Path

    given = os.environ.get(MPIEXEC_ENV)
    if given:
        return shlex.split(given) + ["-n", str(ranks)]
    beside = Path(sys.executable).parent / "mpiexec"
    if beside.exists():
        binding = ["-bind-to", "core"] if bind and ranks <= (os.cpu_count() or 1) else []
        return [str(beside), "-n", str(ranks), *binding]
    found = shutil.which("mpiexec")
    if found is None:
        raise RuntimeError(f"no mpiexec: none beside {sys.executable}, none on PATH, and ${MPIEXEC_ENV} unset "
                           "(pip install mpich, or set it to your MPI's launcher)")
    return [found, "-n", str(ranks)]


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

"""The same deposition serially and on 2, 3 and 4 ranks (oversubscribed here): identical contact counts
at every step, positions and energy equal to round-off. MPI runs go through mpiexec in a subprocess with
a timeout (a hung rank is killed, never waited for)."""
import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

MPIEXEC = Path(sys.executable).parent / "mpiexec"
ROOT = Path(__file__).resolve().parents[1]
STEPS = 200


def _run(ranks, out, timeout=240):
    cmd = [sys.executable, "-m", "tests.mpi_run", str(out), str(STEPS)]
    if ranks > 1:
        cmd = [str(MPIEXEC), "-n", str(ranks)] + cmd
    env = {**os.environ, "NUMBA_NUM_THREADS": "1"}
    proc = subprocess.Popen(cmd, cwd=ROOT, env=env, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    try:
        log, _ = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.send_signal(signal.SIGTERM)     # MPICH's launcher forwards it to the ranks' sessions
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            proc.kill()
        raise AssertionError(f"{ranks} ranks: no result in {timeout} s (hung)")
    assert proc.returncode == 0, log[-3000:]
    return np.load(out)


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    return _run(1, tmp_path_factory.mktemp("serial") / "run.npz")


@pytest.mark.slow
@pytest.mark.mpi
@pytest.mark.parametrize("ranks", [2, 3, 4])
def test_parallel_run_reproduces_the_serial_one(serial, tmp_path, ranks):
    par = _run(ranks, tmp_path / "run.npz")
    assert serial["counts"].max() > 100, "the scene must have contacts"
    assert np.array_equal(par["counts"], serial["counts"]), \
        f"contact counts differ at step {int(np.argmax(par['counts'] != serial['counts']))}"
    assert np.array_equal(par["id"], serial["id"])
    scale = np.abs(serial["x"]).max()
    assert np.abs(par["x"] - serial["x"]).max() <= 1e-10 * scale
    assert abs(par["total"] - serial["total"]) <= 1e-12 * abs(serial["total"])

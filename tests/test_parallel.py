"""The same deposition serially and on 2, 3 and 4 ranks (oversubscribed here): identical contact counts
at every step, positions and energy equal to round-off. MPI runs go through mpiexec in a subprocess with
a timeout (a hung rank is killed, never waited for)."""
import json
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


def _run(ranks, out, timeout=240, steps=STEPS, scene="sphere"):
    cmd = [sys.executable, "-m", "tests.mpi_run", str(out), str(steps), scene]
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
    # the summary is the system's: pairs, contacts and wall contacts per step, and bodies, as serially
    assert np.allclose(par["summary"], serial["summary"], rtol=1e-12), (par["summary"], serial["summary"])
    assert abs(par["energy_scale"] - serial["energy_scale"]) <= 1e-12 * serial["energy_scale"]


@pytest.mark.slow
@pytest.mark.mpi
@pytest.mark.parametrize("scene, ranks", [("ellipsoid", 3), ("clump", 2)])
def test_colliding_non_spheres_match_the_serial_run(tmp_path, scene, ranks):
    """Ellipsoids resolved by `support` from warm starts, which a relayout carries over to the new rows;
    4-sphere clumps, whose member contacts keep their own springs (keys carry the member pair)."""
    serial = _run(1, tmp_path / "s.npz", steps=1000, scene=scene)
    par = _run(ranks, tmp_path / "p.npz", steps=1000, scene=scene)
    assert serial["counts"].max() >= 8, "the scene must have contacts"
    assert np.array_equal(par["counts"], serial["counts"])
    assert np.abs(par["x"] - serial["x"]).max() <= 1e-10 * np.abs(serial["x"]).max()
    assert abs(par["total"] - serial["total"]) <= 1e-12 * abs(serial["total"])


@pytest.mark.slow
@pytest.mark.mpi
def test_a_sliding_contact_keeps_its_history_across_a_block_boundary(tmp_path):
    """A spinning sphere pressed on another, both sliding on the floor across the boundary between two
    ranks' blocks: the pair stays in contact throughout, and the spins (set by the tangential springs of
    the pair and of the floor) match the serial run."""
    serial = _run(1, tmp_path / "s.npz", steps=1500, scene="slide")
    par = _run(2, tmp_path / "p.npz", steps=1500, scene="slide")
    assert np.all(serial["counts"] == 1), "the sliding pair must stay in contact"
    assert np.all(serial["x"][2:, 0] > 0.0101)          # both started at x = 0.0094: crossed x = 0.01
    assert abs(serial["w"][3, 1] - 300.0) > 100.0, "friction must have changed the spin"
    assert np.array_equal(par["counts"], serial["counts"])
    assert np.abs(par["w"] - serial["w"]).max() <= 1e-10 * np.abs(serial["w"]).max()
    assert np.abs(par["v"] - serial["v"]).max() <= 1e-10 * np.abs(serial["v"]).max()


@pytest.mark.mpi
def test_a_failing_rank_ends_the_whole_job_with_one_message(tmp_path):
    """Two spheres placed overlapping at one end of the box: the rank that owns them stops on the overlap
    while the other waits in a collective; the job must end, not hang, with the error printed once."""
    scene = tmp_path / "bad.toml"
    scene.write_text("""dt = 2e-7
steps = 50
[box]
lo = [0.0, 0.0, 0.0]
hi = [0.02, 0.004, 0.004]
[[particle]]
axes = [0.8e-3]
position = [0.001, 0.002, 0.002]
[[particle]]
axes = [0.8e-3]
position = [0.0012, 0.002, 0.002]
[[particle]]
axes = [0.8e-3]
position = [0.019, 0.002, 0.002]
""")
    cmd = [str(MPIEXEC), "-n", "2", str(Path(sys.executable).parent / "dembench"), "run", str(scene)]
    proc = subprocess.Popen(cmd, cwd=ROOT, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    try:
        out, _ = proc.communicate(timeout=120)
    except subprocess.TimeoutExpired:
        proc.send_signal(signal.SIGTERM)
        proc.wait(10)
        raise AssertionError("the job hung after one rank failed")
    assert proc.returncode == 3, out[-2000:]       # the guard is collective: every rank stops, none aborts
    assert out.count("dembench:") == 1 and "overlap" in out and "Abort" not in out, out[-2000:]


@pytest.mark.slow
@pytest.mark.mpi
def test_a_sweep_point_on_two_ranks_runs_under_mpiexec_and_records_its_comm_time(tmp_path, monkeypatch):
    from dembench.bench.runner import sweep
    from dembench.bench.spec import spec_from_dict

    spec = spec_from_dict({"shapes": ["sphere"], "cg": [40], "ranks": [1, 2], "search": ["cells"], "steps": 10,
                           "warmup": 2, "repeats": 1, "out": str(tmp_path / "rows.csv")})
    rows = sweep(spec)
    assert list(rows.status) == ["ok", "ok"], rows.reason.tolist()
    one, two = rows.iloc[0], rows.iloc[1]
    assert (one.n, one.ranks, two.n, two.ranks, two.cg) == (40, 1, 80, 2, 40)
    assert one.t_comm == 0.0 and two.t_comm > 0.0 and two.t_comm_mean > 0.0
    assert two.pairs >= two.contacts > 0
    assert one.peak_mb > 50 and two.peak_mb >= two.peak_mb_mean > 50       # MB per process, per rank
    assert two.t_step >= two.t_step_mean > 0.0


@pytest.mark.slow
@pytest.mark.mpi
def test_a_replicated_weak_point_gives_each_rank_one_copy_of_the_bed(tmp_path):
    from dembench.bench.runner import sweep
    from dembench.bench.spec import spec_from_dict

    spec = spec_from_dict({"shapes": ["sphere"], "cg": [50], "ranks": [1, 2], "search": ["cells"], "steps": 10,
                           "warmup": 2, "repeats": 1, "replicate": True, "out": str(tmp_path / "rows.csv")})
    rows = sweep(spec)
    assert list(rows.status) == ["ok", "ok"], rows.reason.tolist()
    one, two = rows.iloc[0], rows.iloc[1]
    assert (one.n, two.n, two.cg, bool(one.replicated), bool(two.replicated)) == (50, 100, 50, True, True)
    assert two.halo_mean > 0 and two.t_comm > 0 and two.efficiency > 0
    assert two.pairs >= 2 * one.pairs * 0.9 and two.bed_coordination > 0


@pytest.mark.slow
@pytest.mark.mpi
def test_three_replicas_keep_one_copy_per_rank_through_a_relayout():
    """3 x 1 copies: the centres' bounding box is not symmetric about the seams (a tile's gaps to its two walls
    differ), so only blocks fixed to the box give each rank exactly one copy, before and after a migration."""
    cmd = [str(MPIEXEC), "-n", "3", sys.executable, "-m", "tests.mpi_replicated", "sphere", "50", "20"]
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=240)
    assert proc.returncode == 0, proc.stderr[-2000:]
    got = json.loads(proc.stdout.strip().splitlines()[-1])
    assert got["start"] == [50, 50, 50] and got["after"] == [50, 50, 50], got
    assert got["grid_start"] == got["grid_after"] == got["box"], got


@pytest.mark.long
@pytest.mark.mpi
def test_a_sweep_launched_under_mpiexec_runs_its_points_once_with_their_own_ranks(tmp_path):
    """`mpiexec -n 2 dembench sweep ... --ranks 1,2`: rank 0 drives, each point is a job of its own (the
    outer job's variables stripped), the rows and the scaling columns are written once; then Table 6."""
    out = tmp_path / "rows.csv"
    env = {**os.environ, "DEMBENCH_CACHE": str(tmp_path / "cache")}
    cmd = [str(MPIEXEC), "-n", "2", str(Path(sys.executable).parent / "dembench"), "sweep", "--shape", "sphere",
           "--n", "40", "--ranks", "1,2", "--search", "brute,cells", "--steps", "5", "--warmup", "2",
           "--repeats", "1", "--out", str(out)]
    proc = subprocess.run(cmd, cwd=tmp_path, env=env, stdin=subprocess.DEVNULL, capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    import pandas as pd

    rows = pd.read_csv(out)
    assert len(rows) == 4 and (rows.status == "ok").all(), rows.reason.tolist()
    assert sorted(rows.ranks) == [1, 1, 2, 2] and (rows.n == 40).all() and (rows.scaling == "strong").all()
    two = rows[rows.ranks == 2]
    assert (two.speedup > 0).all() and np.allclose(two.efficiency, two.speedup / 2)
    assert (two.overhead_pct > 0).all() and (two.halo_mean > 0).all()
    table = subprocess.run([str(Path(sys.executable).parent / "dembench"), "table", "6", "--from", str(out),
                            "--out", str(tmp_path)], cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert table.returncode == 0, table.stderr
    assert "| sphere | analytic | 40 | 2 | 20 |" in table.stdout


@pytest.mark.slow
@pytest.mark.mpi
def test_a_parallel_run_gathers_its_state_only_every_m_steps(tmp_path):
    from dembench.io.hdf5 import read_particles

    scene = tmp_path / "gas.toml"
    scene.write_text("""dt = 2e-7
steps = 40
[box]
lo = [0.0, 0.0, 0.0]
hi = [0.02, 0.01, 0.01]
[generate]
shape = "sphere"
count = 120
axes = [0.8e-3]
speed = 0.5
""")
    out = tmp_path / "state.h5"
    cmd = [str(MPIEXEC), "-n", "2", str(Path(sys.executable).parent / "dembench"), "run", str(scene),
           "--output", str(out), "--every", "15"]
    proc = subprocess.run(cmd, cwd=ROOT, stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=180)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "3 writes of the state" in proc.stdout and "communication" in proc.stdout, proc.stdout  # 15, 30, 40
    particles, attrs = read_particles(out)
    assert particles.n == 120 and np.array_equal(particles.id, np.arange(120)) and attrs["step"] == 40


def test_the_launcher_is_the_users_the_venvs_or_the_one_on_path(monkeypatch, tmp_path):
    from dembench.parallel import launcher

    monkeypatch.setenv("DEMBENCH_MPIEXEC", "srun --mpi=pmi2")
    assert launcher(4) == ["srun", "--mpi=pmi2", "-n", "4"]
    monkeypatch.delenv("DEMBENCH_MPIEXEC")
    assert launcher(1) == [str(MPIEXEC), "-n", "1", "-bind-to", "core"]
    assert launcher(10 ** 4) == [str(MPIEXEC), "-n", "10000"]          # more ranks than cores: not bound
    fake = tmp_path / "bin"
    fake.mkdir()
    (fake / "mpiexec").write_text("#!/bin/sh\n")
    (fake / "mpiexec").chmod(0o755)
    monkeypatch.setattr(sys, "executable", str(tmp_path / "python"))    # no mpiexec beside this Python
    monkeypatch.setenv("PATH", str(fake))
    assert launcher(2) == [str(fake / "mpiexec"), "-n", "2"]
    monkeypatch.setenv("PATH", str(tmp_path))
    with pytest.raises(RuntimeError, match="no mpiexec"):
        launcher(2)


"""Snapshots and restart (issue 12): a run continued from a snapshot ends bit-identical to one that never
stopped (contact history, warm starts and forces carried); writes are atomic, a run killed mid-write
restarts from its previous snapshot."""
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from dembench.cli import main
from dembench.config import scene_from_dict
from dembench.io.snapshot import read_snapshot, write_snapshot
from dembench.simulation import Simulation

ROOT = Path(__file__).resolve().parents[1]


def _scene(shape="ellipsoid", members=None):
    """110 soft grains (E = 10 MPa: long contacts) falling in a narrow box with friction: a pile forms."""
    gen = {"shape": shape, "count": 110, "axes": [1e-3, 0.8e-3, 0.6e-3], "speed": 0.3, "size_spread": 0.1,
           "spacing": 1.01}
    if members:
        gen["members"] = members
    data = {"dt": 1e-7, "seed": 4, "max_overlap": 0.2, "gravity": [0, 0, -9.81],
            "material": {"restitution": 0.5, "friction": 0.5, "youngs_modulus": 1e7},
            "box": {"lo": [0, 0, 0], "hi": [0.008, 0.008, 0.03]}, "generate": gen}
    data["dt"] = 0.2 * Simulation.from_dict(data).critical.dt
    return data


@pytest.mark.parametrize("shape, members", [("ellipsoid", None), ("clump", 4)])
def test_a_restarted_run_ends_bit_identical_to_one_that_never_stopped(tmp_path, shape, members):
    data = _scene(shape, members)
    n = 5000
    whole = Simulation.from_dict(data).run(2 * n)
    first = Simulation.from_dict(data).run(n)
    assert first.contacts.count > 20 and first.wall_contacts.count > 5 and first.history.count.sum() > 20
    write_snapshot(tmp_path / "half.h5", first, {"step": n})
    particles, state, _ = read_snapshot(tmp_path / "half.h5")
    second = Simulation(scene_from_dict(data), particles).restore(state).run(n)
    for f in ("x", "v", "w", "q"):
        assert np.array_equal(getattr(whole.particles, f), getattr(second.particles, f)), f
    assert second.step_count == 2 * n and second.time == whole.time
    h1, h2 = whole.history, second.history
    k = int(h1.count.max())
    assert np.array_equal(h1.partner[:, :k], h2.partner[:, :k]) and np.array_equal(h1.spring[:, :k], h2.spring[:, :k])


def test_dembench_run_restarts_from_its_own_output(tmp_path):
    scene = tmp_path / "pile.toml"
    data = _scene()
    gen = data["generate"]
    scene.write_text(f'dt = {data["dt"]!r}\nsteps = 6000\nseed = 4\nmax_overlap = 0.2\n'
                     '[material]\nrestitution = 0.5\nfriction = 0.5\nyoungs_modulus = 1e7\n'
                     '[box]\nlo = [0.0, 0.0, 0.0]\nhi = [0.008, 0.008, 0.03]\n'
                     f'[generate]\nshape = "ellipsoid"\ncount = 110\naxes = {gen["axes"]}\nspeed = 0.3\n'
                     'size_spread = 0.1\nspacing = 1.01\n')
    run = CliRunner()
    assert run.invoke(main, ["run", str(scene), "--output", str(tmp_path / "ref.h5")]).exit_code == 0
    res = run.invoke(main, ["run", str(scene), "--steps", "3000", "--output", str(tmp_path / "half.h5")])
    assert res.exit_code == 0, res.output
    res = run.invoke(main, ["run", str(scene), "--restart", str(tmp_path / "half.h5"), "--output",
                            str(tmp_path / "end.h5")])
    assert res.exit_code == 0, res.output
    ref, end = read_snapshot(tmp_path / "ref.h5"), read_snapshot(tmp_path / "end.h5")
    assert int(end[1]["step"]) == 6000 and np.array_equal(ref[0].x, end[0].x)


def test_a_particle_file_without_a_state_is_refused_for_restart_in_one_line(tmp_path):
    from dembench.io.hdf5 import write_particles

    p = Simulation.from_dict(_scene()).particles
    write_particles(tmp_path / "bed.h5", p, {})
    scene = tmp_path / "s.toml"
    scene.write_text('dt = 1e-7\n[box]\nlo = [0.0, 0.0, 0.0]\nhi = [0.01, 0.01, 0.01]\n'
                     '[[particle]]\naxes = [1e-3]\nposition = [0.005, 0.005, 0.005]\n')
    res = CliRunner().invoke(main, ["run", str(scene), "--restart", str(tmp_path / "bed.h5")])
    assert res.exit_code == 2 and "without a run state" in res.output


def test_a_run_killed_during_a_snapshot_write_restarts_from_the_previous_snapshot(tmp_path):
    """The writer is held (fault injection) between its finished temporary file and the rename; SIGKILL
    there leaves the previous snapshot byte for byte, and the run restarts from it."""
    scene = tmp_path / "pile.toml"
    scene.write_text('dt = 2e-8\nsteps = 100000\n[material]\nfriction = 0.5\n[box]\nlo = [0.0, 0.0, 0.0]\n'
                     'hi = [0.01, 0.01, 0.02]\n[generate]\nshape = "sphere"\ncount = 40\naxes = [1e-3]\nspeed = 0.2\n')
    out = tmp_path / "snap.h5"
    res = CliRunner().invoke(main, ["run", str(scene), "--steps", "50", "--output", str(out)])
    assert res.exit_code == 0 and int(read_snapshot(out)[1]["step"]) == 50
    before = out.read_bytes()
    env = {**os.environ, "DEMBENCH_SNAPSHOT_PAUSE": "60", "NUMBA_NUM_THREADS": "1"}
    proc = subprocess.Popen([sys.executable, "-m", "dembench.cli", "run", str(scene), "--restart", str(out),
                             "--steps", "50", "--output", str(out)], cwd=ROOT, env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.time() + 180
        while time.time() < deadline and not list(tmp_path.glob(".snap.h5.*.tmp")) and proc.poll() is None:
            time.sleep(0.05)
        assert list(tmp_path.glob(".snap.h5.*.tmp")), "the write never started"
        proc.send_signal(signal.SIGKILL)
        proc.wait(10)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert out.read_bytes() == before                  # the previous snapshot, intact
    res = CliRunner().invoke(main, ["run", str(scene), "--restart", str(out), "--steps", "50",
                                    "--output", str(out)])
    assert res.exit_code == 0, res.output
    assert int(read_snapshot(out)[1]["step"]) == 100


def test_a_snapshot_series_gets_an_xdmf_index_whose_every_dataset_exists_with_its_dimensions(tmp_path):
    import xml.etree.ElementTree as ET

    import h5py

    scene = tmp_path / "drop.toml"
    scene.write_text('dt = 2e-8\nsteps = 100\n[box]\nlo = [0.0, 0.0, 0.0]\nhi = [0.01, 0.01, 0.02]\n'
                     '[generate]\nshape = "ellipsoid"\ncount = 30\naxes = [1e-3, 0.8e-3, 0.6e-3]\nspeed = 0.2\n')
    out = tmp_path / "out" / "run.h5"
    res = CliRunner().invoke(main, ["run", str(scene), "--every", "50", "--output", str(out)])
    assert res.exit_code == 0, res.output
    assert sorted(p.name for p in out.parent.glob("run-*.h5")) == ["run-000000050.h5", "run-000000100.h5"]
    root = ET.parse(out.with_suffix(".xmf")).getroot()
    grids = root.findall("./Domain/Grid/Grid")
    times = [float(g.find("Time").get("Value")) for g in grids]
    assert len(grids) == 2 and times == sorted(times) and times[0] > 0
    names = set()
    for g in grids:
        n = int(g.find("Topology").get("NumberOfElements"))
        assert n == 30
        for item in g.iter("DataItem"):
            file, dataset = item.text.split(":")
            dims = tuple(int(d) for d in item.get("Dimensions").split())
            with h5py.File(out.parent / file, "r") as h:
                assert dataset in h and h[dataset].shape == dims, (file, dataset)
                assert dims[0] == n
        names |= {a.get("Name") for a in g.findall("Attribute")}
        tensor = [a for a in g.findall("Attribute") if a.get("AttributeType") == "Tensor"]
        assert len(tensor) == 1 and tensor[0].find("DataItem").get("Dimensions").endswith(" 9")
    assert {"v", "w", "q", "axes", "kind", "id", "contacts", "orientation_tensor"} <= names
    from dembench.report.render import render

    assert Path(render(out, tmp_path / "run.png")).stat().st_size > 1000        # dembench render reads them


def test_the_xdmf_series_loads_through_vtk(tmp_path):
    vtk = pytest.importorskip("vtk")
    scene = tmp_path / "drop.toml"
    scene.write_text('dt = 2e-8\nsteps = 20\n[box]\nlo = [0.0, 0.0, 0.0]\nhi = [0.01, 0.01, 0.02]\n'
                     '[generate]\nshape = "sphere"\ncount = 10\naxes = [1e-3]\n')
    out = tmp_path / "run.h5"
    assert CliRunner().invoke(main, ["run", str(scene), "--every", "10", "--output", str(out)]).exit_code == 0
    reader = vtk.vtkXdmf3Reader()
    reader.SetFileName(str(out.with_suffix(".xmf")))
    reader.Update()
    assert reader.GetOutputDataObject(0).GetNumberOfPoints() == 10


@pytest.mark.mpi
def test_a_two_rank_run_restarts_from_its_snapshot_and_matches_the_uninterrupted_run(tmp_path):
    """On 2 ranks: run A 0 -> N + 200; run B 0 -> N, snapshot (gathered in id order with history and
    contacts), restart on 2 ranks -> N + 200; and a serial run restarted from B's snapshot. Equal to round-off
    (rows are laid out anew at the restart, so sums change order): compared 200 steps on, because this pile
    is chaotic (a 1e-16 nudge grows to 9e-5 m in 5,000 steps, to 2e-16 in 200)."""
    mpiexec = Path(sys.executable).parent / "mpiexec"
    scene = tmp_path / "pile.toml"
    data = _scene()
    scene.write_text(f'dt = {data["dt"]!r}\nsteps = 5200\nseed = 4\nmax_overlap = 0.2\n'
                     '[material]\nrestitution = 0.5\nfriction = 0.5\nyoungs_modulus = 1e7\n'
                     '[box]\nlo = [0.0, 0.0, 0.0]\nhi = [0.008, 0.008, 0.03]\n'
                     f'[generate]\nshape = "ellipsoid"\ncount = 110\naxes = {data["generate"]["axes"]}\n'
                     'speed = 0.3\nsize_spread = 0.1\nspacing = 1.01\n')
    env = {**os.environ, "NUMBA_NUM_THREADS": "1"}

    def run(*args):
        cmd = [str(mpiexec), "-n", "2", sys.executable, "-m", "dembench.cli", "run", str(scene), *args]
        proc = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
        assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]

    run("--output", str(tmp_path / "a.h5"))
    run("--steps", "5000", "--output", str(tmp_path / "half.h5"))
    half = read_snapshot(tmp_path / "half.h5")
    assert int(half[1]["step"]) == 5000 and half[1]["contacts/i"].size > 20 and half[1]["history/count"].sum() > 20
    run("--restart", str(tmp_path / "half.h5"), "--output", str(tmp_path / "b.h5"))
    a, b = read_snapshot(tmp_path / "a.h5"), read_snapshot(tmp_path / "b.h5")
    assert np.array_equal(a[0].id, b[0].id) and int(b[1]["step"]) == 5200
    scale = np.abs(a[0].x).max()
    assert np.abs(a[0].x - b[0].x).max() <= 1e-12 * scale
    # and a serial run restarts from the 2-rank snapshot to the same end (to round-off)
    particles, state, _ = half
    serial = Simulation(scene_from_dict({**data, "steps": 5200}), particles).restore(state).run(200)
    assert np.abs(serial.particles.x - a[0].x).max() <= 1e-12 * scale

"""The shared validation layer (dembench/validate.py), the output guard (io/outputs.py), snapshots checked as
the engine needs them, and a bed checked at rest before it is timed (issue 33)."""
from __future__ import annotations

import math
import os

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dembench import validate
from dembench.io.outputs import guard, guard_kind, guard_series
from dembench.validate import InputError


@pytest.mark.parametrize("value", [float("nan"), float("inf"), -float("inf")])
def test_a_number_that_is_not_finite_is_refused_naming_the_field(value):
    with pytest.raises(InputError, match=r"^material.density = .*: must be finite$"):
        validate.number("material.density", value, kind="density")


@pytest.mark.parametrize("value", [5e-324, 1e308, 0.0, -1.0])
def test_a_number_outside_its_physical_range_is_refused_with_the_range_and_unit(value):
    with pytest.raises(InputError, match=r"must be in \[1000.0, 1e\+13\] \(Pa\)$"):
        validate.number("material.youngs_modulus", value, kind="youngs_modulus")


def test_numpy_scalars_are_numbers_and_bools_are_not():
    assert validate.number("x", np.float32(2.5)) == 2.5
    assert validate.number("n", np.int64(3), integer=True) == 3
    with pytest.raises(InputError, match="must be an integer"):
        validate.number("n", 2.5, integer=True)
    with pytest.raises(InputError, match="must be a number"):
        validate.number("x", True)
    assert validate.vector("axes", (1e-3,), (1, 3, 6), kind="length") == (1e-3,)
    assert validate.vector("x", np.array([0.0, 1.0, 2.0])) == (0.0, 1.0, 2.0)


@settings(max_examples=200, deadline=None)
@given(q=st.lists(st.floats(allow_nan=False, allow_infinity=False, width=64), min_size=4, max_size=4),
       scale=st.sampled_from([1e-300, 1e-200, 1.0, 1e200, 1e300]))
def test_any_finite_nonzero_quaternion_normalises_at_any_scale(q, scale):
    q = [c * scale for c in q]
    if not all(math.isfinite(c) for c in q) or max(abs(c) for c in q) == 0:
        with pytest.raises(InputError):
            validate.quaternion("q", q)
        return
    u = validate.quaternion("q", q)
    assert abs(math.sqrt(sum(c * c for c in u)) - 1.0) < 1e-12


@pytest.mark.parametrize("bad", ["../../escaped", "a/b", ".hidden", "-rf", "", "x" * 101, "a\x00b", 7])
def test_a_name_that_would_become_a_path_is_refused(bad):
    with pytest.raises(InputError, match="not a path"):
        validate.name("--experiment", bad)


def test_a_fifo_or_a_device_is_refused_before_it_is_opened(tmp_path):
    fifo = tmp_path / "f.toml"
    os.mkfifo(fifo)
    with pytest.raises(InputError, match="is a FIFO"):
        validate.regular_file("--spec", fifo)            # opening it would block: this returns at once
    with pytest.raises(InputError, match="is a device"):
        validate.regular_file("scene", "/dev/zero")


def test_an_output_that_is_an_input_by_path_link_or_hard_link_is_refused(tmp_path):
    scene = tmp_path / "s.toml"
    scene.write_text("dt = 1e-7\n")
    (tmp_path / "soft.h5").symlink_to(scene)
    os.link(scene, tmp_path / "hard.h5")
    for out in (scene, tmp_path / "soft.h5", tmp_path / "hard.h5", tmp_path / "." / "s.toml"):
        with pytest.raises(InputError, match="must not overwrite an input"):
            guard({"--output": out}, {"the scene": scene})
    with pytest.raises(InputError, match="two outputs"):
        guard({"--out": tmp_path / "m.csv", "--validation": tmp_path / "m.csv"})
    guard({"--output": tmp_path / "run.h5"}, {"the scene": scene})          # a fresh name is fine
    with pytest.raises(InputError, match="series"):
        guard_series(tmp_path / "o.h5", {"--restart": tmp_path / "o-000000100.h5"})


def test_an_output_that_holds_another_kind_of_rows_is_not_replaced(tmp_path):
    measured = tmp_path / "paper_serial.csv"
    measured.write_text("experiment,shape,search,resolver,cg,repeat,t_step\nx,sphere,cells,analytic,50,0,1e-5\n")
    with pytest.raises(InputError, match="not model predictions"):
        guard_kind("--out", measured, ("shape", "t_compute", "kappa"), "model predictions")
    guard_kind("--out", tmp_path / "new.csv", ("shape", "t_compute"), "model predictions")


def test_a_lock_file_that_is_a_symlink_is_refused_and_its_target_never_created(tmp_path):
    from dembench.io.store import append_rows

    victim = tmp_path / "victim"
    (tmp_path / ".x.csv.lock").symlink_to(victim)
    with pytest.raises(InputError, match="symbolic link"):
        append_rows(tmp_path / "x.csv", [{"a": 1}], ["a"])
    assert not victim.exists() and not (tmp_path / "x.csv").exists()


def test_a_long_output_name_leaves_room_for_its_temporary_file(tmp_path):
    from dembench.io.atomic import atomic_write_text, probe_writable

    target = tmp_path / ("a" * 251)
    assert probe_writable(target) is None
    atomic_write_text(target, "x")
    assert target.read_text() == "x"


def test_the_model_predictions_are_never_read_as_measured_rows(tmp_path):
    from dembench.io.store import ResultsError, read_sweep_rows

    path = tmp_path / "model.csv"
    path.write_text("shape,resolver,search,n,cg,t_step,t_compute,t_wait,kappa\nsphere,analytic,cells,2500,2500,"
                    "1e-3,1e-3,0,0\n")
    with pytest.raises(ResultsError, match="model's predictions"):
        read_sweep_rows(path)


def test_sweep_rows_with_negative_times_or_an_nsf_past_one_are_refused():
    import pandas as pd

    from dembench.io.store import ResultsError, check_sweep_frame

    good = pd.DataFrame({"shape": ["sphere"], "search": ["cells"], "resolver": ["analytic"], "cg": [50],
                         "t_step": [1e-4], "nsf": [0.5]})
    check_sweep_frame(good)
    for col, bad in (("t_step", -1e-5), ("t_step", float("inf")), ("nsf", 1.5), ("nsf", float("inf"))):
        with pytest.raises(ResultsError, match=f"column {col}"):
            check_sweep_frame(good.assign(**{col: [bad]}))


def test_a_shipped_bed_is_at_rest_and_the_same_bed_lifted_off_its_floor_is_not():
    from dembench.bench.beds import check_settled, settled_bed, settled_state

    scene, p, _ = settled_bed("sphere", 150, 1)
    state = settled_state(scene, p)
    assert state["settled"] and state["settled_ke"] <= 1.0 and 0.8 <= state["settled_support"] <= 1.2, state
    lifted = p.copy()
    lifted.x[:, 2] += 1e-4                      # 0.1 mm: no body touches the floor
    assert settled_state(scene, lifted)["settled_support"] == 0.0
    with pytest.raises(InputError, match="not at rest"):
        check_settled(scene, lifted, "sphere", 150, 1, 1)
    assert not check_settled(scene, lifted, "ellipsoid", 150, 1, 3)["settled"]      # imported: recorded only


def test_a_snapshot_without_checksums_or_physics_is_refused_unless_legacy(tmp_path):
    import h5py

    from dembench.io.hdf5 import SnapshotError
    from dembench.io.snapshot import read_snapshot, write_snapshot
    from dembench.simulation import Simulation

    sim = Simulation.from_dict({"dt": 1e-7, "gravity": [0.0, 0.0, 0.0],
                                "particle": [{"axes": [1e-3], "position": [0.0, 0.0, 0.0]}]}).run(3)
    path = tmp_path / "s.h5"
    write_snapshot(path, sim, {"scene": "s"})
    read_snapshot(path)
    with h5py.File(path, "a") as h:
        del h.attrs["physics"]
    with pytest.raises(SnapshotError, match="no physics attribute"):
        read_snapshot(path)
    read_snapshot(path, legacy=True)
    with h5py.File(path, "a") as h:
        del h["particles/x"].attrs["sha256"]
    with pytest.raises(SnapshotError, match="no checksum"):
        read_snapshot(path)
    read_snapshot(path, legacy=True)

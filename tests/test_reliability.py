"""Nothing a user feeds dembench may crash it, hang it or lose data (issue 18).

The hostile inputs and faults of dembench/bench/reliability.py are run as a user runs them (one `dembench`
or `mpiexec -n 2/3 dembench` process each, two at a time); each must be refused with one clear line, a
non-zero exit, no traceback or signal, within its time limit, and every file it was given unchanged. A
property test feeds random bytes and random mutations of the example scenes to the scene loader; the
SIGKILL tests kill a sweep's appender, a snapshot writer and a sweep's parent mid-work.
"""
from __future__ import annotations

import copy
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from dembench.bench.reliability import CASES, counts, try_all
from dembench.config import SceneError, load_toml, scene_from_dict

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = sorted((ROOT / "dembench" / "examples").glob("*.toml"))
PYTHON = sys.executable


@pytest.fixture(scope="module")
def outcomes(tmp_path_factory):
    rows = try_all(tmp_path_factory.mktemp("hostile"), workers=2)
    return {r["case"]: r for r in rows}


def test_the_catalogue_covers_every_command_mpi_and_every_class():
    assert len(CASES) >= 150
    commands = {c.args[0] for c in CASES if c.args}
    assert {"run", "sweep", "table", "figures", "render", "advise", "model", "beds"} <= commands
    assert {2, 3} <= {c.ranks for c in CASES}
    assert len({c.name for c in CASES}) == len(CASES)
    # issue 33's classes: outputs that are inputs, names, numbers, sizes, physics, snapshots, faults, the API
    # and tables, valid inputs; each with cases of its own
    for prefix, least in (("out=in:", 10), ("name:", 6), ("number:", 30), ("size:", 10), ("physics:", 2),
                          ("snapshot:", 8), ("fault:", 6), ("api:", 10), ("valid:", 10)):
        assert sum(c.name.startswith(prefix) for c in CASES) >= least, prefix
    assert any(c.python for c in CASES) and any(c.env for c in CASES) and any(c.limits for c in CASES)
    assert any(c.signal for c in CASES) and any(c.links for c in CASES) and any(c.frozen for c in CASES)


@pytest.mark.long
@pytest.mark.parametrize("name", [c.name for c in CASES])
def test_a_hostile_input_is_refused_in_one_clear_line(outcomes, name):
    row = outcomes[name]
    if row["outcome"] == "untestable":            # a read-only folder cannot be made here (root, no chattr)
        pytest.skip(row["stderr"])
    assert row["outcome"] == "clear", row
    case = next(c for c in CASES if c.name == name)
    assert row["seconds"] < case.limit
    assert "Traceback" not in row["stderr"]


@pytest.mark.long
def test_the_counts_add_up(outcomes):
    c = counts(list(outcomes.values()))
    untestable = sum(r["outcome"] == "untestable" for r in outcomes.values())
    assert untestable <= sum(bool(case.frozen) for case in CASES)
    assert c["tried"] == len(CASES) and c["clear"] + untestable == len(CASES), c


# ---- the scene loader under random input ------------------------------------------------------------------

def _loads(data):
    """What a user's scene meets first: validation, then the particles; a valid one runs a step."""
    from dembench.scene import build_particles
    from dembench.simulation import InstabilityError, Simulation

    try:
        sc = scene_from_dict(data)
        if len(sc.particles) + (sc.generate.count if sc.generate else 0) > 2000:
            return "valid"                   # valid, too big to run here
        p = build_particles(sc)
        Simulation(sc, p).run(1)
        return "ran"
    except SceneError as exc:
        msg = str(exc)
        assert msg and "\n" not in msg, msg
        return "refused"
    except InstabilityError as exc:
        assert "\n" not in str(exc)
        return "stopped"


LEAVES = st.one_of(st.none(), st.booleans(), st.integers(-10 ** 12, 10 ** 12),
                   st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=8),
                   st.lists(st.floats(-1.0, 1.0), max_size=7), st.dictionaries(st.text(max_size=5), st.integers(),
                                                                                 max_size=2))


def _paths(data, prefix=()):
    out = []
    for k, v in data.items():
        out.append(prefix + (k,))
        if isinstance(v, dict):
            out += _paths(v, prefix + (k,))
    return out


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(example=st.sampled_from(EXAMPLES), data=st.data())
def test_mutated_example_scenes_are_refused_cleanly_or_run(example, data):
    scene = load_toml(example)
    for _ in range(data.draw(st.integers(1, 3))):
        paths = _paths(scene)
        path = data.draw(st.sampled_from(paths))
        holder = scene
        for key in path[:-1]:
            holder = holder[key]
        action = data.draw(st.sampled_from(["replace", "delete", "rename"]))
        if action == "replace":
            holder[path[-1]] = data.draw(LEAVES)
        elif action == "delete":
            del holder[path[-1]]
        else:
            holder[path[-1] + "x"] = holder.pop(path[-1])
    _loads(copy.deepcopy(scene))


@settings(max_examples=40, deadline=None)
@given(raw=st.binary(max_size=400))
def test_random_bytes_are_refused_cleanly(raw, tmp_path_factory):
    path = tmp_path_factory.mktemp("bytes") / "s.toml"
    path.write_bytes(raw)
    try:
        data = load_toml(path)
    except SceneError as exc:
        assert "\n" not in str(exc)
        return
    _loads(data)


# ---- SIGKILL mid-work ------------------------------------------------------------------------------------

@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("DEMBENCH_CACHE", str(tmp_path / "cache"))
    return tmp_path / "cache"


APPENDER = """
import sys
from dembench.io.store import append_rows
path, tag, count = sys.argv[1], sys.argv[2], int(sys.argv[3])
for k in range(count):
    append_rows(path, [{"writer": tag, "k": k, "pad": "x" * 2000}], ["writer", "k", "pad"], key=["writer", "k"])
"""


def test_two_appenders_lose_no_row_and_a_killed_one_leaves_whole_rows(tmp_path):
    out = tmp_path / "rows.csv"
    out.write_text("writer,k,pad\n")
    os.chmod(out, 0o644)
    a = subprocess.Popen([PYTHON, "-c", APPENDER, str(out), "a", "60"])
    b = subprocess.Popen([PYTHON, "-c", APPENDER, str(out), "b", "100000"])
    assert a.wait(120) == 0
    b.send_signal(signal.SIGKILL)                       # mid-append, most likely
    b.wait()
    rows = pd.read_csv(out)
    assert sorted(rows[rows.writer == "a"].k) == list(range(60)), "a row of writer a was lost"
    got = sorted(rows[rows.writer == "b"].k)
    assert got == list(range(len(got))), "writer b's rows have a hole"
    assert (rows.pad.str.len() == 2000).all(), "a partial row"
    assert (out.stat().st_mode & 0o777) == 0o644, "the atomic rewrite changed the file's permissions"


def test_a_killed_sweep_takes_its_point_with_it(tmp_path, cache):
    """The sweep's parent SIGKILLed while its point computes: the point (and its ranks) must not live on."""
    from dembench.bench.beds import settled_bed

    settled_bed("sphere", 50, 1)       # cached first: the point then computes in silence (no broken pipe)
    spec = tmp_path / "s.toml"
    spec.write_text('shapes = ["sphere"]\ncg = [50]\nsearch = ["brute"]\nsteps = 10000000\nwarmup = 0\n'
                    f'repeats = 1\nout = "{tmp_path / "rows.csv"}"\n')
    env = dict(os.environ, DEMBENCH_CACHE=str(cache))
    sweep = subprocess.Popen([str(Path(PYTHON).parent / "dembench"), "sweep", "--spec", str(spec)], env=env,
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.time() + 120
    child = []
    while time.time() < deadline and not child:
        time.sleep(0.5)
        child = _children(sweep.pid)
    assert child, "the sweep started no point"
    time.sleep(4.0)                    # into the timed steps
    assert _alive(child)
    os.kill(sweep.pid, signal.SIGKILL)
    sweep.wait()
    for _ in range(40):
        if not _alive(child):
            return
        time.sleep(0.25)
    for pid in child:
        os.kill(pid, signal.SIGKILL)
    raise AssertionError("the point kept computing after its sweep was killed")


def _children(pid: int) -> list[int]:
    out = subprocess.run(["pgrep", "-P", str(pid)], capture_output=True, text=True).stdout.split()
    return [int(p) for p in out]


def _alive(pids) -> bool:
    alive = False
    for pid in pids:
        try:
            with open(f"/proc/{pid}/stat") as fh:
                alive |= fh.read().split()[2] != "Z"
        except FileNotFoundError:
            pass
    return alive


def test_a_point_past_its_time_limit_is_killed_and_stored_as_failed(tmp_path, cache):
    from dembench.bench.runner import sweep
    from dembench.bench.spec import spec_from_dict

    spec = spec_from_dict({"shapes": ["sphere"], "cg": [50], "search": ["brute"], "steps": 10 ** 7, "warmup": 0,
                           "repeats": 1, "timeout": 3.0, "out": str(tmp_path / "rows.csv")})
    t0 = time.perf_counter()
    rows = sweep(spec)
    assert time.perf_counter() - t0 < 60
    assert list(rows.status) == ["failed"] and "timed out" in rows.reason.iloc[0]

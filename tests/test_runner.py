"""Sweeps that are interrupted (SIGINT, SIGKILL) finish on rerun with no row lost or duplicated; a point
that fails is recorded with its reason and the sweep goes on."""
import signal
import subprocess
import sys
import time

import pytest

from dembench.bench.runner import KEY, sweep
from dembench.bench.spec import spec_from_dict
from dembench.io.store import read_rows

SPEC = """name = "interrupt"
out = "{out}"
shapes = ["sphere"]
cg = [40]
search = ["brute", "cells", "tree"]
steps = 400
warmup = 2
repeats = 3
"""


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("DEMBENCH_CACHE", str(tmp_path / "cache"))
    return tmp_path / "cache"


def _start(spec_path):
    # SIGINT back to its default in the sweep: a shell's background job inherits it ignored, and Python then
    # never raises KeyboardInterrupt, so the interrupt under test would be lost.
    return subprocess.Popen([sys.executable, "-m", "dembench.cli", "sweep", "--spec", str(spec_path)],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))


def _wait_rows(out, k, proc, timeout=240):
    t0 = time.time()
    while time.time() - t0 < timeout:
        if out.exists() and len(read_rows(out)) >= k:
            return
        assert proc.poll() is None, proc.stdout.read().decode()[-2000:]
        time.sleep(0.05)
    raise AssertionError(f"no {k} rows after {timeout} s")


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGKILL])
def test_an_interrupted_sweep_finishes_on_rerun_with_every_row_once(tmp_path, cache, sig):
    out = tmp_path / "rows.csv"
    spec_path = tmp_path / "spec.toml"
    spec_path.write_text(SPEC.format(out=out))
    proc = _start(spec_path)
    _wait_rows(out, 2, proc)
    proc.send_signal(sig)
    proc.wait(timeout=60)
    assert proc.returncode != 0
    first = read_rows(out)
    assert 2 <= len(first) < 9, "the sweep was not interrupted mid-way"
    assert not [p for p in out.parent.iterdir() if p.name.endswith(".tmp") and p.name.startswith(".rows")] \
        or sig == signal.SIGKILL       # SIGKILL may strike mid-write: a temporary file, never a torn CSV
    again = subprocess.run([sys.executable, "-m", "dembench.cli", "sweep", "--spec", str(spec_path)],
                           capture_output=True, text=True, timeout=600)
    assert again.returncode == 0, again.stderr[-2000:]
    rows = read_rows(out)
    keys = rows[KEY].astype(str).agg("|".join, axis=1)
    assert len(rows) == 9 and keys.is_unique, rows[KEY]
    assert (rows.status == "ok").all()
    kept = first[KEY].astype(str).agg("|".join, axis=1)
    assert set(kept) <= set(keys)
    assert set(first.timestamp) <= set(rows.timestamp), "finished rows were measured again"


def test_a_failing_point_is_recorded_and_the_sweep_goes_on(tmp_path, cache):
    beds = cache / "beds"
    beds.mkdir(parents=True)
    from dembench.bench.beds import BED_PROTOCOL
    (beds / f"sphere-n41-seed1-p{BED_PROTOCOL}.h5").write_bytes(b"not an HDF5 file")     # a corrupt bed
    spec = spec_from_dict({"shapes": ["sphere"], "cg": [41, 40], "search": ["cells"], "steps": 3, "warmup": 1,
                           "repeats": 1, "out": str(tmp_path / "rows.csv")})
    rows = sweep(spec)
    assert list(rows.status) == ["failed", "ok"]
    bad = rows.iloc[0]
    assert bad.cg == 41 and "sphere-n41-seed1" in bad.reason and "delete it" in bad.reason, bad.reason
    assert len(read_rows(spec.out)) == 2
    again = sweep(spec)                   # a rerun retries the failed point only
    assert list(again.cg) == [41] and list(again.status) == ["failed"]
    (beds / f"sphere-n41-seed1-p{BED_PROTOCOL}.h5").unlink()     # the fault mended, the next rerun measures it
    mended = sweep(spec)
    assert list(mended.cg) == [41] and list(mended.status) == ["ok"]
    stored = read_rows(spec.out)
    assert len(stored) == 2 and set(stored.status) == {"ok"}
    assert len(sweep(spec)) == 0          # nothing left to do


def _fake_points(monkeypatch, calls):
    """Replace each point's process by one that stores a row per repeat at once (the order is the test)."""
    from dembench.bench import runner
    from dembench.io.store import append_rows

    def run_point(spec, point, todo, log, note=None):
        calls.append((point.search, point.seed, tuple(todo)))
        append_rows(spec.out, [dict(runner._key(spec, point, r), status="ok", t_step=1e-3, t_comm=0.0)
                               for r in todo], runner.COLUMNS, key=KEY)

    monkeypatch.setattr(runner, "_run_point", run_point)


def test_seeds_multiply_the_points_and_interleave_orders_the_repeats(tmp_path, monkeypatch):
    calls = []
    _fake_points(monkeypatch, calls)
    spec = spec_from_dict({"name": "s", "out": str(tmp_path / "rows.csv"), "shapes": ["sphere"], "cg": [40],
                           "search": ["brute", "cells"], "seed": [1, 2], "repeats": 2, "interleave": True})
    assert [(p.search, p.seed) for p in spec.points()] == [("brute", 1), ("brute", 2), ("cells", 1), ("cells", 2)]
    sweep(spec)
    assert calls == [("brute", 1, (0,)), ("brute", 2, (0,)), ("cells", 1, (0,)), ("cells", 2, (0,)),
                     ("brute", 1, (1,)), ("brute", 2, (1,)), ("cells", 1, (1,)), ("cells", 2, (1,))]
    rows = read_rows(tmp_path / "rows.csv")
    assert sorted(set(rows["seed"])) == [1, 2] and len(rows) == 8
    calls.clear()
    sweep(spec)                        # everything measured: nothing runs again
    assert calls == []


def test_rows_stored_before_seeds_were_recorded_count_as_seed_1(tmp_path, monkeypatch):
    import pandas as pd

    calls = []
    _fake_points(monkeypatch, calls)
    spec = spec_from_dict({"name": "s", "out": str(tmp_path / "rows.csv"), "shapes": ["sphere"], "cg": [40],
                           "search": ["brute"], "seed": [1, 2], "repeats": 1})
    from dembench.bench.runner import auto_steps

    old = pd.DataFrame([dict(experiment="s", shape="sphere", search="brute", resolver="analytic", n=40, ranks=1,
                             cg=40, repeat=0, steps=auto_steps("sphere", 40), status="ok", t_step=1e-3)])
    old.to_csv(tmp_path / "rows.csv", index=False)
    sweep(spec)
    assert calls == [("brute", 2, (0,))]           # seed 1's point was there already
    assert sorted(read_rows(tmp_path / "rows.csv")["seed"]) == [1, 2]


def test_a_bad_interleave_or_seed_is_refused_in_one_line(tmp_path):
    from dembench.config import SceneError

    base = {"name": "s", "out": str(tmp_path / "r.csv"), "shapes": ["sphere"], "cg": [40]}
    with pytest.raises(SceneError, match=r"interleave = 'yes': must be true or false"):
        spec_from_dict({**base, "interleave": "yes"})
    with pytest.raises(SceneError, match=r"seed = -1: must be >= 0"):
        spec_from_dict({**base, "seed": [1, -1]})


def test_the_estimate_covers_the_points_it_has_a_reference_for_and_counts_the_rest(tmp_path):
    import pandas as pd

    from dembench.bench.runner import estimate_seconds
    spec = spec_from_dict({"name": "s", "out": str(tmp_path / "rows.csv"), "shapes": ["sphere", "ellipsoid"],
                           "cg": [50, 150], "search": ["cells"], "steps": 10, "warmup": 0, "repeats": 2})
    reference = pd.DataFrame([{"shape": "sphere", "search": "cells", "resolver": "analytic", "ranks": 1, "cg": 50,
                               "n": 50, "t_step": 1e-3, "status": "ok"}])
    seconds, unknown = estimate_seconds(spec, reference)
    assert unknown == 2                                     # the ellipsoid points: no row of their kind
    assert seconds > 2 * 10 * (1e-3 + 3e-3)                 # CG 50 and CG 150 (scaled by n) spheres
    assert estimate_seconds(spec, None) == (0.0, 4)


def test_an_interleaved_sweep_is_estimated_with_a_process_start_per_repeat(tmp_path):
    import pandas as pd

    from dembench.bench.runner import POINT_START_SECONDS, estimate_seconds
    base = {"name": "s", "out": str(tmp_path / "rows.csv"), "shapes": ["sphere"], "cg": [50], "search": ["cells"],
            "steps": 10, "warmup": 0, "repeats": 3}
    reference = pd.DataFrame([{"shape": "sphere", "search": "cells", "resolver": "analytic", "ranks": 1, "cg": 50,
                               "n": 50, "t_step": 1e-3, "status": "ok"}])
    once, _ = estimate_seconds(spec_from_dict(base), reference)
    each, _ = estimate_seconds(spec_from_dict({**base, "interleave": True}), reference)
    assert each - once == pytest.approx(2 * POINT_START_SECONDS)

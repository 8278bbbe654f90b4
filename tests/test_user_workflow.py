"""A user's own work never touches the committed reference (issue 32, item 0): the README's user commands in its
order (sweep -> table 1 -> figures -> make results -> make model -> table 6 --model), run through their real entry
points on a tiny sweep, leave every file under results/ as it was and git's view of the checkout unchanged."""
import hashlib
import os
import subprocess
import sys
from pathlib import Path

import pandas as pd

from dembench import paths
from dembench.io.meta import machine_id

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent


def _snapshot() -> dict:
    return {p.relative_to(ROOT): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted((ROOT / "results").rglob("*")) if p.is_file()}


def _git_status() -> str:
    return subprocess.run(["git", "status", "--porcelain", "--untracked-files=all"], cwd=ROOT, capture_output=True,
                          text=True, check=True).stdout


def _run(cmd, cwd, env):
    proc = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, f"{' '.join(map(str, cmd))}: {proc.stdout[-2000:]}\n{proc.stderr[-2000:]}"
    return proc


def test_the_readme_user_commands_leave_the_reference_as_it_was(tmp_path):
    before, status = _snapshot(), _git_status()
    env = {k: v for k, v in os.environ.items() if k != "DEMBENCH_RESULTS"}
    env["NUMBA_NUM_THREADS"] = "1"
    dembench = str(BIN / "dembench")
    # the dembench commands from a folder of the user's own: their default output, ./runs
    _run([dembench, "sweep", "--shape", "sphere", "--cg", "50", "--steps", "5", "--warmup", "2", "--repeats", "1"],
         tmp_path, env)
    runs = tmp_path / "runs"
    rows = pd.read_csv(runs / "adhoc.csv")
    assert set(rows["status"]) == {"ok"} and set(rows["search"]) == {"brute", "cells"}
    start, machine, boot = rows["sitting"].iloc[0].split("/")           # one sitting, its points' processes too
    assert rows["sitting"].nunique() == 1 and start.endswith("Z") and machine == machine_id()
    _run([dembench, "table", "1", "--from", "runs/adhoc.csv"], tmp_path, env)
    assert (runs / "adhoc-table1.md").read_text().startswith("**Table 1")
    drawn = _run([dembench, "figures", "--from", "runs/adhoc.csv"], tmp_path, env)
    said = drawn.stderr + drawn.stdout
    assert "fig07_phase_shares: skipped" in said and "no one-rank rows at CG 2,000" in said
    assert "fig09_neighbor_time: skipped" in said and "no one-rank ellipsoid or poly-ellipsoid rows" in said
    assert (runs / "adhoc-figures" / "fig06_nsf.png").is_file()
    # the make targets run in the checkout; the model's output goes to the runs folder $DEMBENCH_RESULTS names
    _run(["make", "-s", "-C", str(ROOT), "results"], ROOT, env)
    spec = tmp_path / "model.toml"
    spec.write_text('n = [2500]\nnodes = [1, 2]\nranks_per_node = 16\nmeasured_n = 20000\nmeasured_ranks = [1, 2]\n'
                    'series = [["ellipsoid", "yan2010"]]\nsearches = ["brute", "cells"]\n')
    model_env = {**env, "DEMBENCH_RESULTS": str(runs)}
    _run(["make", "-s", "-C", str(ROOT), "model", f"MODEL_SPEC={spec}"], ROOT, model_env)
    assert {"comm.csv", "model.csv", "model_validation.csv", "model_loo.csv"} <= {p.name for p in runs.iterdir()}
    _run([dembench, "table", "6", "--model", "--n", "2500"], tmp_path, env)
    assert (runs / "tables" / "table6_model_2500.md").is_file()

    assert _snapshot() == before, "a user's command changed a file under results/"
    assert _git_status() == status                  # RESULTS.md too (that the CSVs give it: test_results_text)


def test_the_report_reads_only_the_committed_studies(tmp_path):
    committed = subprocess.run(["git", "ls-files", "results/*.csv"], cwd=ROOT, capture_output=True, text=True,
                               check=True).stdout.split()
    assert {Path(p).stem for p in committed} <= set(paths.REFERENCE_STUDIES), "a committed CSV the report does not list"
    folder = tmp_path / "results"
    folder.mkdir()
    for name in ("paper_serial.csv", "adhoc.csv", "emulated_scale.csv"):
        (folder / name).write_text("a\n1\n")
    assert [p.name for p in paths.reference_studies(folder)] == ["emulated_scale.csv", "paper_serial.csv"]

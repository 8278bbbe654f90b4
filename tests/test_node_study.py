"""`dembench node-study` (issue 31, item 5) end to end, oversubscribed: 4 ranks on this machine's 2 cores on
a small bed (rows flagged oversubscribed, never used as timings); the predictions are written, with their
sha256, before the first multi-rank row is measured."""
import hashlib
import json
import os
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.long
@pytest.mark.mpi
def test_node_study_oversubscribed(tmp_path):
    results = tmp_path / "results"
    results.mkdir()
    for name in ("paper_serial.csv", "comm.csv"):
        (results / name).write_bytes((ROOT / "results" / name).read_bytes())
    out = tmp_path / "node"
    cmd = [sys.executable, "-m", "dembench.cli", "node-study", "--ranks", "1,2,4", "--sizes", "500", "--weak-cg",
           "150", "--shape", "sphere", "--search", "cells", "--calibration-cg", "150", "--budget", "20",
           "--out-dir", str(out)]
    env = {**os.environ, "DEMBENCH_RESULTS": str(results), "NUMBA_NUM_THREADS": "1"}
    proc = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    desc = json.loads((out / "machine.json").read_text())
    assert {"cpu", "cores", "caches", "numa", "mem_bw_gbs", "mpi_library", "host", "id"} <= set(desc)
    assert (results / "machines" / f"{desc['id']}.json").exists()
    predictions = out / "predictions.csv"
    digest = (out / "predictions.sha256").read_text().split()[0]
    assert digest == hashlib.sha256(predictions.read_bytes()).hexdigest()
    check = pd.read_csv(results / "node_model_check.csv")
    assert set(check["ranks"]) == {4} and set(check["scaling"]) == {"strong", "weak"}
    assert check["oversubscribed"].all()                       # 4 ranks on 2 cores
    assert (check["predictions_sha256"] == digest).all()
    assert (check["predictions_written"] <= check["measured_first"]).all()
    assert check["t_measured"].notna().all() and check["t_model"].notna().all() and check["t_emulated"].notna().all()
    scaling = pd.read_csv(out / "scaling.csv")
    assert (scaling["ranks"] == 4).all() and scaling["oversubscribed"].all()
    assert (pd.to_datetime(scaling["timestamp"]).min()
            >= pd.to_datetime(pd.read_csv(predictions)["written"]).max())

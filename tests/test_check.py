"""The ratio gate: bands from a measurement pass; a deliberately slowed kernel fails it."""
import math

import pytest
from click.testing import CliRunner

import dembench.search.cells as cells_module
from dembench.bench import check as gate
from dembench.cli import main


def test_bands_come_from_every_sittings_spread_and_the_speedup_must_be_a_gain(tmp_path):
    path = tmp_path / "ratios.toml"
    first = {r.name: [2.0, 2.1] for r in gate.RATIOS}
    gate.write_bands(first, path)
    bands = gate.write_bands({r.name: [1.6, 2.0] for r in gate.RATIOS}, path)      # a second sitting
    assert len(gate.load_sittings(path)) == 2
    assert all(gate.load_bands(path)[k] == pytest.approx(v, rel=1e-3) for k, v in bands.items())
    for r in gate.RATIOS:
        lo, hi = bands[r.name]                     # values 1.6-2.1: spread 0.5 beyond the worst
        if r.gain:
            assert lo == pytest.approx(gate.MIN_GAIN) and math.isinf(hi)      # 1.1 computed: held at the gain
        elif r.better == "higher":
            assert lo == pytest.approx(1.6 - 0.5) and math.isinf(hi)
        else:
            assert lo == 0.0 and hi == pytest.approx(2.1 + 0.5)
    flat = gate.band_from(gate.RATIOS[1], [1.0, 1.0])
    assert flat == (0.0, pytest.approx(1.0 + gate.FLOOR))                   # no spread: the floor
    for _ in range(gate.MAX_SITTINGS + 2):
        gate.write_bands({r.name: [2.0] for r in gate.RATIOS}, path)
    assert len(gate.load_sittings(path)) == gate.MAX_SITTINGS
    with pytest.raises(Exception, match="below the required gain"):
        gate.write_bands({r.name: [1.0] for r in gate.RATIOS}, path)
    res = CliRunner().invoke(main, ["check", "--baseline", str(tmp_path / "none.toml")])
    assert res.exit_code == 2 and "no baseline" in res.output


def test_the_committed_bands_require_a_two_rank_speedup():
    from dembench.paths import REFERENCE

    bands = gate.load_bands(REFERENCE / "baseline" / "ratios.toml")
    assert bands["parallel_speedup_2_ranks"][0] >= gate.MIN_GAIN > 1.0


@pytest.mark.long
def test_a_slowed_link_cell_kernel_fails_the_gate(tmp_path, monkeypatch):
    path = tmp_path / "ratios.toml"
    from dembench.paths import REFERENCE

    committed = gate.load_sittings(REFERENCE / "baseline" / "ratios.toml")      # the spread the gate's bands have
    gate.write_bands(gate.measure(quick=True), path, history=committed)
    res = CliRunner().invoke(main, ["check", "--quick", "--baseline", str(path)])
    assert res.exit_code == 0, res.output

    fast = cells_module._cell_pairs

    def slowed(x, r, n_owned, out):          # the regression: link cells doing its work four times
        for _ in range(3):
            fast(x, r, n_owned, out)
        return fast(x, r, n_owned, out)
    monkeypatch.setattr(cells_module, "_cell_pairs", slowed)
    res = CliRunner().invoke(main, ["check", "--quick", "--baseline", str(path)])
    assert res.exit_code == 1, res.output
    line = next(l for l in res.output.splitlines() if l.startswith("neighbor_brute_over_cells_5000"))
    assert line.endswith("FAIL")
    assert res.output.count("measuring again") == gate.RETRIES


def test_a_failing_ratio_reports_the_load_and_the_two_core_one_waits_for_quiet(monkeypatch):
    name = "parallel_speedup_2_ranks"
    bands = {r.name: (0.0, math.inf) for r in gate.RATIOS}
    bands[name] = (1.5, math.inf)
    measured = iter([{r.name: 1.0 for r in gate.RATIOS} | {name: 1.2}, {name: 1.9}])
    monkeypatch.setattr(gate, "measure", lambda quick, names=None: next(measured))
    busy = iter([1.4, 1.4, 0.9, 0.1])           # another process's load, then quiet
    monkeypatch.setattr(gate, "cores_busy", lambda seconds=1.0: next(busy))
    lines = []
    ok, rows = gate.run(True, bands, log=lines.append)
    assert ok and next(r for r in rows if r["ratio"] == name)["measured"] == 1.9
    text = "\n".join(lines)
    assert "machine load: 1.40 of" in text and "waiting for the machine to be quiet (1.40 cores busy" in text
    assert "0.10 cores busy after" in text


def test_cores_busy_is_between_none_and_all():
    import os

    assert 0.0 <= gate.cores_busy(0.2) <= (os.cpu_count() or 1) + 1e-9

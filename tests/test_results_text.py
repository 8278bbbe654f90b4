"""RESULTS.md is rendered from its template and the CSVs (issue 21): the committed file is what the
committed CSVs give, a placeholder that does not evaluate is refused naming its line, and a changed
measurement changes the text."""
import shutil
from pathlib import Path

import pandas as pd
import pytest

from dembench.report import results_text

RESULTS = Path(__file__).resolve().parents[1] / "results"


def test_the_committed_results_text_is_what_the_committed_csvs_give(capsys):
    assert results_text.main(["--results", str(RESULTS), "--check"]) == 0, capsys.readouterr().err


def test_a_placeholder_that_does_not_evaluate_is_refused_with_its_line(tmp_path):
    with pytest.raises(results_text.TemplateError, match=r"RESULTS.in.md line 3: .*no_such_name"):
        results_text.render("a\nb {{ 1 + 1 }}\n{{ no_such_name | .2f }}\n", tmp_path)
    with pytest.raises(results_text.TemplateError, match=r"line 1: .*no point sphere, analytic, brute, CG 7"):
        results_text.render('{{ serial.v("sphere", "analytic", "brute", 7) }}', RESULTS)


def test_values_spans_and_literal_braces_are_written_as_specified(tmp_path):
    assert results_text.render("{{ 2 / 3 | .3f }} {{ (1.04, 2.5) | .1f }} {{ (3.0, 3.01) | .1f }} {{{{x}}",
                               tmp_path) == "0.667 1.0–2.5 3.0 {{x}}"


def test_a_placeholder_may_run_over_lines(tmp_path):
    assert results_text.render("a {{ 1\n     + 2 | .1f }} b {{ max(1,\n  5) }}", tmp_path) == "a 3.0 b 5"


def test_measured_numbers_are_written_in_the_texts_forms():
    sig, sci, pct = results_text.sig, results_text.sci, results_text.pct
    assert [sig(5.8), sig(297.01), sig(0.04501, 2), sig(84.5), sig(20816.0), sig(999.7)] == \
        ["5.80", "297", "0.045", "84.5", "20,816", "1,000"]
    assert sci(99.99) == "1.0e2"
    assert [sci(5.46e-9), sci(1.93e9), sci(0.198), sci(-5.6e-6, sign=True), sci(2.7e-6, sign=True)] == \
        ["5.5e-9", "1.9e9", "0.20", "−5.6e-6", "+2.7e-6"]
    assert sci(0.015, exp=True) == "1.5e-2" and results_text.sci_span([5.3e-5, 1.5e-2], exp=True) == "5.3e-5–1.5e-2"
    assert [pct(0.1529, sign=True), pct(-0.117, 0, sign=True), pct(0.0364)] == ["+15.3%", "−12%", "3.6%"]
    assert [results_text.signed(-19.2, ".0f"), results_text.signed(0.8)] == ["−19", "+0.8"]


def test_impacts_seen_at_two_scales_count_once_where_the_resolver_is_scale_free(tmp_path):
    rows = [dict(resolver=r, shape="disk 1:1:0.1", size=z, speed=1.0, pose="random", seed=k, outcome=o,
                 energy_change=e) for r, outcome_at in (("support", {1e-3: "conserves", 1e-5: "conserves"}),
                                                       ("thresholds", {1e-3: "conserves", 1e-5: "gains energy"}))
            for z, o in outcome_at.items() for k, e in ((0, 1e-5), (1, 2e-5))]
    pd.DataFrame(rows).to_csv(tmp_path / "impact.csv", index=False)
    impact = results_text.Impact(tmp_path / "impact.csv")
    assert impact.scale_free("support") and impact.count("support") == 2 and impact.scale_gap("support") == 0
    assert not impact.scale_free("thresholds") and impact.count("thresholds") == 4
    assert impact.count("thresholds", "disk", outcome="gains energy") == 2 and impact.agree("thresholds") == 0


def test_a_changed_measurement_changes_the_text_and_fails_the_check(tmp_path, capsys):
    for f in ("RESULTS.in.md", "RESULTS.md"):
        shutil.copy(RESULTS / f, tmp_path / f)
    for f in [*RESULTS.glob("*.csv"), *RESULTS.glob("*.txt")]:
        shutil.copy(f, tmp_path / f.name)
    shutil.copytree(RESULTS / "baseline", tmp_path / "baseline")
    cost = pd.read_csv(tmp_path / "resolver_cost.csv")
    cost.loc[(cost.resolver == "yan2010") & (cost.cg == 500), "us_per_pair"] *= 2.0
    cost.to_csv(tmp_path / "resolver_cost.csv", index=False)
    assert results_text.main(["--results", str(tmp_path), "--check"]) == 1
    assert "run `make results`" in capsys.readouterr().err
    assert results_text.main(["--results", str(tmp_path)]) == 0      # the committed text's check is its own test
    assert (tmp_path / "RESULTS.md").read_text() != (RESULTS / "RESULTS.md").read_text()

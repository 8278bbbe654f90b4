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


def test_a_changed_measurement_changes_the_text_and_fails_the_check(tmp_path, capsys):
    for f in ("RESULTS.in.md", "RESULTS.md"):
        shutil.copy(RESULTS / f, tmp_path / f)
    for f in RESULTS.glob("*.csv"):
        shutil.copy(f, tmp_path / f.name)
    assert results_text.main(["--results", str(tmp_path), "--check"]) == 0
    cost = pd.read_csv(tmp_path / "resolver_cost.csv")
    cost.loc[(cost.resolver == "yan2010") & (cost.cg == 500), "us_per_pair"] *= 2.0
    cost.to_csv(tmp_path / "resolver_cost.csv", index=False)
    assert results_text.main(["--results", str(tmp_path), "--check"]) == 1
    assert "run `make results`" in capsys.readouterr().err
    assert results_text.main(["--results", str(tmp_path)]) == 0
    assert results_text.main(["--results", str(tmp_path), "--check"]) == 0
    assert (tmp_path / "RESULTS.md").read_text() != (RESULTS / "RESULTS.md").read_text()

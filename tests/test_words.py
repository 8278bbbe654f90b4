"""Words from numbers (issue 32, item 1): the report's qualifiers come from report/words.py's rules only."""
import re
from pathlib import Path

import pytest

from dembench.report import words

TEMPLATE = Path(__file__).resolve().parents[1] / "results" / "RESULTS.in.md"


def hand_written(template: str) -> list[str]:
    """The qualifiers in a template's own text: outside {{ }} placeholders, the <!-- rules --> block and
    <q>...</q> quotations of the paper's claims; "line N: ...word..." each."""
    blank = lambda m: re.sub(r"[^\n]", " ", m.group(0))
    text = re.sub(r"\{\{.*?\}\}", blank, template, flags=re.S)
    text = re.sub(r"<!-- rules -->.*?<!-- /rules -->", blank, text, flags=re.S)
    text = re.sub(r"<q>.*?</q>", blank, text, flags=re.S)
    pattern = re.compile(r"\b(" + "|".join(re.escape(w) for w in words.QUALIFIERS) + r")\b", re.I)
    return [f"line {text.count(chr(10), 0, m.start()) + 1}: {m.group(0)}" for m in pattern.finditer(text)]


def test_no_qualifier_is_written_by_hand():
    found = hand_written(TEMPLATE.read_text())
    assert not found, f"qualifiers outside a rule's output in RESULTS.in.md: {found}"


def test_a_qualifier_planted_by_hand_is_caught():
    planted = TEMPLATE.read_text() + "\nThe new kernel is faster than the old one.\n"
    assert any(f.endswith("faster") for f in hand_written(planted))
    assert not hand_written("cells is {{ words.compare(0.5, 0.8) }}; <q>brute is faster</q>")


@pytest.mark.parametrize("lo, hi, expect", [(0.5, 0.8, "faster"), (1.2, 1.5, "slower"), (0.95, 1.05, "as fast"),
                                            (0.85, 1.05, "not resolved")])
def test_compare_by_its_interval(lo, hi, expect):
    assert words.compare(lo, hi) == expect


def test_flat_superlinear_and_the_verdicts():
    assert words.flat(0.93, 1.08) == "flat" and words.flat(0.95, 1.2) == "not resolved"
    assert words.flat(1.2, 1.4) == "rising" and words.linearity(1.02, 1.3) == "superlinear"
    assert words.verdict(0.8, 1.1, 0.984) == "reproduced"
    assert words.verdict(1.1, 1.2, 1.401) == "reproduced in direction"
    assert words.verdict(1.06, 1.3, 0.78) == "contradicted"
    assert words.verdict(0.9, 1.2, 0.78) == "not resolved"
    assert words.verdict(0.98, 1.2, None, direction="above") == "not resolved"
    assert words.flat_verdict(0.95, 1.05) == "reproduced" and words.flat_verdict(1.2, 1.3) == "contradicted"


def bold_numbers_without_interval(report: str) -> list[str]:
    """Bold spans of a rendered report that state a number but no interval ("[lo, hi]"): ids (F1, Table 6,
    Fig. 7, issue 12), CG and bed sizes and 10^k do not count as numbers stated."""
    out = []
    for m in re.finditer(r"\*\*(.+?)\*\*", report, flags=re.S):
        span = " ".join(m.group(1).split())
        if span.startswith("Table"):
            continue                       # a table's title
        bare = re.sub(r'"[^"]*"|\b(F\d|Tables? \d+(–\d+)?|Figs?\. \d+(–\d+)?|issue \d+|CG ≤? ?~?[\d,]+( down to [\d,]+)?|'
                      r"n = [\d,]+|[\d,]+ (bodies|ellipsoids|spheres|particles|ranks|nodes)|10[⁰¹²³⁴⁵⁶⁷⁸⁹]+|Eq\. \d|"
                      r"O\(n²?\)|\d-rank|yan2010[\w-]*)", "", span)
        if re.search(r"\d", bare) and "[" not in span:
            out.append(span)
    return out


def test_every_bold_number_carries_its_interval():
    report = (TEMPLATE.parent / "RESULTS.md").read_text()
    found = bold_numbers_without_interval(report)
    assert not found, f"bold numbers without an interval in RESULTS.md: {found}"
    assert bold_numbers_without_interval("**4.6× faster**") and not bold_numbers_without_interval("**1.16 [1.1, 1.24]**")
    assert bold_numbers_without_interval("| 27,000 | dembench | **0.0456** |")       # a table cell is no exception

"""The words RESULTS.md may use of a result, each from a rule on its interval (issue 32, item 1). The rules,
stated once here and in docs/words.md (the report quotes them at its top):

- "flat", "as fast", "independent of": only when the whole interval lies within ±LEVEL of the reference;
- "faster" / "slower", "above" / "below", "superlinear" / "sublinear": only when the interval excludes the
  reference on that side;
- "reproduced": the paper's value lies inside our interval ("reproduced in direction": its direction does,
  our whole interval on the paper's side of the reference); "contradicted": our interval excludes it on the
  other side of the reference; "not resolved" otherwise. The same for every qualifier: an interval that
  settles none of the cases says "not resolved".

An interval is (lo, hi) of a ratio; its reference is 1 unless said. tests/test_words.py fails when one of
QUALIFIERS appears in RESULTS.in.md's own text (outside a {{ }} placeholder and outside the rules block).
"""
from __future__ import annotations

LEVEL = 0.10
# the qualifiers only a rule may write (word stems; the test matches whole words and their -er / -ly forms)
QUALIFIERS = ("flat", "as fast", "independent of", "faster", "slower", "superlinear", "sublinear", "reproduced",
              "reproduces", "contradicted", "contradicts", "cheaper", "costlier", "dearer")


def within(lo: float, hi: float, ref: float = 1.0, level: float = LEVEL) -> bool:
    """The whole interval within ±level of ref."""
    return ref * (1 - level) <= lo and hi <= ref * (1 + level)


def side(lo: float, hi: float, ref: float = 1.0) -> str:
    """"above" / "below" when the interval excludes ref on that side, else "level"."""
    return "above" if lo > ref else "below" if hi < ref else "level"


def compare(lo: float, hi: float, ref: float = 1.0, above: str = "slower", below: str = "faster",
            alike: str = "as fast") -> str:
    """A ratio's word (a time ratio a / b: "slower" when it excludes 1 from above, "faster" from below, "as fast"
    when it lies within ±LEVEL of 1, else "not resolved")."""
    s = side(lo, hi, ref)
    if s != "level":
        return above if s == "above" else below
    return alike if within(lo, hi, ref) else "not resolved"


def flat(lo: float, hi: float, ref: float = 1.0, up: str = "rising", down: str = "falling") -> str:
    """"flat" when the interval lies within ±LEVEL of ref; `up` / `down` when it excludes ref beyond that on
    a side; else "not resolved"."""
    if within(lo, hi, ref):
        return "flat"
    s = side(lo, hi, ref)
    return up if s == "above" else down if s == "below" else "not resolved"


def linearity(lo: float, hi: float) -> str:
    """An efficiency interval's word: "superlinear" above 1, "sublinear" below, else "not resolved"."""
    return compare(lo, hi, 1.0, above="superlinear", below="sublinear", alike="not resolved")


def verdict(lo: float, hi: float, paper: float | None, ref: float = 1.0, direction: str | None = None) -> str:
    """Ours (lo, hi) against the paper's value (or, with paper None, its `direction`, "above" or "below" ref):
    "reproduced", "reproduced in direction", "contradicted" or "not resolved"."""
    if paper is not None and lo <= paper <= hi:
        return "reproduced"
    claimed = direction or (None if paper is None else side(paper, paper, ref))
    ours = side(lo, hi, ref)
    if claimed in ("above", "below") and ours == claimed:
        return "reproduced in direction"
    if claimed in ("above", "below") and ours not in ("level", claimed):
        return "contradicted"
    return "not resolved"


def flat_verdict(lo: float, hi: float, ref: float = 1.0) -> str:
    """A claim that a quantity stays at ref ("near-constant"): "reproduced" when ours is flat (within ±LEVEL),
    "contradicted" when ours lies wholly beyond ±LEVEL of ref, else "not resolved"."""
    if within(lo, hi, ref):
        return "reproduced"
    if lo > ref * (1 + LEVEL) or hi < ref * (1 - LEVEL):
        return "contradicted"
    return "not resolved"


def interval(value: float, lo: float, hi: float, digits: int = 3) -> str:
    """"v [lo, hi]" with `digits` significant digits."""
    f = (lambda x: f"{x:.{digits}g}")
    return f"{f(value)} [{f(lo)}, {f(hi)}]"

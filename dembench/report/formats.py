"""How RESULTS.md writes a number: significant digits, measured errors, spans, signed values and
percentages, and the numbers a stopped run's reason carries. Pure functions of their arguments."""
from __future__ import annotations

import re

import numpy as np
import pandas as pd


EN_DASH = "–"


def span(values) -> tuple[float, float]:
    """(min, max) of values, NaNs left out."""
    v = np.asarray([x for x in values if x is not None], float)
    v = v[~np.isnan(v)]
    if v.size == 0:
        raise ValueError("span of no values")
    return float(v.min()), float(v.max())


def commits(rows: pd.DataFrame) -> str:
    """The commits rows were measured at, in words ('abc1234+' is uncommitted changes on top of abc1234)."""
    found = sorted(set(rows["git"].astype(str)))
    dirty = [c for c in found if c.endswith("+")]
    return ", ".join(found) + (f" ({', '.join(dirty)}: uncommitted changes on top of that commit)" if dirty else "")


def sig(x: float, digits: int = 3) -> str:
    """x to `digits` significant digits, trailing zeros kept (5.80, 0.0450, 297; 1,234 from 10**digits)."""
    x = float(x)
    if abs(float(f"{x:.{digits}g}")) >= 10 ** digits:    # rounded first: 999.7 is 1,000, not 1.00e+03
        return f"{x:,.0f}"
    return f"{x:#.{digits}g}".rstrip(".")


def sci(x: float, digits: int = 2, sign: bool = False, exp: bool = False) -> str:
    """x as the text writes measured errors: fixed from 0.01 to 100 (0.20, 5.2), else (or always, with
    `exp`) 5.5e-9 or 1.9e9; with `sign`, a leading + or −."""
    x = float(f"{float(x):.{digits}g}")                   # rounded first: 99.99 -> 100, then the branch
    a = abs(x)
    if a == 0 or (0.01 <= a < 100 and not exp):
        body = f"{a:#.{digits}g}".rstrip(".")
    else:
        mantissa, exponent = f"{a:.{digits - 1}e}".split("e")
        body = f"{mantissa}e{int(exponent)}"
    return ("−" if x < 0 else "+" if sign else "") + body


def sci_span(values, digits: int = 2, exp: bool = False) -> str:
    """(min, max) of values written with sci(), 'lo–hi' (one value when they are equal)."""
    lo, hi = (sci(v, digits, exp=exp) for v in span(values))
    return lo if lo == hi else f"{lo}{EN_DASH}{hi}"


def signed(x: float, spec: str = ".1f") -> str:
    """x formatted with spec and always signed, + or − (−19, +0.8)."""
    return ("−" if x < 0 else "+") + format(abs(float(x)), spec)


def pct(x: float, digits: int = 1, sign: bool = False) -> str:
    """A fraction x as a percentage with `digits` decimals (0.153 -> 15.3%); with `sign`, a leading + or −."""
    x = 100.0 * float(x)
    return ("−" if x < 0 else "+" if sign else "") + f"{abs(x):.{digits}f}%"


REASON = {"step": r"at step (\d+)",
          "energy": r"([0-9.e+-]+) of the run's energy scale",
          "overlap": r"overlap ([0-9.e+-]+) of the smaller radius"}


def from_reason(reason: str, field: str) -> float:
    """A number a guard wrote in a stopped run's reason: the step it stopped at ("step"), the energy grown as
    a fraction of the run's energy scale ("energy"), or the overlap over the smaller radius ("overlap")."""
    m = re.search(REASON[field], str(reason))
    if not m:
        raise ValueError(f"no {field} in the reason {reason!r}")
    return float(m.group(1))

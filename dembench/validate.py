"""The one validation layer every entry point shares (scenes, specs, restarts, beds, CSV readers, the Python
API, the command line): numbers finite and within their physical range, integers integral, sizes bounded
before anything is allocated, names that become file names checked, special files refused.

Every check raises `InputError` (a ValueError; SceneError, SnapshotError and ResultsError derive from it)
with one line naming the field, the value given and what is allowed, e.g.
``material.density = 1e+308: must be in [1, 1e+05] (kg/m^3)``. Units are SI.
"""
from __future__ import annotations

import math
import numbers
import os
import re
import stat
from pathlib import Path


class InputError(ValueError):
    """An input is missing, malformed or out of range (message: one line naming the field)."""


# The physical range of every kind of number a scene, restart or bed holds: (lo, hi, unit). A value outside
# is no scene any DEM study runs (the ranges span gels to diamond, aerogels to osmium, nanometres to metres).
RANGES = {
    "density": (1.0, 1e5, "kg/m^3"),
    "youngs_modulus": (1e3, 1e13, "Pa"),
    "friction": (0.0, 10.0, ""),
    "length": (1e-9, 1e3, "m"),                  # semi-axes, spacings, skins
    "coordinate": (-1e6, 1e6, "m"),              # positions, box corners
    "velocity": (-1e4, 1e4, "m/s"),              # per component
    "angular_velocity": (-1e9, 1e9, "rad/s"),    # per component
    "gravity": (-1e4, 1e4, "m/s^2"),             # per component
    "dt": (1e-15, 1.0, "s"),
    "time": (0.0, 1e9, "s"),
}
MAX_STEPS = 10 ** 12          # steps of one run: past this no machine finishes (and 2^63 overflows a counter)
MAX_BODIES = 2 ** 31 - 1      # rows of one bed (ids are int64, but every index array is sized by it)
MAX_RANKS = 4096              # ranks one sweep point launches on one machine
MAX_NAME = 100                # characters of a name that becomes a file name
NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._+-]*")


def _fmt(v, bound: bool = False) -> str:
    """A value as given (repr: 5e-324, 1e+308) or a bound as a reader types it: 0.0, 0.5, 2650.0, but
    1e+13 and 1e-09."""
    if isinstance(v, bool) or not isinstance(v, numbers.Real):
        return repr(v)
    if isinstance(v, numbers.Integral):
        return str(int(v))
    v = float(v)
    return repr(v) if v == 0 or (1e-4 <= abs(v) < 1e7 and math.isfinite(v)) or not bound else f"{v:g}"


def _range_text(lo, hi, lo_open, hi_open, unit="") -> str:
    left, right = "(" if lo_open else "[", ")" if hi_open else "]"
    text = (f"{left}{_fmt(lo, True) if lo is not None else '-inf'}, "
            f"{_fmt(hi, True) if hi is not None else 'inf'}{right}")
    return text + (f" ({unit})" if unit else "")


def is_number(v, integer: bool = False) -> bool:
    """A real number (Python or numpy int or float; not a bool), an integer when `integer`."""
    if isinstance(v, bool) or not isinstance(v, numbers.Real):
        return False
    return isinstance(v, numbers.Integral) if integer else True


def number(field: str, v, *, lo=None, hi=None, lo_open=False, hi_open=False, integer=False, kind=None):
    """v as a float (an int when `integer`), refused unless a finite number within [lo, hi] (or the range of
    RANGES[kind], which `lo` and `hi` narrow)."""
    unit = ""
    if kind is not None:
        klo, khi, unit = RANGES[kind]
        lo = klo if lo is None else max(lo, klo)
        hi = khi if hi is None else min(hi, khi)
    if not is_number(v, integer):
        raise InputError(f"{field} = {v!r}: must be {'an integer' if integer else 'a number'}")
    if not math.isfinite(v):
        raise InputError(f"{field} = {v!r}: must be finite")
    if ((lo is not None and (v < lo or (lo_open and v == lo)))
            or (hi is not None and (v > hi or (hi_open and v == hi)))):
        raise InputError(f"{field} = {_fmt(v)}: must be in "
                         f"{_range_text(lo, hi, lo_open, hi_open, unit)}")
    return int(v) if integer else float(v)


def vector(field: str, v, sizes=(3,), *, kind=None, lo=None, hi=None, lo_open=False) -> tuple:
    """v (a list, tuple or 1-d array of numbers, of one of `sizes`) as a tuple of floats, each checked as
    `number` with `kind`, `lo`, `hi`."""
    try:
        items = list(v) if not isinstance(v, (str, bytes, dict)) else None
    except TypeError:
        items = None
    want = " or ".join(str(s) for s in sizes)
    if items is None or len(items) not in sizes or not all(is_number(c) for c in items):
        raise InputError(f"{field} = {v!r}: must be a list of {want} numbers")
    if not all(math.isfinite(c) for c in items):
        raise InputError(f"{field} = {[float(c) for c in items]}: must be finite")
    try:
        return tuple(number(field, c, kind=kind, lo=lo, hi=hi, lo_open=lo_open) for c in items)
    except InputError as exc:
        rng = str(exc).split(": must be in ", 1)[-1]
        raise InputError(f"{field} = {[float(c) for c in items]}: every value must be in {rng}") from None


def quaternion(field: str, v) -> tuple[float, float, float, float]:
    """A rotation as a unit quaternion (w, x, y, z) from any finite non-zero 4-vector, however large or small
    its components (scaled by the largest before the norm, so 1e200 and 1e-200 neither overflow nor vanish)."""
    q = vector(field, v, (4,))
    big = max(abs(c) for c in q)
    if big == 0:
        raise InputError(f"{field} = {list(q)}: must be a non-zero quaternion (w, x, y, z)")
    if not 1e-150 < big < 1e150:            # only then: the plain norm of a common one keeps its last bits
        q = [c / big for c in q]
    norm = math.sqrt(sum(c * c for c in q))
    return tuple(c / norm for c in q)


def name(field: str, v) -> str:
    """A name that becomes a file name (an experiment, a scene): letters, digits and . _ + - only, not
    starting with a dot or a dash, at most MAX_NAME characters; never a path."""
    if not isinstance(v, str) or not NAME.fullmatch(v) or len(v) > MAX_NAME or ".." in v:
        raise InputError(f"{field} = {v!r}: must be a name of at most {MAX_NAME} letters, digits and . _ + - "
                         "(not a path; not starting with . or -)")
    return v


def regular_file(field: str, path) -> Path:
    """`path` if it names a regular file (or a link to one); a FIFO, a device, a socket or a folder is refused
    before it is opened (opening a FIFO blocks; a device never ends)."""
    p = Path(path)
    try:
        mode = os.stat(p).st_mode
    except FileNotFoundError:
        raise InputError(f"{field} {p}: no such file") from None
    except OSError as exc:
        raise InputError(f"{field} {p}: cannot be read ({exc.strerror or exc})") from None
    if stat.S_ISDIR(mode):
        raise InputError(f"{field} {p}: is a directory, not a file")
    if not stat.S_ISREG(mode):
        kind = ("a FIFO" if stat.S_ISFIFO(mode) else "a device" if stat.S_ISCHR(mode) or stat.S_ISBLK(mode)
                else "a socket" if stat.S_ISSOCK(mode) else "not a regular file")
        raise InputError(f"{field} {p}: is {kind}, not a regular file")
    return p


def available_memory() -> int:
    """Bytes of memory this process can still use: MemAvailable (Linux), else physical memory; 0 where
    unknown."""
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        return 0


def fits_in_memory(field: str, value, nbytes: float, what: str):
    """Refuse, before allocating, an input whose arrays (`nbytes`, an estimate stated in `what`) exceed the
    memory this machine has free."""
    have = available_memory()
    if have and nbytes > have:
        raise InputError(f"{field} = {value}: needs about {nbytes / 2 ** 30:.3g} GiB ({what}), more than the "
                         f"{have / 2 ** 30:.3g} GiB of memory free here")


__all__ = ["InputError", "MAX_BODIES", "MAX_NAME", "MAX_RANKS", "MAX_STEPS", "RANGES", "available_memory",
           "fits_in_memory", "is_number", "name", "number", "quaternion", "regular_file", "vector"]

"""A command's outputs checked against its inputs before anything is written: no output may be an input (the
same file by resolved path, symlink or hard link) or another output of the same command, and no output may
replace a file that holds another kind of content (a model's predictions over measured rows)."""
from __future__ import annotations

import os
import re
from pathlib import Path

from ..validate import InputError
from .atomic import probe_writable


def _same(a: Path, b: Path) -> bool:
    """Whether paths a and b name one file: equal once resolved, or (both existing) one inode."""
    if a.resolve() == b.resolve():
        return True
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False


def guard(outputs: dict, inputs: dict | None = None):
    """Refuse (InputError, one line) when an output names the same file as an input or as another output.
    `outputs` and `inputs` map a label (the option, e.g. "--output") to a path or None (not given); a label
    may map to a list of paths (the CSVs a command reads)."""
    def flat(named):
        out = []
        for label, value in (named or {}).items():
            for p in (value if isinstance(value, (list, tuple)) else [value]):
                if p is not None:
                    out.append((label, Path(p)))
        return out

    outs, ins = flat(outputs), flat(inputs)
    for k, (label, path) in enumerate(outs):
        for other, source in ins:
            if _same(path, source):
                raise InputError(f"{label} {path}: is {other} {source} (an output must not overwrite an input)")
        for other, second in outs[:k]:
            if _same(path, second):
                raise InputError(f"{label} {path}: is also {other} (two outputs of one command must differ)")


def series_members(output) -> re.Pattern:
    """The names `run --output X --every K` gives the files of its series beside X: <stem>-<9 digits><suffix>."""
    p = Path(output)
    return re.compile(re.escape(p.stem) + r"-\d{9}" + re.escape(p.suffix))


def guard_series(output, inputs: dict):
    """Refuse a snapshot series whose member names (series_members) would replace one of `inputs`."""
    pattern = series_members(output)
    folder = Path(output).resolve().parent
    for label, p in inputs.items():
        if p is not None and Path(p).resolve().parent == folder and pattern.fullmatch(Path(p).name):
            raise InputError(f"--output {output}: its series files <stem>-<step>{Path(output).suffix} would "
                             f"replace {label} {p}")


def guard_kind(label: str, path, columns: tuple[str, ...], what: str):
    """Refuse an output CSV that exists and lacks one of `columns` (the header of what the command writes):
    it holds something else (`what` names what the command writes), which it would destroy."""
    p = Path(path)
    if not p.exists() or p.stat().st_size == 0:
        return
    try:
        with open(p, encoding="utf-8", errors="replace") as fh:
            header = fh.readline().strip().split(",")
    except OSError:
        return                      # the write's own probe says why it cannot be written
    missing = [c for c in columns if c not in header]
    if missing:
        raise InputError(f"{label} {p}: holds rows that are not {what} (no column {missing[0]}); it would be "
                         "replaced: give another file")


__all__ = ["guard", "guard_kind", "guard_series", "series_members"]


def require_writable(path, what: str):
    """Refuse (InputError), before any work, an output that cannot be written (a probe file is created
    beside it); `what` names it in the message (an option, e.g. "--out")."""
    why = probe_writable(path)
    if why:
        raise InputError(f"{what} {path}: cannot be written ({why})")

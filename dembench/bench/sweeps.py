"""A sweep as `dembench sweep` asks for one, callable from Python with the command's names: the spec from a
spec file with flags over its fields (`spec_from_flags`), what it will do and about how long it will take
(`plan_lines`), and what came of it (`outcome`). The sweep itself is runner.sweep.

    spec = spec_from_flags(shapes=["ellipsoid"], cgs=[50, 150, 500])
    print("\\n".join(plan_lines(spec)))
    rows = runner.sweep(spec)
    table, failures, error = outcome(rows, spec)
"""
from __future__ import annotations

from pathlib import Path

import pandas as pd

from .. import paths
from ..config import load_toml
from ..io.outputs import guard, require_writable
from ..io.store import ResultsError, ok_rows, read_sweep_rows
from ..validate import InputError, name
from .beds import check_cached, to_deposit
from .runner import estimate_seconds, summarize
from .spec import Spec, spec_from_dict

DEFAULT = {"shapes": ["sphere"], "cg": [50, 150, 500, 2000, 5000]}      # a sweep without a spec file
# the committed studies whose step times estimate a sweep's duration
ESTIMATED_FROM = ("paper_serial.csv", "parallel_strong.csv", "parallel_weak.csv")


def spec_from_flags(spec_path=None, shapes=None, cgs=None, ns=None, ranks=None, searches=None, resolvers=None,
                    steps=None, warmup=None, repeats=None, seed=None, protocol=None, experiment=None, out=None,
                    timeout=None, replicate=False) -> Spec:
    """The sweep's Spec: the spec file's fields (or DEFAULT) with every flag given replacing its field (--cg
    replaces a file's n, --n its cg); its output checked first (not the spec file, writable, a sweep CSV
    already if it exists). Refused inputs raise InputError (SceneError) in one line."""
    data = load_toml(spec_path) if spec_path else dict(DEFAULT)
    if ns is not None:
        data.pop("cg", None)
    if cgs is not None:
        data.pop("n", None)
    flags = {"shapes": shapes, "cg": cgs, "n": ns, "ranks": ranks, "search": searches, "resolver": resolvers,
             "steps": steps, "warmup": warmup, "repeats": repeats, "seed": seed, "protocol": protocol,
             "name": experiment, "out": out, "timeout": timeout, "replicate": True if replicate else None}
    data = {**data, **{k: v for k, v in flags.items() if v is not None}}
    if out is None and experiment is not None:
        data["out"] = str(paths.study_csv(name("--experiment", experiment)))
    spec = spec_from_dict(data, name=Path(spec_path).stem if spec_path else "adhoc")
    label = "--out" if out else "out"
    guard({label: spec.out}, {"--spec": spec_path})
    require_writable(spec.out, label)
    try:
        read_sweep_rows(spec.out)          # rows are appended to it: it must be a sweep's CSV already
    except ResultsError as exc:
        raise InputError(f"{exc}: choose another --out") from None
    return spec


def plan_lines(spec: Spec) -> list[str]:
    """What the sweep will do: its points, repeats and output, the time the committed studies' step times
    give it, and the beds it must deposit first (neither shipped nor cached). Reads the shipped manifest and
    the cached beds: a damaged one is refused here (InputError)."""
    points = spec.points()
    studies = [p for p in map(paths.reference_csv, ESTIMATED_FROM) if p]
    reference = pd.concat([read_sweep_rows(p) for p in studies], ignore_index=True) if studies else None
    seconds, unknown = estimate_seconds(spec, reference)
    guess = "no estimate (no committed point of this kind)"
    if unknown < len(points):
        guess = ((f"about {seconds / 60:.0f} min" if seconds >= 90 else f"about {seconds:.0f} s")
                 + f" (from the committed studies' step times in {studies[0].parent}, once the beds are there)")
        if unknown:
            guess += f" for {len(points) - unknown} points, and {unknown} with no committed point of their kind"
    beds_first = to_deposit(p.bed for p in points)
    check_cached(p.bed for p in points)
    lines = [f"sweep {spec.name}: {len(points)} points x {spec.repeats} repeats -> {spec.out}; {guess}"]
    if beds_first:
        lines.append(f"  first {len(beds_first)} beds to deposit (not shipped, not cached): {'; '.join(beds_first)}")
    return lines


def outcome(rows: pd.DataFrame, spec: Spec) -> tuple[str, list[str], str | None]:
    """(the medians table of the measured repeats, one line per failed point, the error to end on or None)
    of a sweep's rows (runner.sweep's)."""
    if not len(rows):
        return "", [], None
    ok = ok_rows(rows)
    table = summarize(ok).to_string(index=False, float_format=lambda v: f"{v:.4g}") if len(ok) else ""
    failed = rows[rows["status"] == "failed"]
    lines = [f"failed: {r['shape']} cg={r['cg']} ranks={r['ranks']} {r['search']} {r['resolver']}: {r['reason']}"
             for _, r in failed.drop_duplicates(["shape", "cg", "search", "resolver", "ranks"]).iterrows()]
    error = (f"{len(failed)} of {len(rows)} repeats failed (stored as failed in {spec.out}; a rerun of the same "
             "command tries them again)") if len(failed) else None
    return table, lines, error

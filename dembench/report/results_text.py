"""results/RESULTS.md rendered from its template, results/RESULTS.in.md, and the result CSVs beside it: no
number of the text is typed. `python -m dembench.report.results_text` (make results) writes it;
`--check` exits 1 naming the first line that differs (the test suite runs it on the committed results).

Template syntax: `{{ expr }}` or `{{ expr | spec }}` anywhere in the text, expr a Python expression over
the names of `namespace()` (the CSVs' accessors below; it may run over several lines), spec a format spec
applied to its value (a pair (lo, hi) is written "lo–hi" with the spec applied to each). `{{{{` writes a
literal `{{`.
"""
from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from .. import paper, paper_code
from ..io.atomic import atomic_write_text
from ..paths import REFERENCE, reference_studies
from . import words
from .accuracy_text import Impact, RadiusEnergy, RadiusLife, Representation, ResolverAccuracy, Resting, TimeStep, advice
from .csv_text import Csv
from .drift import Drift
from .findings import findings_table
from .formats import EN_DASH, pct, sci, sci_span, sig, signed, span
from .gate_text import Gate, Reliability, StepBeforeAfter
from .model_text import Model, ModelLoo, ModelValidation, model_jitter
from .peers_text import PeerBlocky, PeerEllipsoid, PeerLiggghts, SearchBench
from .scaling_text import Scaling, pooled
from .serial_text import Profile, ResolverCost, Serial, derived_paper_ratio, paper_code_table, paper_ms, paper_nsf, paper_ratio, paper_value, protocol_table, search_crossover


TEMPLATE, OUTPUT = "RESULTS.in.md", "RESULTS.md"
PLACEHOLDER = re.compile(r"\{\{(.+?)\}\}", re.S)
FORMAT_SPEC = re.compile(r"^\s*(?:.?[<>=^])?[+\- ]?#?0?\d*[,_]?(?:\.\d+)?[bcdeEfFgGnosxX%]?\s*$")
LITERAL = "\x00"                          # stands for an escaped "{{" while the placeholders are filled


class TemplateError(ValueError):
    """A placeholder that does not evaluate: its line in the template and why."""


def measured_csvs(results: Path) -> list[Path]:
    """The CSVs of measured rows under `results`: the committed studies (paths.REFERENCE_STUDIES; a CSV of
    one's own beside them is not read) but the emulation's (emulated_*.csv), read only by its accessors."""
    return [p for p in reference_studies(results) if not p.name.startswith("emulated_")]


def finding(ns: dict, fid: str) -> str:
    """Finding `fid`'s verdict by its interval, as the findings table at the top gives it (cached: drawn once)."""
    from .findings import verdicts

    if "_findings" not in ns:
        ns["_findings"] = findings_table(ns["serial"], ns["emulated_scale"], ns["parallel_weak_replicated"])
    return verdicts(ns["_findings"], fid)


def machines(results: Path) -> str:
    """The machines the CSVs under `results` were measured on, each with the CSVs it measured, in words."""
    seen: dict[str, list[str]] = {}
    for path in measured_csvs(results):
        rows = pd.read_csv(path)
        if not {"host", "cpu"} <= set(rows.columns):
            continue
        for m in sorted(set(rows["host"].astype(str) + " / " + rows["cpu"].astype(str))):
            seen.setdefault(m, []).append(path.name)
    return "; ".join(f"`{m}` ({', '.join(f'`{f}`' for f in files)})" for m, files in seen.items())


def namespace(results: Path) -> dict:
    """The names a template's expressions may use."""
    ns = {"np": np, "min": min, "max": max, "abs": abs, "all": all, "any": any, "format": format, "round": round, "len": len, "sorted": sorted, "sum": sum, "int": int, "float": float, "dict": dict,
          "span": span, "sig": sig, "sci": sci, "sci_span": sci_span, "pct": pct, "signed": signed, "paper_value": paper_value, "paper_ms": paper_ms,
          "paper_nsf": paper_nsf, "paper_ratio": paper_ratio, "derived_paper_ratio": derived_paper_ratio,
          "paper": paper, "paper_code": paper_code, "search_crossover": search_crossover,
          "serial": Serial(results / "paper_serial.csv"), "verlet_sweep": Serial(results / "verlet_sweep.csv"),
          "paper_protocol": Serial(results / "paper_protocol.csv"), "protocol_table": protocol_table,
          "paper_code_beds": Serial(results / "paper_code_beds.csv"), "paper_code_table": paper_code_table,
          "gate": Gate(results / "baseline" / "ratios.toml"),
          "verlet_profile": Profile(results / "peer_liggghts_verlet_profile.txt"),
          "jitter": lambda: model_jitter(results), "advice": lambda *a: advice(results, *a),
          "machines": lambda: machines(results), "words": words, "findings_table": findings_table,
          "finding": lambda fid: finding(ns, fid)}
    kinds = {"resolver_cost": ResolverCost, "resolver_cost_octant_pairs": ResolverCost, "hertz_radius_life": RadiusLife,
             "hertz_radius_energy": RadiusEnergy, "peer_liggghts": PeerLiggghts, "search_bench": SearchBench,
             "model_validation": ModelValidation, "model_loo": ModelLoo, "model": Model, "reliability": Reliability,
             "reliability_before": Reliability, "representation": Representation,
             "resolver_accuracy": ResolverAccuracy, "impact": Impact, "timestep": TimeStep, "resting": Resting,
             "peer_ellipsoid": PeerEllipsoid, "memory": Csv, "step_before_after": StepBeforeAfter,
             "resolver_accuracy_superquadric": ResolverAccuracy, "resolver_cost_superquadric": ResolverCost,
             "peer_blocky": PeerBlocky}
    for name, kind in kinds.items():
        ns[name] = kind(results / f"{name}.csv")
    ns["parallel_strong"] = Scaling(results / "parallel_strong.csv", "strong")
    ns["parallel_weak"] = Scaling(results / "parallel_weak.csv", "weak")
    ns["parallel_weak_replicated"] = Scaling(results / "parallel_weak_replicated.csv", "weak")
    ns["parallel_strong_seeds"] = Scaling(results / "parallel_strong_seeds.csv", "strong")
    ns["parallel_strong_20000_seeds"] = Scaling(results / "parallel_strong_20000_seeds.csv", "strong")
    ns["pooled"] = pooled
    from .emulated_text import LEVEL, CacheStudy, EmulateCheck, EmulatedScale

    ns["level"] = LEVEL
    ns["emulate_check"] = EmulateCheck(results / "emulate_check.csv")
    ns["drift"] = Drift(results / "drift.csv")
    ns["cache_study"] = CacheStudy(results / "cache_study.csv", results / "paper_serial.csv",
                                   results / "parallel_strong.csv", results / "emulated_scale.csv")
    for path in reference_studies(results):
        if path.name.startswith("emulated_"):
            ns[path.stem] = EmulatedScale(path)
    for path in measured_csvs(results):
        ns.setdefault(path.stem, Csv(path))
    return ns


def _format(value, spec: str | None) -> str:
    if isinstance(value, tuple) and len(value) == 2:
        lo, hi = (_format(v, spec) for v in value)
        return lo if lo == hi else f"{lo}{EN_DASH}{hi}"
    if spec is None:
        return str(value)
    return format(value, spec.strip())


def render(template: str, results: Path, name: str = TEMPLATE) -> str:
    """The template with every placeholder replaced by its value over the CSVs in `results`."""
    ns = {"__builtins__": {}, **namespace(results)}     # globals: a generator's scope sees them

    def fill(m: re.Match) -> str:
        body = m.group(1)
        head, bar, tail = body.rpartition("|")
        expr, spec = (head, tail) if bar and FORMAT_SPEC.match(tail) else (body, None)
        expr = " ".join(line.strip() for line in expr.strip().splitlines())     # a placeholder over lines
        try:
            value = eval(expr, ns)                                # noqa: S307  (our own template)
            return _format(value, spec)
        except Exception as exc:                                  # noqa: BLE001  (said with its line)
            line = template.count("\n", 0, m.start()) + 1
            raise TemplateError(f"{name} line {line}: {{{{{body}}}}}: {type(exc).__name__}: {exc}") from None

    return PLACEHOLDER.sub(fill, template.replace("{{{{", LITERAL)).replace(LITERAL, "{{")


def first_difference(a: str, b: str) -> str | None:
    """'line N: <a's> != <b's>' for the first line where texts a and b differ, None when equal."""
    la, lb = a.splitlines(), b.splitlines()
    for k in range(max(len(la), len(lb))):
        x = la[k] if k < len(la) else "<end>"
        y = lb[k] if k < len(lb) else "<end>"
        if x != y:
            return f"line {k + 1}: {x!r} != {y!r}"
    return None


def main(argv=None) -> int:
    """Writes RESULTS.md from the template and the CSVs under --results, or with --check compares; 0, 1 when
    --check finds a difference, 2 when the template does not render."""
    ap = argparse.ArgumentParser(prog="python -m dembench.report.results_text", description=__doc__.split("\n")[0])
    ap.add_argument("--results", type=Path, default=REFERENCE, help="the results folder (default: the committed "
                    "reference, CHECKOUT/results)")
    ap.add_argument("--check", action="store_true", help="compare with the RESULTS.md there instead of writing it")
    args = ap.parse_args(argv)
    results = args.results
    template = results / TEMPLATE
    try:
        text = render(template.read_text(), results)
    except (TemplateError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    out = results / OUTPUT
    if args.check:
        diff = first_difference(out.read_text() if out.exists() else "", text)
        if diff:
            print(f"{out} is not what {template} and the CSVs give ({diff}): run `make results`", file=sys.stderr)
            return 1
        print(f"{out} is what {template} and the CSVs give")
        return 0
    atomic_write_text(out, text)
    print(f"wrote {out} from {template} and {len(measured_csvs(results))} CSVs of measurements")
    return 0


if __name__ == "__main__":
    sys.exit(main())

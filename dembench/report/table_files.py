"""`dembench table`: a table's markdown written to its file, from the CSVs the command names or the study
that defines it (paths.TABLE_STUDY). Where a file is read from: a path as given, else the results folder
(--results), else the committed reference. Refused inputs raise InputError (ResultsError) in one line.

    text, path, read_from = write_table(1, sources=["runs/adhoc.csv"])       # runs/adhoc-table1.md
"""
from __future__ import annotations

from pathlib import Path

import pandas as pd

from .. import paths
from ..io.atomic import atomic_write_text
from ..io.outputs import guard, require_writable
from ..io.store import read_rows, read_sweep_rows
from ..paper import PAPER_RESOLVER
from ..validate import InputError
from .tables import emulated_table6, model_table6, table

PAPER_N = 1_000_000          # the bodies of the paper's Table 6 (its default scale for --model, --emulated)


class _Reader:
    """Where the files a table reads are: a path as given, else in `results_dir`, else the reference's."""

    def __init__(self, results_dir=None):
        self.given = results_dir
        self.results = paths.results_dir(results_dir)

    def __call__(self, name) -> Path:
        if Path(name).is_file():
            return Path(name)
        if self.given:
            return self.results / name
        return paths.reference_csv(name) or self.results / name


def _written(path: Path, text: str, sources=None) -> tuple[str, Path, list | None]:
    atomic_write_text(path, text + "\n")
    return text, path, None if sources is None else [str(s) for s in sources]


def write_table(number: int, sources=(), results_dir=None, out_dir=None, model_csv=None, model_n: int = PAPER_N,
                emulated_csv=None, shape: str = "ellipsoid") -> tuple[str, Path, list | None]:
    """(markdown, the file it was written to, the sweep CSVs read or None) of Table `number` (1-7): from `sources` (sweep CSVs: written
    beside the first as <stem>-tableN.md, or into out_dir), else from the study that defines it (into
    <results>/tables); with `model_csv` (model.csv of `dembench model`) or `emulated_csv` (an emulated_*.csv
    of `dembench emulate`), Table 6 at `model_n` bodies of `shape` from the model or the emulation."""
    read = _Reader(results_dir)
    tables = Path(out_dir or paths.tables_dir(read.results))
    if (emulated_csv is not None or model_csv is not None) and number != 6:
        raise InputError(f"{'--emulated' if emulated_csv is not None else '--model'}: only Table 6 (got {number})")
    if emulated_csv is not None:
        source = read(emulated_csv)
        if not source.exists() or not source.name.startswith("emulated_"):
            raise InputError(f"--emulated {emulated_csv}: no emulated_*.csv there (make emulate writes "
                             "results/emulated_scale.csv)")
        model = read_rows(read("model.csv"))
        text = _refused_as_input(emulated_table6, read_rows(source), model if len(model) else None, shape,
                                 PAPER_RESOLVER.get(shape, "yan2010"), model_n)
        suffix = "" if (model_n, shape) == (PAPER_N, "ellipsoid") else f"_{shape}_{model_n}"
        return _written(tables / f"table6_emulated{suffix}.md", text)
    if model_csv is not None:
        text = _refused_as_input(model_table6, read_rows(read(model_csv)), n=model_n)
        return _written(tables / ("table6_model.md" if model_n == PAPER_N else f"table6_model_{model_n}.md"), text)
    if sources:
        first = Path(sources[0])
        path = Path(out_dir) / f"table{number}.md" if out_dir else first.with_name(f"{first.stem}-table{number}.md")
        beside_path = None
    else:
        study = read(f"{paths.TABLE_STUDY[number]}.csv")
        if not study.exists():
            raise InputError(f"{study}: no such file (the study that defines Table {number}); give --from a sweep CSV")
        sources, path = (study,), tables / f"table{number}.md"
        beside_path = read("paper_code_beds.csv") if number <= 5 else None
    guard({"--out": path}, {"--from": list(sources)})
    require_writable(path, "--out")
    rows = pd.concat([read_sweep_rows(s) for s in sources], ignore_index=True)
    beside = read_sweep_rows(beside_path) if beside_path is not None and beside_path.exists() else None
    return _written(path, _refused_as_input(table, number, rows, beside), sources)


def _refused_as_input(build, *args, **kwargs) -> str:
    """build(...)'s text; a table its rows cannot give (ValueError, KeyError) refused in one line."""
    try:
        return build(*args, **kwargs)
    except (ValueError, KeyError) as exc:
        if isinstance(exc, InputError):
            raise
        raise InputError(" ".join(str(exc).split())) from None

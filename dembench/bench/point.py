"""One sweep point in a process of its own: `python -m dembench.bench.point '<json>'` (the runner's call).

The JSON holds the spec, the point and the repeat indices to measure. Prints `ROW <json row>` on stdout
per repeat as it finishes and logs on stderr; on failure prints `FAIL: <reason>` on stderr and exits 1.
Under mpiexec a failure on any rank aborts the whole job (no rank is left waiting in a collective), and
every rank exits when the sweep that started it is gone (runner.PARENT_ENV).
"""
from __future__ import annotations

import json
import os
import sys
import threading
import time


def _watch_parent(pid: int, every: float = 0.5):
    """Exit this process (at once, from a daemon thread) when process `pid` no longer exists."""
    def watch():
        while True:
            time.sleep(every)
            try:
                os.kill(pid, 0)
            except ProcessLookupError:
                os._exit(137)
            except PermissionError:
                pass

    threading.Thread(target=watch, daemon=True).start()


def main(argv: list[str]) -> int:
    """Runs the point of argv[0]'s JSON (spec, point, repeats; kind "emulate": an emulated one), printing
    `ROW <json row>` per row; 0, 130 when interrupted, 1 after `FAIL: <reason>` (under MPI the job aborted)."""
    from ..parallel import world
    from .runner import PARENT_ENV, point_rows
    from .spec import Point, Spec

    if os.environ.get(PARENT_ENV):
        _watch_parent(int(os.environ[PARENT_ENV]))
    payload = json.loads(argv[0])
    spec_fields = {k: (tuple(v) if isinstance(v, list) else v) for k, v in payload["spec"].items()}
    comm = world()

    def log(line):
        print(line, file=sys.stderr, flush=True)

    if payload.get("kind") == "emulate":           # one emulated P-rank point (bench/emulate.py)
        from .emulate import EmulatedPoint, EmulateSpec, point_rows as emulated_rows

        p = payload["point"]
        point = EmulatedPoint(**dict(p, tiles=tuple(p["tiles"]), grid=tuple(p["grid"]) if isinstance(p["grid"], list)
                                     else p["grid"]))
        skip = {int(k): v for k, v in payload.get("skip", {}).items()}
        rows = emulated_rows(EmulateSpec(**spec_fields), point, payload["repeats"], skip, log)
    else:
        rows = point_rows(Spec(**spec_fields), Point(**payload["point"]), payload["repeats"], log=log)
    try:
        for row in rows:
            print("ROW " + json.dumps(row), flush=True)
    except KeyboardInterrupt:
        return 130
    except Exception as exc:        # noqa: BLE001 - any failure of the point is recorded, not raised
        where = f"rank {comm.Get_rank()}: " if comm is not None else ""
        print(f"FAIL: {where}{type(exc).__name__}: {' '.join(str(exc).split())}", file=sys.stderr, flush=True)
        if comm is not None:
            sys.stdout.flush()
            comm.Abort(1)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

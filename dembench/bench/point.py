"""One sweep point in a process of its own: `python -m dembench.bench.point '<json>'` (the runner's call).

The JSON holds the spec, the point and the repeat indices to measure. Prints `ROW <json row>` on stdout
per repeat as it finishes and logs on stderr; on failure prints `FAIL: <reason>` on stderr and exits 1.
"""
from __future__ import annotations

import json
import sys


def main(argv: list[str]) -> int:
    from .runner import point_rows
    from .spec import Point, Spec

    payload = json.loads(argv[0])
    spec_fields = {k: (tuple(v) if isinstance(v, list) else v) for k, v in payload["spec"].items()}
    spec, point = Spec(**spec_fields), Point(**payload["point"])
    try:
        for row in point_rows(spec, point, payload["repeats"], log=lambda m: print(m, file=sys.stderr)):
            print("ROW " + json.dumps(row), flush=True)
    except KeyboardInterrupt:
        return 130
    except Exception as exc:        # noqa: BLE001 - any failure of the point is recorded, not raised
        print(f"FAIL: {type(exc).__name__}: {' '.join(str(exc).split())}", file=sys.stderr, flush=True)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

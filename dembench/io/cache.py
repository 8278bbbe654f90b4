"""Where dembench keeps what it can recompute (settled beds, search calibrations): $DEMBENCH_CACHE, or
~/.cache/dembench when that is unset or empty."""
from __future__ import annotations

import os
from pathlib import Path


def cache_root() -> Path:
    """The cache folder: $DEMBENCH_CACHE, or ~/.cache/dembench when that is unset or empty."""
    return Path(os.environ.get("DEMBENCH_CACHE") or Path.home() / ".cache" / "dembench")

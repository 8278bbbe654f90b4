"""Where and with what a measurement was made: host, CPU, dembench version and git commit."""
from __future__ import annotations

import datetime as _dt
import functools
import os
import platform
import socket
import subprocess
from pathlib import Path

from .. import __version__


@functools.lru_cache(maxsize=1)
def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


@functools.lru_cache(maxsize=1)
def git_commit() -> str:
    """Short commit of the dembench source tree (with '+' when it has uncommitted changes), or 'unknown'."""
    root = Path(__file__).resolve().parents[2]
    try:
        head = subprocess.run(["git", "-C", str(root), "rev-parse", "--short", "HEAD"], capture_output=True,
                              text=True, timeout=5)
        if head.returncode != 0:
            return "unknown"
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no",
                                "--", "dembench"], capture_output=True, text=True, timeout=5)
        return head.stdout.strip() + ("+" if dirty.stdout.strip() else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def metadata() -> dict:
    """Columns every result row carries: version, git, host, cpu, timestamp (UTC, ISO 8601)."""
    return {"version": __version__, "git": git_commit(), "host": socket.gethostname(), "cpu": cpu_model(),
            "timestamp": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")}


def machine() -> dict:
    """More of the machine a sweep point ran on: cores, 1-minute load average now, library versions."""
    import numba
    import numpy

    return {"cores": os.cpu_count(), "load_avg": round(os.getloadavg()[0], 2),
            "python": platform.python_version(), "numpy": numpy.__version__, "numba": numba.__version__}

"""Where and with what a measurement was made: host, CPU (model, caches, memory bandwidth), dembench version
and git commit."""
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
    """The CPU's model name (/proc/cpuinfo's `model name`, else the platform's processor or machine), read
    once."""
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


@functools.lru_cache(maxsize=1)
def cpu_caches() -> str:
    """The data caches of CPU 0 as the kernel reports them, e.g. "L1d 32K, L2 1024K, L3 36608K (shared by
    0-1)"; "unknown" where /sys does not say."""
    out = []
    for index in sorted(Path("/sys/devices/system/cpu/cpu0/cache").glob("index*")):
        try:
            level, kind, size = ((index / f).read_text().strip() for f in ("level", "type", "size"))
            shared = (index / "shared_cpu_list").read_text().strip()
        except OSError:
            continue
        if kind == "Instruction":
            continue
        out.append(f"L{level}{'d' if kind == 'Data' else ''} {size}" + (f" (shared by {shared})" if int(level) >= 3 else ""))
    return ", ".join(out) or "unknown"


def _boot_id() -> str:
    try:
        return Path("/proc/sys/kernel/random/boot_id").read_text().strip()
    except OSError:
        return socket.gethostname()


@functools.lru_cache(maxsize=1)
def memory_bandwidth() -> float:
    """Main-memory bandwidth in GB/s, STREAM copy counted as STREAM does (16 bytes per element), best of 5
    copies of arrays of 4x the last-level cache (at least 64 MB). Measured once per boot of a machine and
    kept in the cache folder (machine.json), since a result row's machine is the machine it booted."""
    import json
    import time

    import numpy as np

    from .cache import cache_root

    path, key = cache_root() / "machine.json", _boot_id()
    try:
        known = json.loads(path.read_text())
    except (OSError, ValueError):
        known = {}
    if key in known:
        return float(known[key]["mem_bw_gbs"])
    llc = 0
    for part in cpu_caches().split(", "):
        if part.startswith("L") and "K" in part:
            llc = max(llc, int(part.split()[1].rstrip("K")) * 1024)
    n = max(4 * llc, 64 << 20) // 8
    a, b = np.ones(n), np.empty(n)
    best = float("inf")
    for _ in range(5):
        t = time.perf_counter()
        np.copyto(b, a)
        best = min(best, time.perf_counter() - t)
    gbs = round(16.0 * n / best / 1e9, 2)
    known[key] = {"mem_bw_gbs": gbs, "host": socket.gethostname(), "cpu": cpu_model(),
                  "load_avg": round(os.getloadavg()[0], 2)}
    try:
        from .atomic import atomic_write_text

        path.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_text(path, json.dumps(known, indent=1))
    except OSError:
        pass
    return gbs


def machine_id(cpu: str | None = None, cores: int | None = None, host: str | None = None) -> str:
    """CPU model, cores and host name as one file name: two machines named alike but unlike inside differ."""
    import re

    cpu = cpu or cpu_model()
    cores = cores or (len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count())
    slug = re.sub(r"[^a-z0-9]+", "-", f"{cpu}-{cores}c-{host or socket.gethostname()}".lower()).strip("-")
    return slug[:120]


def sitting() -> str:
    """The sitting a row is measured in: one invocation of a study command on one machine, as
    'START/MACHINE/BOOT' (its start, UTC to the second; machine_id; the first 8 characters of the boot id).
    Made once per invocation and handed to the processes it starts in $DEMBENCH_SITTING."""
    here = os.environ.get("DEMBENCH_SITTING")
    if not here:
        start = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
        here = f"{start}/{machine_id()}/{_boot_id()[:8]}"
        os.environ["DEMBENCH_SITTING"] = here
    return here


def metadata() -> dict:
    """Columns every result row carries: version, git, host, cpu, timestamp (UTC, ISO 8601), the sitting
    (one invocation of a study command on one machine), and the machine's caches and measured memory
    bandwidth (GB/s)."""
    return {"version": __version__, "git": git_commit(), "host": socket.gethostname(), "cpu": cpu_model(),
            "timestamp": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"), "sitting": sitting(),
            "cpu_caches": cpu_caches(), "mem_bw_gbs": memory_bandwidth()}


def machine() -> dict:
    """More of the machine a sweep point ran on: cores, 1-minute load average now, library versions."""
    import numba
    import numpy

    return {"cores": os.cpu_count(), "load_avg": round(os.getloadavg()[0], 2),
            "python": platform.python_version(), "numpy": numpy.__version__, "numba": numba.__version__}

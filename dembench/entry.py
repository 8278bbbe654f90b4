"""The `dembench` console script: the environment checked and the signals set before the package's heavy
imports (numba reads NUMBA_NUM_THREADS when it is imported; a low address-space limit fails there), then
the command line (cli.py). Every failure here is one line on stderr."""
from __future__ import annotations

import os
import signal
import sys


def _say(msg: str, code: int):
    print(f"dembench: {msg}", file=sys.stderr)
    sys.exit(code)


def _terminated(signum, frame):
    """SIGTERM ends the command as SIGINT does: the exception unwinds, so atomic writes remove their
    temporary files and locks are released."""
    raise SystemExit(f"dembench: terminated by {signal.Signals(signum).name}; no partial file left")


def check_environment(env=os.environ):
    """One line (InputError's words) on the first variable that cannot work, else None."""
    threads = env.get("NUMBA_NUM_THREADS")
    if threads is not None and not (threads.strip().isdigit() and 1 <= int(threads) <= 4096):
        return f"NUMBA_NUM_THREADS = {threads!r}: must be an integer in [1, 4096] (or unset)"
    cache = env.get("DEMBENCH_CACHE")
    if cache and os.path.exists(cache) and not os.path.isdir(cache):
        return f"DEMBENCH_CACHE = {cache!r}: is a file, not a folder (it holds cached beds)"
    return None


def main():
    why = check_environment()
    if why:
        _say(why, 2)
    signal.signal(signal.SIGTERM, _terminated)
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)     # past a file-size limit a write fails (EFBIG): one line
    try:
        from .cli import main as command_line
    except MemoryError:
        _say("out of memory while loading (the address-space or memory limit is below what numpy and numba "
             "need: about 1 GiB)", 1)
    except (ImportError, OSError) as exc:
        _say(f"cannot load its libraries ({' '.join(str(exc).split())[:200]})", 1)
    command_line()


if __name__ == "__main__":
    main()

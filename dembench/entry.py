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


SUPERVISED = "DEMBENCH_SUPERVISED"


def _mpi_rank() -> str | None:
    """This process's rank when an MPI process manager (MPICH's hydra: PMI_RANK / PMI_SIZE) started it among
    several, else None."""
    size = os.environ.get("PMI_SIZE") or os.environ.get("OMPI_COMM_WORLD_SIZE")
    rank = os.environ.get("PMI_RANK") or os.environ.get("OMPI_COMM_WORLD_RANK")
    return rank if size and size.isdigit() and int(size) > 1 and rank is not None else None


def supervise(rank: str) -> int:
    """Under mpiexec, before MPI is initialised: fork; the child runs the command (the rank's work, the same
    MPI process to the process manager: it inherits the PMI connection) and this process waits for it, so
    that a rank killed by a signal (kill -9, the out-of-memory killer) is reported in one line naming the
    rank and the signal, where mpiexec alone ends the job in silence. The child dies with its supervisor
    (PR_SET_PDEATHSIG), and SIGINT / SIGTERM / SIGHUP reach it. Returns the exit status to pass on (1 for a
    child killed by a signal), or -1 in the child."""
    child = os.fork()
    if child == 0:
        os.environ[SUPERVISED] = "1"
        try:
            import ctypes

            ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)       # PR_SET_PDEATHSIG
        except (OSError, AttributeError):
            pass
        if os.getppid() == 1:                  # the supervisor died before the death signal was set
            os._exit(1)
        return -1
    for s in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(s, lambda signum, frame: os.kill(child, signum))
    while True:
        try:
            _, status = os.waitpid(child, 0)
            break
        except InterruptedError:
            continue
    if os.WIFSIGNALED(status):
        sig = os.WTERMSIG(status)
        name = signal.Signals(sig).name if sig in signal.Signals._value2member_map_ else str(sig)
        print(f"dembench: rank {rank} (pid {child}) was killed by {name}; mpiexec ends the job", file=sys.stderr,
              flush=True)
        return 1            # a failure, said: not 128 + sig, which would say this process was killed
    return os.WEXITSTATUS(status)


def main():
    """The `dembench` command: checks the environment, supervises an MPI rank's worker, then runs cli.main
    (libraries that will not load, or too little memory, said in one line)."""
    why = check_environment()
    if why:
        _say(why, 2)
    rank = _mpi_rank()
    if rank is not None and not os.environ.get(SUPERVISED):
        code = supervise(rank)
        if code >= 0:
            sys.exit(code)
    signal.signal(signal.SIGTERM, _terminated)
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)     # past a file-size limit a write fails (EFBIG): one line
    short = ("out of memory while loading (the address-space or memory limit is below what numpy and numba "
             "need: about 1 GiB)")
    try:
        from .cli import main as command_line
    except MemoryError:
        _say(short, 1)
    except (ImportError, OSError) as exc:
        if _address_space_below(2 ** 30):      # a shared library that cannot be mapped fails as "not found"
            _say(short, 1)
        _say(f"cannot load its libraries ({' '.join(str(exc).split())[:200]})", 1)
    command_line()


def _address_space_below(size: int) -> bool:
    """Whether this process's address-space limit (RLIMIT_AS) is set below `size` bytes."""
    import resource

    soft, _ = resource.getrlimit(resource.RLIMIT_AS)
    return soft != resource.RLIM_INFINITY and soft < size


if __name__ == "__main__":
    main()

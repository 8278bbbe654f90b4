"""How the command line tells a failure: one line on stderr and an exit status (2 a refused input, 1 a
failure of the work or the machine, 3 an unstable run, 130 an interrupt). Under MPI, a failure raised on
every rank alike is said once by rank 0; one rank's own failure is said by that rank, which then aborts
the job so that no rank is left waiting."""
from __future__ import annotations

import errno
import resource
import sys
from contextlib import contextmanager

import click

from .validate import InputError


def fail(msg: str, code: int):
    """Say `msg` as one line on stderr and exit with `code`."""
    click.echo(f"dembench: {msg}", err=True)
    sys.exit(code)


def one_line(exc: BaseException) -> str:
    """An exception's message in one line (an OSError as os_error_line says it)."""
    return os_error_line(exc) if isinstance(exc, OSError) else " ".join(str(exc).split())


def abort(comm, exc: BaseException, code: int):
    """End the run on `exc`. Raised on every rank alike (`collective`, or no communicator): rank 0 says it
    and every rank exits. Else the rank it happened on says it and aborts the whole job."""
    if comm is None or getattr(exc, "collective", False):
        if comm is None or comm.Get_rank() == 0:
            click.echo(f"dembench: {one_line(exc)}", err=True)
        sys.exit(code)
    click.echo(f"dembench: rank {comm.Get_rank()}: {one_line(exc)}", err=True)
    sys.stderr.flush()
    comm.Abort(code)


def os_error_line(exc: OSError) -> str:
    """An OSError (the machine refusing a write or a read) in one line: what, and where when known."""
    if exc.errno == errno.EFBIG or "file too large" in str(exc).lower():
        return "a file grew past this process's file-size limit (ulimit -f): nothing half-written was kept"
    if exc.errno == errno.ENOSPC:
        return "the disk is full: nothing half-written was kept"
    where = f": {exc.filename}" if getattr(exc, "filename", None) else ""
    text = f"{' '.join(str(exc.strerror or exc).split())[:300]}{where}"
    if "shared object" in text or "cannot allocate memory" in text.lower():
        text = f"cannot load its libraries{memory_limit_hint()} ({text[:120]})"
    return text


def memory_limit_hint() -> str:
    """', out of memory under an address-space limit of N MiB (ulimit -v; ...)' when one is set, else ''."""
    soft = resource.getrlimit(resource.RLIMIT_AS)[0]
    if soft == resource.RLIM_INFINITY:
        return ""
    return f", out of memory under an address-space limit of {soft / 2 ** 20:.0f} MiB (ulimit -v; it needs about 1 GiB)"


class OneLineErrors(click.Group):
    """click's group, with every failure a command lets through told in one line on stderr: a usage error
    (a bad option or argument, exit 2, with a pointer to --help), a refused input (InputError: SceneError,
    SnapshotError, ResultsError; exit 2), the machine refusing (OSError, exit 1), memory (exit 1), an
    interrupt (exit 130)."""

    def main(self, args=None, prog_name=None, **extra):
        """click's main, not standalone: the command's failure said in one line, then exit."""
        try:
            code = super().main(args, prog_name, standalone_mode=False, **extra)
        except click.ClickException as exc:
            ctx = getattr(exc, "ctx", None)
            where = ctx.command_path if ctx is not None else "dembench"
            hint = f" (see {where} --help)" if isinstance(exc, click.UsageError) else ""
            click.echo(f"{where}: {' '.join(exc.format_message().split())}{hint}", err=True)
            sys.exit(exc.exit_code)
        except (click.exceptions.Abort, KeyboardInterrupt):
            fail("interrupted", 130)
        except InputError as exc:
            fail(one_line(exc), 2)
        except OSError as exc:
            fail(os_error_line(exc), 1)
        except MemoryError:
            fail(f"out of memory{memory_limit_hint() or ' (free memory is below what this needs)'}", 1)
        sys.exit(code if isinstance(code, int) else 0)


@contextmanager
def inputs_on_every_rank(comm):
    """Inputs every rank reads alike (a scene, a snapshot): one refused (InputError) fails them all alike,
    said once, by rank 0, exit 2."""
    try:
        yield
    except InputError as exc:
        if comm is None or comm.Get_rank() == 0:
            fail(one_line(exc), 2)
        sys.exit(2)


@contextmanager
def work_on_every_rank(comm):
    """Work every rank does: a failure on one rank ends the job (abort), exit 2 for a refused input, the
    exception's `exit_code` where it has one (3: an unstable run), else 1."""
    try:
        yield
    except Exception as exc:              # noqa: BLE001 - one rank's failure must end them all
        abort(comm, exc, getattr(exc, "exit_code", 2 if isinstance(exc, InputError) else 1))


@contextmanager
def refused(*errors, code: int = 2):
    """Errors of these types said in one line, exit `code` (an InputError needs none: the group says it)."""
    try:
        yield
    except errors as exc:
        fail(one_line(exc), code)


@contextmanager
def resumable(where: str):
    """An interrupt (Ctrl-C) said with where the finished work is and how to finish it, exit 130."""
    try:
        yield
    except KeyboardInterrupt:
        fail(f"interrupted; the finished rows are in {where}: rerun the same command to finish", 130)


@contextmanager
def rank_zero_drives():
    """A command one rank drives: under mpiexec rank 0 does the work (yields True) and the others sleep until
    it ends (yield False); a failure on rank 0 aborts the job, so no rank is left waiting. Serial: True."""
    from .parallel import wait_for_all, world

    comm = world()
    try:
        yield comm is None or comm.Get_rank() == 0
    except SystemExit as exc:
        if comm is not None and exc.code:
            sys.stderr.flush()
            comm.Abort(int(exc.code))
        raise
    except Exception as exc:              # noqa: BLE001 - the sleeping ranks must not be left waiting
        if comm is None:
            raise
        abort(comm, exc, 2 if isinstance(exc, InputError) else 1)
    if comm is not None:
        wait_for_all(comm)

"""Atomic file writes: a file appears at its path only whole (a temporary file beside it, synced, then
renamed over the target), keeping the mode the target had (or the umask's default for a new file), and
exclusive locks for read-modify-write updates by several processes."""
from __future__ import annotations

import fcntl
import os
import tempfile
from contextlib import contextmanager
from pathlib import Path


def _mode_for(path: Path) -> int:
    """The target's permission bits, or what a plain open() would give a new file (0666 less the umask)."""
    try:
        return path.stat().st_mode & 0o7777
    except FileNotFoundError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask


def _temp_prefix(path: Path) -> str:
    """A temporary file's name starts with the target's (cut to 64 characters: a target name of up to 255
    characters, the file system's limit, still leaves room for the random part)."""
    return f".{path.name[:64]}."


@contextmanager
def atomic_path(path, before_rename=None):
    """Yields a temporary path beside `path`; when the block ends without an exception the file written
    there is synced, given the target's mode and renamed over `path` (an interrupted write leaves the
    previous file as it was). before_rename(): called between the sync and the rename (fault injection)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=_temp_prefix(path), suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        yield tmp
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.chmod(tmp, _mode_for(path))
        if before_rename is not None:
            before_rename()
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def atomic_write_bytes(path, data: bytes):
    """Writes `data` to `path` atomically (atomic_path): the file appears whole or not at all."""
    with atomic_path(path) as tmp, open(tmp, "wb") as fh:
        fh.write(data)


def atomic_write_text(path, text: str):
    """Writes `text` to `path` atomically, UTF-8 encoded (atomic_write_bytes)."""
    atomic_write_bytes(path, text.encode())


@contextmanager
def locked(path):
    """An exclusive lock (fcntl) for updating `path`, held on a sidecar `.<name>.lock` beside it (the file
    itself is replaced by each atomic write, so a lock on its inode would not exclude the next writer).
    Blocks until the lock is free; released when the block ends or the process dies."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    lock = path.with_name(f".{path.name[:200]}.lock")
    try:        # never through a link planted where the lock goes (its target would be created or truncated)
        fd = os.open(lock, os.O_WRONLY | os.O_CREAT | os.O_APPEND | os.O_NOFOLLOW | os.O_CLOEXEC, 0o644)
    except OSError as exc:
        import errno

        if exc.errno == errno.ELOOP:
            from ..validate import InputError

            raise InputError(f"{lock}: the lock file of {path.name} is a symbolic link (refused: remove it)") from None
        raise
    with os.fdopen(fd, "a") as fh:
        fcntl.flock(fh.fileno(), fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh.fileno(), fcntl.LOCK_UN)


def probe_writable(path) -> str | None:
    """None when a file can be created beside `path` (a probe file is written there and removed; missing
    directories are created), else the reason in a few words."""
    path = Path(path)
    try:
        if path.is_dir():
            return "is a directory"
        if path.exists() and not (path.stat().st_mode & 0o222):      # read-only by its mode, root or not
            return "the file is read-only"
        for folder in [path.parent, *path.parent.parents]:
            if folder.exists():
                if not folder.is_dir():
                    return f"{folder} is a file, not a folder"
                break
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=_temp_prefix(path), suffix=".probe", dir=path.parent)
        os.close(fd)
        os.unlink(tmp)
    except OSError as exc:
        return exc.strerror or str(exc)
    return None

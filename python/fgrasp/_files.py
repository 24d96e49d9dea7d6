"""Files that survive a kill: atomic writes, cache files that report damage, directory locks."""

from __future__ import annotations

import fcntl
import os
import tempfile
import warnings
import zipfile
import zlib
from collections.abc import Callable
from pathlib import Path

import numpy as np

__all__ = [
    "CacheWarning",
    "OutputLock",
    "atomic_save_npz",
    "atomic_write_text",
    "read_npz",
    "atomic_write",
]

# What reading a truncated, emptied or overwritten .npz can raise.
_DAMAGED = (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile, zlib.error)


class CacheWarning(UserWarning):
    """A cache entry (of `fgrasp reproduce` or `fgrasp score`) was damaged and is recomputed."""


def atomic_write(path: Path, write: Callable[[str], None]) -> None:
    """``write(temporary path)``, then the temporary file replaces ``path`` at once: a reader
    sees the old file or the new one, never half of one, whenever the process is killed."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name, suffix=".tmp")
    os.close(fd)
    try:
        write(tmp)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def atomic_save_npz(path: Path, arrays: dict[str, np.ndarray]) -> None:
    def write(tmp: str) -> None:
        with open(tmp, "wb") as f:
            np.savez(f, **arrays)

    atomic_write(path, write)


def atomic_write_text(path: Path, text: str) -> None:
    atomic_write(path, lambda tmp: Path(tmp).write_text(text))


def read_npz(path: Path) -> dict[str, np.ndarray] | None:
    """The arrays of a cache file; None if there is none, and None with a `CacheWarning` if it
    is damaged (truncated, empty, not an npz): the caller then recomputes and overwrites it."""
    if not path.exists():
        return None
    try:
        with open(path, "rb") as f, np.load(f, allow_pickle=False) as z:
            return {k: z[k] for k in z.files}
    except _DAMAGED as e:
        reason = str(e).splitlines()[0] if str(e) else type(e).__name__
        warnings.warn(
            f"cache entry {path} is damaged ({reason}); recomputing it", CacheWarning, stacklevel=2
        )
        return None


class OutputLock:
    """An exclusive lock on an output directory, so that two runs into it do not both compute.

    The second run waits for the first (saying so once, through ``notify``) and then finds its
    results in the cache. The lock is an ``flock`` on ``OUT/.lock``, released when the process
    ends, however it ends.
    """

    def __init__(
        self,
        out: Path,
        notify: Callable[[str], None] | None = None,
        owner: str = "fgrasp reproduce",
    ) -> None:
        self.path = Path(out) / ".lock"
        self.notify = notify
        self.owner = owner
        self._fd: int | None = None

    def __enter__(self) -> OutputLock:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        try:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as e:
            raise ValueError(
                f"out: cannot create the lock file {self.path} ({e.strerror})"
            ) from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 64, 0).decode(errors="replace").strip() or "another process"
            if self.notify:
                self.notify(f"{self.path.parent} is in use by {holder}; waiting for it to finish")
            fcntl.flock(fd, fcntl.LOCK_EX)
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{self.owner} (pid {os.getpid()})".encode(), 0)
        self._fd = fd
        return self

    def __exit__(self, *exc) -> None:
        if self._fd is not None:
            os.close(self._fd)  # closing releases the flock
            self._fd = None

"""One process at a time in a folder that a run writes into and continues from."""

from __future__ import annotations

import contextlib
import fcntl
import os
from collections.abc import Iterator
from pathlib import Path

from cpgquad.errors import ConfigError

LOCK_FILE = ".lock"


@contextlib.contextmanager
def folder_lock(root: str | os.PathLike, holds: str) -> Iterator[None]:
    """Hold ``root``'s exclusive lock while the block runs; a second holder gets a
    :class:`ConfigError` at once, naming the folder, ``holds`` (what it holds, e.g. "one run")
    and the holder's pid.

    The lock is an ``flock`` on ``root/.lock``: the kernel releases it when the process ends,
    however it ends, so a killed process never leaves the folder locked.
    """
    root = Path(root)
    root.mkdir(parents=True, exist_ok=True)
    fd = os.open(root / LOCK_FILE, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 32, 0).decode(errors="replace").strip() or "unknown"
            raise ConfigError(
                f"folder {str(root)!r} is in use by another process (pid {holder}); it holds "
                f"{holds} at a time: wait for it to end"
            ) from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        yield
    finally:
        os.close(fd)

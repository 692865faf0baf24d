"""Write files so that a reader (or a crash, or ``kill -9``) never sees half of one."""

from __future__ import annotations

import csv
import io
import os
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import IO


def atomic_write(
    path: str | os.PathLike, content: str | bytes | Callable[[IO[bytes]], None]
) -> Path:
    """Write ``content`` to ``path`` through a temporary file in the same folder and a rename.

    ``content`` is text, bytes, or a function that writes to the (binary) file handle. The
    folder is created if needed; the file gets the usual 0644 permissions (mkstemp's are 0600).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as handle:
            if callable(content):
                content(handle)
            else:
                handle.write(content.encode() if isinstance(content, str) else content)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def write_table(path: str | os.PathLike, columns: Sequence[str], rows: Sequence[dict]) -> Path:
    """Write ``rows`` (dicts keyed by ``columns``) as a CSV file with a header, atomically."""
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(columns), lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return atomic_write(path, buffer.getvalue())

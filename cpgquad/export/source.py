"""Find the gait to export: a ``gait.json`` file, or a run folder that holds one."""

from __future__ import annotations

import os
from pathlib import Path

from cpgquad.export.errors import ExportError
from cpgquad.gaits import GaitRecord

GAIT_FILE_NAME = "gait.json"


def load_gait(source: str | os.PathLike) -> GaitRecord:
    """The :class:`GaitRecord` of ``source`` (a gait file or a run folder with ``gait.json``)."""
    path = Path(source).expanduser()
    if path.is_dir():
        path = path / GAIT_FILE_NAME
        if not path.is_file():
            raise ExportError(f"source folder {str(path.parent)!r} holds no {GAIT_FILE_NAME}")
    elif not path.is_file():
        raise ExportError(
            f"source {str(path)!r} does not exist; give a {GAIT_FILE_NAME} or a run folder"
        )
    try:
        return GaitRecord.load(path)
    except ValueError as err:
        raise ExportError(str(err)) from None

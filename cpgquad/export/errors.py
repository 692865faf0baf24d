"""The one error type of the export: a gait, calibration or sketch the board cannot take."""

from __future__ import annotations


class ExportError(ValueError):
    """Raised before any file is written; the message names the value and the limit."""

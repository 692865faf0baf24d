"""Where the analysis notebooks (``notebooks/*.ipynb``) read from and write to, wherever they run.

Jupyter runs a notebook in the notebook's folder, papermill in its ``--cwd`` (else the caller's
working directory), so a default path written relative to the notebook holds only under
Jupyter. The notebooks' path parameters default to ``None`` and are resolved here: a given path
as a shell path (relative to the working directory), a default relative to the notebook's own
folder (:func:`notebook_folder`); figures go to :func:`figure_folder`.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

SOURCE_NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"
"""The notebooks of the source checkout this package runs from (``pip install -e .``)."""


def notebook_folder(namespace: Mapping[str, Any]) -> Path:
    """The running notebook's folder, from ``namespace`` (the notebook's ``globals()``):
    papermill's ``PAPERMILL_INPUT_PATH`` (``--inject-input-path``) or VS Code's
    ``__vsc_ipynb_file__`` when set, else the source checkout's ``notebooks/``, else the
    working directory (Jupyter's is the notebook's folder)."""
    for key in ("PAPERMILL_INPUT_PATH", "__vsc_ipynb_file__"):
        if namespace.get(key):
            return Path(namespace[key]).expanduser().resolve().parent
    return SOURCE_NOTEBOOKS if SOURCE_NOTEBOOKS.is_dir() else Path.cwd()


def data_path(given: str | None, default: str, namespace: Mapping[str, Any]) -> Path:
    """A notebook's input: ``given`` (a parameter, as a shell path) or, if it is ``None`` or
    empty, ``default`` relative to :func:`notebook_folder`."""
    if given:
        return Path(given).expanduser().resolve()
    return (notebook_folder(namespace) / default).resolve()


def figure_folder(given: str | None, namespace: Mapping[str, Any]) -> Path:
    """Where a notebook saves its figures, created: ``given`` (``FIGURE_DIR``), else
    ``figures/`` beside papermill's output notebook (``PAPERMILL_OUTPUT_PATH``,
    ``--inject-output-path``), else ``figures/`` in the working directory (beside the notebook
    under Jupyter)."""
    if given:
        folder = Path(given).expanduser()
    elif namespace.get("PAPERMILL_OUTPUT_PATH"):
        folder = Path(namespace["PAPERMILL_OUTPUT_PATH"]).expanduser().parent / "figures"
    else:
        folder = Path("figures")
    folder = folder.resolve()
    folder.mkdir(parents=True, exist_ok=True)
    return folder

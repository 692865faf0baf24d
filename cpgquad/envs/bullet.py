"""PyBullet, imported without its build-time banner.

PyBullet's C module writes ``pybullet build time: <date>`` to the process's standard error
(file descriptor 2) when it is imported, so every process that imports it prints it again: each
rollout worker, each job of a multirun. The banner carries nothing a run needs (``pip show
pybullet`` gives the version), so the env imports PyBullet through :data:`pybullet`, with
descriptor 2 pointed at the null device for the import only; a plain ``import pybullet`` still
prints it.
"""

from __future__ import annotations

import importlib
import os
import sys
from types import ModuleType

STDERR_FD = 2  # where PyBullet's C code writes the banner (C's stderr, whatever sys.stderr is)


def import_quietly(name: str = "pybullet") -> ModuleType:
    """Import ``name`` with file descriptor 2 silenced while its module initialises (a module
    already imported is returned as it is). Errors are raised as usual, after the restore."""
    if name in sys.modules:
        return sys.modules[name]
    sys.stderr.flush()
    saved, null = os.dup(STDERR_FD), os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(null, STDERR_FD)
        return importlib.import_module(name)
    finally:
        os.dup2(saved, STDERR_FD)
        os.close(saved)
        os.close(null)


pybullet = import_quietly()
"""The ``pybullet`` module."""

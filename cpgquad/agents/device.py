"""Which torch device the learner runs on (``agent.device``), checked before any work starts."""

from __future__ import annotations

import re

import torch as th

from cpgquad.errors import ConfigError

_CUDA = re.compile(r"cuda(:\d+)?")


def resolve_device(name: str, key: str = "agent.device") -> th.device:
    """The device ``name`` stands for: ``auto`` (CUDA when present, else CPU), ``cpu``,
    ``cuda`` or ``cuda:<index>``.

    Asking for CUDA on a machine without it is an error, not a silent CPU run.

    :raises ConfigError: for any other name, or CUDA (or that index) absent
    """
    if name == "auto":
        return th.device("cuda" if th.cuda.is_available() else "cpu")
    if name == "cpu":
        return th.device("cpu")
    if not isinstance(name, str) or not _CUDA.fullmatch(name):
        raise ConfigError(
            f"{key} = {name!r} is not allowed; choose auto, cpu, cuda or cuda:<index>"
        )
    if not th.cuda.is_available():
        raise ConfigError(
            f"{key} = {name!r} but torch finds no CUDA device here; use {key}=auto or cpu"
        )
    device = th.device(name)
    if device.index is not None and device.index >= th.cuda.device_count():
        raise ConfigError(
            f"{key} = {name!r} but this machine has {th.cuda.device_count()} CUDA device(s)"
        )
    return device

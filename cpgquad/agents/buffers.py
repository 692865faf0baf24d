"""Save and load the filled part of an SB3 ``ReplayBuffer`` (not its whole capacity)."""

from __future__ import annotations

import os
import zipfile
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import psutil
from gymnasium import spaces
from stable_baselines3.common.buffers import ReplayBuffer

from cpgquad.atomic import atomic_write
from cpgquad.errors import ConfigError

_ARRAYS = ("observations", "next_observations", "actions", "rewards", "dones", "timeouts")


def _arrays(buffer: ReplayBuffer) -> dict[str, np.ndarray]:
    # next_observations is absent with optimize_memory_usage=True
    return {name: getattr(buffer, name) for name in _ARRAYS if hasattr(buffer, name)}


def transition_bytes(
    observation_space: spaces.Space, action_space: spaces.Space, optimize_memory_usage: bool
) -> int:
    """Bytes one transition takes in an SB3 ``ReplayBuffer`` (observations, next observations
    unless ``optimize_memory_usage``, action, and float32 reward, done and timeout)."""
    obs = int(np.prod(observation_space.shape)) * np.dtype(observation_space.dtype).itemsize
    action = int(np.prod(action_space.shape)) * np.dtype(action_space.dtype).itemsize
    return obs * (1 if optimize_memory_usage else 2) + action + 3 * 4


def check_capacity(
    capacities: Mapping[str, int],
    observation_space: spaces.Space,
    action_space: spaces.Space,
    n_envs: int = 1,
    optimize_memory_usage: bool = False,
) -> None:
    """Refuse buffer capacities whose full size exceeds this machine's memory.

    The arrays are mapped lazily, so an oversized buffer would fail only when it fills up,
    hours into a run (or at once, for sizes numpy cannot map): :class:`ConfigError` names the
    keys, the size they need and the memory there is.
    """
    per = transition_bytes(observation_space, action_space, optimize_memory_usage) * n_envs
    need = per * sum(capacities.values())
    total = psutil.virtual_memory().total
    if need > total:
        keys = " + ".join(f"{k} = {v:g}" for k, v in capacities.items())
        raise ConfigError(
            f"{keys} transitions need {need / 2**30:.1f} GiB when full ({per} bytes each); "
            f"this machine has {total / 2**30:.1f} GiB: lower them"
        )


def stored_size(buffer: ReplayBuffer) -> int:
    """Number of transitions (per env) the buffer holds."""
    return buffer.buffer_size if buffer.full else buffer.pos


def save_filled(buffer: ReplayBuffer, path: str | os.PathLike) -> Path:
    """Write the stored transitions, oldest first, to ``path`` (.npz, atomically).

    The arrays are written as they are stored (a full ring buffer with its write position), so
    saving copies nothing in memory; :func:`load_filled` puts them back in chronological order.
    """
    n = stored_size(buffer)
    arrays = {name: array[:n] for name, array in _arrays(buffer).items()}
    return atomic_write(
        path, lambda handle: np.savez(handle, pos=buffer.pos, full=buffer.full, **arrays)
    )


def load_filled(buffer: ReplayBuffer, path: str | os.PathLike) -> None:
    """Replace the content of ``buffer`` by the transitions saved at ``path``.

    The buffer may be larger than the saved one; a saved buffer with more transitions than
    ``buffer`` can hold, or arrays of other shapes, raise ``ValueError``.
    """
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"replay buffer file {str(path)!r} does not exist")
    try:
        data = np.load(path)
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as err:
        raise ConfigError(f"replay buffer file {str(path)!r} is unreadable ({err})") from None
    with data:
        targets = _arrays(buffer)
        if set(targets) - set(data.files):
            raise ConfigError(
                f"{str(path)!r} lacks arrays {sorted(set(targets) - set(data.files))}"
            )
        n = len(data["observations"])
        pos, full = int(data["pos"]), bool(data["full"])
        if n > buffer.buffer_size:
            raise ConfigError(
                f"{str(path)!r} holds {n} transitions, the buffer only {buffer.buffer_size}"
            )
        # a full ring buffer starts at its write position; lay it out oldest first
        chunks = [(pos, n), (0, pos)] if full else [(0, n)]
        for name, target in targets.items():
            source = data[name]
            if source.shape[1:] != target.shape[1:]:
                raise ConfigError(
                    f"{str(path)!r}: {name} has shape {source.shape[1:]} per "
                    f"transition, the buffer {target.shape[1:]}"
                )
            start = 0
            for lo, hi in chunks:
                target[start : start + hi - lo] = source[lo:hi]
                start += hi - lo
    buffer.pos = n % buffer.buffer_size
    buffer.full = n == buffer.buffer_size

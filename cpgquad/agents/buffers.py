"""Replay buffers persisted incrementally: an append-only log of chunks plus a small manifest.

A checkpoint must not rewrite the whole of D_pop: it grows by every transition, so whole-file
saves make checkpoint I/O grow with the square of a run's length. Instead each buffer has a
log directory of chunk files, each holding the rows added between two saves (oldest first);
a save writes one new chunk with the rows added since the last save and a manifest (JSON)
listing the chunks that together hold the buffer, with their row counts and sizes. Every file
is written atomically (temp file + rename) and chunks are never rewritten, so a save killed at
any moment (``kill -9``) leaves the previous manifest and every chunk it lists intact.

:class:`HistoryReplayBuffer` is SB3's ``ReplayBuffer`` that also counts the rows added since
its last ``reset`` (and how many resets there were): that count is what tells a save which
rows are new, including after the ring buffer wrapped around. A buffer of another class is
written whole at every save (one chunk each time).
"""

from __future__ import annotations

import json
import os
import uuid
import zipfile
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import psutil
from gymnasium import spaces
from stable_baselines3.common.buffers import ReplayBuffer

from cpgquad.atomic import atomic_write
from cpgquad.errors import ConfigError

_ARRAYS = ("observations", "next_observations", "actions", "rewards", "dones", "timeouts")
MANIFEST_FORMAT = 1


class HistoryReplayBuffer(ReplayBuffer):
    """SB3's ``ReplayBuffer`` that counts rows: ``added`` since the last reset, ``epoch`` resets.

    A row is one ``add`` call (``n_envs`` transitions), the unit of ``pos`` and ``buffer_size``.
    """

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        self.added = 0
        self.epoch = 0
        super().__init__(*args, **kwargs)

    def add(self, *args: Any, **kwargs: Any) -> None:
        super().add(*args, **kwargs)
        self.added += 1

    def reset(self) -> None:
        super().reset()
        self.added = 0
        self.epoch += 1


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
    """Number of rows the buffer holds."""
    return buffer.buffer_size if buffer.full else buffer.pos


def _history(buffer: ReplayBuffer) -> tuple[int, int | None]:
    """(rows added since the last reset, epoch); a plain ReplayBuffer has no history to trust."""
    if isinstance(buffer, HistoryReplayBuffer):
        consistent = buffer.added % buffer.buffer_size == buffer.pos and (
            buffer.added >= buffer.buffer_size
        ) == bool(buffer.full)
        if consistent:
            return buffer.added, buffer.epoch
    # unknown history: the stored rows as if just added, in an epoch of their own
    return stored_size(buffer) + (buffer.pos if buffer.full else 0), None


@dataclass
class ReplayLog:
    """The chunk log of one buffer in ``directory``, and what of the buffer it already holds."""

    directory: Path
    epoch: int | None = None
    logged: int = 0  # rows of this epoch already in chunks
    chunks: list[dict[str, Any]] = field(default_factory=list)  # first, rows, file (absolute)

    def sync(self, buffer: ReplayBuffer) -> dict[str, Any]:
        """Append the rows added since the last sync as one chunk; return the buffer's state.

        The state (capacity, position, rows added, chunk list) is what :func:`restore_buffer`
        needs; chunks whose rows were all overwritten by the ring are left out of it.
        """
        added, epoch = _history(buffer)
        if epoch is None or epoch != self.epoch or added < self.logged:
            self.epoch, self.logged, self.chunks = epoch, 0, []
        capacity = buffer.buffer_size
        oldest = max(0, added - capacity)  # the first row still in the ring
        first = max(self.logged, oldest)
        if added > first:
            slots = np.arange(first, added) % capacity
            # a history-less buffer is rewritten whole under a new name: the committed
            # manifest may still list the previous whole copy
            tag = f"e{epoch:06d}" if epoch is not None else f"whole-{uuid.uuid4().hex[:12]}"
            path = self.directory / f"{tag}-{first:010d}-{added:010d}.npz"
            arrays = {name: array[slots] for name, array in _arrays(buffer).items()}
            atomic_write(path, lambda handle: np.savez(handle, **arrays))
            self.chunks.append({"first": first, "rows": added - first, "file": path})
        self.logged = added
        self.chunks = [c for c in self.chunks if c["first"] + c["rows"] > oldest]
        return {
            "capacity": capacity,
            "n_envs": buffer.n_envs,
            "added": added,
            "epoch": epoch,
            "pos": buffer.pos,
            "full": bool(buffer.full),
            "chunks": list(self.chunks),
        }


def write_manifest(path: str | os.PathLike, states: dict[str, dict[str, Any]]) -> Path:
    """Write the manifest of several buffers' states (``{name: ReplayLog.sync(...)}``).

    Chunk files are listed relative to the manifest's folder, each with its row count and size
    in bytes: the manifest names every file a restore reads.
    """
    path = Path(path)
    buffers = {}
    for name, state in states.items():
        chunks = [
            {
                "file": os.path.relpath(c["file"], path.parent),
                "first": c["first"],
                "rows": c["rows"],
                "bytes": Path(c["file"]).stat().st_size,
            }
            for c in state["chunks"]
        ]
        buffers[name] = {**state, "chunks": chunks}
    return atomic_write(path, json.dumps({"format": MANIFEST_FORMAT, "buffers": buffers}, indent=1))


def read_manifest(path: str | os.PathLike) -> dict[str, dict[str, Any]]:
    """The buffers' states of a manifest, chunk files as absolute paths (checked to exist)."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"replay buffer manifest {str(path)!r} does not exist")
    try:
        manifest = json.loads(path.read_text())
        if manifest["format"] != MANIFEST_FORMAT:
            raise ValueError(f"format {manifest['format']!r}, expected {MANIFEST_FORMAT}")
        buffers = manifest["buffers"]
        for state in buffers.values():
            for chunk in state["chunks"]:
                chunk["file"] = (path.parent / chunk["file"]).resolve()
                if not chunk["file"].is_file():
                    raise ValueError(f"chunk {str(chunk['file'])!r} is missing")
    except (ValueError, KeyError, TypeError) as err:
        raise ConfigError(f"replay buffer manifest {str(path)!r} is unreadable: {err}") from None
    return buffers


def restore_buffer(buffer: ReplayBuffer, state: dict[str, Any], name: str = "buffer") -> None:
    """Put the rows a manifest entry lists back into ``buffer``.

    A buffer of the saved capacity gets every row back in its slot (same ``pos``/``full``, so
    sampling continues exactly); a buffer of another capacity gets the rows oldest first, and
    must be able to hold them (``ConfigError`` otherwise, as for other shapes).
    """
    added, capacity = int(state["added"]), int(state["capacity"])
    oldest = max(0, added - capacity)
    held = added - oldest
    same = capacity == buffer.buffer_size
    if not same and held > buffer.buffer_size:
        raise ConfigError(
            f"saved {name} holds {held} transitions, the buffer only {buffer.buffer_size}"
        )
    targets = _arrays(buffer)
    for chunk in state["chunks"]:
        rows = np.arange(chunk["first"], chunk["first"] + chunk["rows"])
        keep = rows >= oldest
        slots = rows[keep] % capacity if same else rows[keep] - oldest
        try:
            data = np.load(chunk["file"])
        except (OSError, ValueError, EOFError, zipfile.BadZipFile) as err:
            raise ConfigError(
                f"replay chunk {str(chunk['file'])!r} is unreadable ({err})"
            ) from None
        with data:
            if set(targets) - set(data.files):
                raise ConfigError(
                    f"{str(chunk['file'])!r} lacks arrays {sorted(set(targets) - set(data.files))}"
                )
            for array_name, target in targets.items():
                source = data[array_name]
                if source.shape[1:] != target.shape[1:] or len(source) != chunk["rows"]:
                    raise ConfigError(
                        f"{str(chunk['file'])!r}: {array_name} has shape {source.shape}, "
                        f"expected {chunk['rows']} rows of {target.shape[1:]}"
                    )
                target[slots] = source[keep]
    if same:
        buffer.pos, buffer.full = int(state["pos"]), bool(state["full"])
    else:
        buffer.pos, buffer.full = held % buffer.buffer_size, held == buffer.buffer_size
    if isinstance(buffer, HistoryReplayBuffer):
        buffer.added = added if same else held
        buffer.epoch = int(state["epoch"]) if state["epoch"] is not None else buffer.epoch


def log_after_restore(state: dict[str, Any]) -> ReplayLog | None:
    """The :class:`ReplayLog` that continues a restored ``state`` where its chunks are.

    None when there is nothing to continue (no history, or chunks spread over several
    folders): the next save then writes the buffer whole.
    """
    folders = {Path(c["file"]).parent for c in state["chunks"]}
    if state["epoch"] is None or len(folders) != 1:
        return None
    return ReplayLog(folders.pop(), state["epoch"], int(state["added"]), list(state["chunks"]))


def prune_log(directory: str | os.PathLike, keep: dict[str, dict[str, Any]]) -> None:
    """Delete the chunk files in ``directory`` (and its sub-folders) that ``keep`` does not list.

    Call it only after the manifest ``keep`` came from is committed: until then the previous
    manifest may still need them.
    """
    listed = {Path(c["file"]).resolve() for state in keep.values() for c in state["chunks"]}
    for path in Path(directory).rglob("*.npz"):
        if path.resolve() not in listed:
            path.unlink(missing_ok=True)

"""Load SB3 model zips without unpickling anything from them.

An SB3 zip stores what JSON cannot hold (spaces, the policy class, schedules, the policy
kwargs, ring buffers of episode statistics) as base64 cloudpickle inside its ``data`` entry,
and ``cloudpickle.loads`` runs whatever code such an entry names. The ``.pth`` entries are read
by SB3 with ``torch.load(weights_only=True)``, which runs none. So a zip is safe to load once
every pickled entry of ``data`` is replaced by an object rebuilt here (SB3's
``custom_objects``) from plain data: the env's spaces (or the spaces' plain-JSON attributes SB3
writes beside the pickle), the learner's config, the shapes of the saved weights. A pickled
entry nothing here can rebuild makes the zip one that needs unpickling: it is refused unless
the caller passes ``trust=True`` (``trust=true`` in the apps).
"""

from __future__ import annotations

import collections
import io
import json
import zipfile
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.sac.policies import SACPolicy

from cpgquad.agents.policies import MorphologyPolicy
from cpgquad.errors import ConfigError

SERIALIZED = ":serialized:"
TRUST_HINT = "load it only if you trust its source, with trust=true (apps) or trust=True (API)"

# the policy classes a zip may name, by the module and docstring SB3 writes beside the pickle
_POLICIES = (MorphologyPolicy, SACPolicy)


class ModelFileError(ConfigError):
    """A model zip that is missing, broken, of another learner, or needs unpickling."""


def read_zip(path: str | Path) -> tuple[dict[str, Any], dict[str, dict[str, th.Tensor]]]:
    """The ``data`` JSON (not deserialised) and the state dicts (``weights_only``) of a zip."""
    path = Path(path)
    if not path.is_file():
        raise ModelFileError(f"model file {str(path)!r} does not exist")
    try:
        with zipfile.ZipFile(path) as archive:
            names = archive.namelist()
            if "data" not in names:
                raise ModelFileError(
                    f"{str(path)!r} is not an SB3 model zip (it has no 'data' entry)"
                )
            data = json.loads(archive.read("data").decode())
            params = {
                name.removesuffix(".pth"): th.load(
                    io.BytesIO(archive.read(name)), map_location="cpu", weights_only=True
                )
                for name in names
                if name.endswith(".pth") and name != "pytorch_variables.pth"
            }
    except (zipfile.BadZipFile, EOFError, OSError, ValueError, RuntimeError) as err:
        raise ModelFileError(f"{str(path)!r} is not a readable model zip ({err})") from None
    if not isinstance(data, dict):
        raise ModelFileError(f"{str(path)!r}: its 'data' entry is not a JSON object")
    return data, params


def serialized_keys(data: Mapping[str, Any]) -> list[str]:
    """The top-level entries of ``data`` that SB3 would unpickle."""
    return sorted(k for k, v in data.items() if isinstance(v, dict) and SERIALIZED in v)


def _box(entry: Mapping[str, Any]) -> spaces.Box:
    """A Box from the plain attributes SB3 writes beside a pickled space."""
    shape = tuple(int(n) for n in entry["_shape"])
    dtype = np.dtype(str(entry["dtype"]))

    def values(text: str) -> np.ndarray:
        array = np.array(str(text).replace("[", " ").replace("]", " ").split(), dtype=np.float64)
        return array.reshape(shape).astype(dtype)

    return spaces.Box(values(entry["low"]), values(entry["high"]), shape=shape, dtype=dtype)


def _policy_class(entry: Mapping[str, Any]) -> type:
    matches = [
        cls
        for cls in _POLICIES
        if cls.__module__ == entry.get("__module__") and cls.__doc__ == entry.get("__doc__")
    ]
    if len(matches) != 1:
        raise KeyError(f"a policy class from {entry.get('__module__')!r}")
    return matches[0]


def _rebuilders(
    data: Mapping[str, Any], env_spaces: tuple[spaces.Space, spaces.Space] | None, train_freq: int
) -> dict[str, Callable[[Mapping[str, Any]], Any]]:
    """How to rebuild each entry SB3 pickles, from plain data."""
    observation, action = env_spaces or (None, None)

    def statistics(_: Mapping[str, Any]) -> collections.deque:
        # episode statistics (logging only) start afresh
        return collections.deque(maxlen=int(data.get("_stats_window_size", 100)))

    return {
        "policy_class": _policy_class,
        "observation_space": lambda e: observation if observation is not None else _box(e),
        "action_space": lambda e: action if action is not None else _box(e),
        "lr_schedule": lambda e: None,  # recomputed from the plain learning_rate on set-up
        "replay_buffer_class": lambda e: ReplayBuffer,
        "train_freq": lambda e: train_freq,
        # the env is reset before the next collection (SB3 does so for a new env anyway)
        "_last_obs": lambda e: None,
        "_last_original_obs": lambda e: None,
        "_last_episode_starts": lambda e: None,
        "ep_info_buffer": statistics,
        "ep_success_buffer": statistics,
    }


def custom_objects(
    path: str | Path,
    data: Mapping[str, Any],
    env_spaces: tuple[spaces.Space, spaces.Space] | None = None,
    train_freq: int = 1,
) -> dict[str, Any]:
    """A replacement for every entry of ``data`` SB3 would unpickle.

    Raises :class:`ModelFileError` naming the trust flag if an entry cannot be rebuilt.
    """
    rebuild = _rebuilders(data, env_spaces, train_freq)
    objects, unknown = {}, []
    for key in serialized_keys(data):
        try:
            objects[key] = rebuild[key](data[key])
        except (KeyError, ValueError, TypeError):
            unknown.append(key)
    if unknown:
        raise ModelFileError(
            f"{str(path)!r} holds pickled entries {unknown} that loading would have to "
            f"unpickle (which can run code from the file); {TRUST_HINT}"
        )
    return objects


def load_options(
    path: str | Path,
    env: Any = None,
    trust: bool = False,
    train_freq: int = 1,
    required: tuple[str, ...] = ("policy",),
) -> dict[str, Any] | None:
    """Check the zip at ``path`` and return the ``custom_objects`` that make SB3 load it safely.

    ``required`` are the state dicts the learner needs (``pop_policy`` for DualSAC). The spaces
    come from ``env`` when given (else from their plain copies in the zip), ``train_freq`` from
    the learner's config. A missing file, a broken zip, missing weights, or (without
    ``trust``) a pickled entry nothing can rebuild raise :class:`ModelFileError` naming the
    file. With ``trust`` the zip is only checked and SB3 unpickles what it holds (None).
    """
    data, params = read_zip(path)
    missing = [f"{name}.pth" for name in required if name not in params]
    if missing:
        raise ModelFileError(f"{str(path)!r} is not a model of this learner: it lacks {missing}")
    if trust:
        return None
    env_spaces = (env.observation_space, env.action_space) if env is not None else None
    return custom_objects(path, data, env_spaces, train_freq)


def safe_load(
    cls: type[BaseAlgorithm],
    path: str | Path,
    env: Any = None,
    device: str | th.device = "auto",
    trust: bool = False,
    **kwargs: Any,
) -> BaseAlgorithm:
    """``cls.load(path, env, device)`` for an SB3 learner (e.g. ``SAC``), unpickling nothing
    from the zip unless ``trust`` (see :func:`load_options`)."""
    objects = load_options(path, env, trust, kwargs.get("train_freq", 1))
    return load_checked(cls, path, env=env, device=device, custom_objects=objects, **kwargs)


def load_checked(load: Any, path: str | Path, **kwargs: Any) -> BaseAlgorithm:
    """``load.load(path, **kwargs)`` (a class or a ``super()`` proxy) with SB3's complaints
    about a zip that does not fit (spaces, weight shapes) as :class:`ModelFileError`."""
    try:
        return load.load(Path(path), **kwargs)
    except (RuntimeError, ValueError, KeyError, AssertionError) as err:
        if isinstance(err, ConfigError):
            raise
        message = " ".join(str(err).split())[:300]
        raise ModelFileError(f"{str(path)!r} does not fit this learner or env: {message}") from None

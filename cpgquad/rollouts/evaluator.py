"""Fitness of many candidate bodies at once: deterministic pi_pop rollouts (eq 30).

The candidates of one ``ask`` run side by side: every RL step, the observations of all
still-running candidates go through the policy in one forward pass, and the actions go back
to the environments. Environments live in worker processes (``workers`` of them, each with
its own PyBullet clients) or, with ``workers=0``, in this process.
"""

from __future__ import annotations

import contextlib
import multiprocessing as mp
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from cpgquad.envs.factory import make_cpg_env
from cpgquad.errors import ConfigError, require_whole
from cpgquad.morphology import Morphology
from cpgquad.observation import OBS_DIM
from cpgquad.rollouts.evaluation import Evaluation

Policy = Callable[[np.ndarray], np.ndarray]
"""Maps a batch of observations (n, 46) to a batch of actions (n, 4)."""


class EnvBatch:
    """A growing set of CPG envs stepped together; the unit of work of one worker."""

    def __init__(self, env_kwargs: dict[str, Any]) -> None:
        self.env_kwargs = env_kwargs
        self.envs: list = []

    def reset(self, morphologies: Sequence[np.ndarray], seeds: Sequence[int]) -> np.ndarray:
        while len(self.envs) < len(morphologies):
            self.envs.append(make_cpg_env(**self.env_kwargs))
        self.active = len(morphologies)
        return np.stack(
            [
                env.reset(seed=int(seed), options={"morphology": xi})[0]
                for env, xi, seed in zip(self.envs, morphologies, seeds, strict=False)
            ]
        )

    def step(self, actions: np.ndarray, running: np.ndarray) -> tuple[np.ndarray, ...]:
        """Step the running envs; the others return zeros. Returns obs, reward, fell, distance,
        energy, mechanical energy, cost of transport (each one row per env of the last reset)."""
        n = self.active
        obs = np.zeros((n, OBS_DIM), dtype=np.float32)
        reward, fell, distance, energy, work, cot = (np.zeros(n) for _ in range(6))
        for i in np.flatnonzero(running):
            o, r, terminated, _, info = self.envs[i].step(actions[i])
            obs[i], reward[i], fell[i] = o, r, terminated
            distance[i], energy[i] = info["distance"], info["energy"]
            work[i], cot[i] = info["mechanical_energy"], info["cost_of_transport"]
        return obs, reward, fell, distance, energy, work, cot

    def close(self) -> None:
        for env in self.envs:
            env.close()
        self.envs = []


def _worker(connection, env_kwargs: dict[str, Any]) -> None:
    batch = EnvBatch(env_kwargs)
    try:
        while True:
            command, payload = connection.recv()
            if command == "close":
                break
            connection.send(getattr(batch, command)(*payload))
    except (EOFError, KeyboardInterrupt):
        pass
    finally:
        batch.close()
        connection.close()


def available_cores() -> int:
    """The cores this process may run on (its CPU affinity, e.g. a SLURM allocation)."""
    if hasattr(os, "sched_getaffinity"):
        return len(os.sched_getaffinity(0))
    return os.cpu_count() or 1


@dataclass
class CandidateEvaluator:
    """Evaluate morphologies with a policy over ``horizon`` RL steps of the CPG env.

    ``discount`` is gamma of eq 30 (1.0 gives the plain return). Rollouts are deterministic
    given the policy: every candidate's env is reset with ``seed``.
    """

    env_kwargs: dict[str, Any] = field(default_factory=dict)
    horizon: int = 100
    discount: float = 0.99
    workers: int = 0
    seed: int = 0

    def __post_init__(self) -> None:
        require_whole("evaluation.horizon", self.horizon)
        if not 0.0 < self.discount <= 1.0:
            raise ConfigError(f"evaluation.discount = {self.discount!r} must be in (0, 1]")
        require_whole("evaluation.workers", self.workers, 0)
        cores = available_cores()
        if self.workers > cores:
            raise ConfigError(
                f"evaluation.workers = {self.workers} exceeds the {cores} cores this process "
                f"may use; allowed: 0 (in this process) to {cores}"
            )
        self._local: EnvBatch | None = None
        self._pipes: list = []
        self._processes: list = []

    def _start(self, count: int) -> None:
        """Make sure min(workers, ``count``) workers run (never more workers than candidates)."""
        if self.workers == 0:
            self._local = self._local or EnvBatch(self.env_kwargs)
            return
        missing = min(self.workers, count) - len(self._processes)
        if missing <= 0:
            return
        context = mp.get_context("spawn")  # no fork: the parent holds torch threads and PyBullet
        if mp.get_start_method(allow_none=True) not in (None, "spawn", "fork", "forkserver"):
            # Inside joblib's loky workers (Hydra's joblib launcher) the default start method is
            # "loky"; a spawned child restores the parent's default and cannot find that one.
            mp.set_start_method("spawn", force=True)
        for _ in range(missing):
            parent, child = context.Pipe()
            process = context.Process(target=_worker, args=(child, self.env_kwargs), daemon=True)
            process.start()
            child.close()
            self._pipes.append(parent)
            self._processes.append(process)

    def _call(self, command: str, chunks: list[tuple]) -> list:
        if self._local is not None:
            return [getattr(self._local, command)(*chunks[0])]
        try:
            for pipe, payload in zip(self._pipes, chunks, strict=False):
                pipe.send((command, payload))
            return [pipe.recv() for pipe, _ in zip(self._pipes, chunks, strict=False)]
        except (EOFError, OSError) as err:
            self.close()
            raise RuntimeError(f"a candidate-evaluation worker died during {command!r}") from err

    def evaluate(
        self, policy: Policy, morphologies: Sequence[Morphology], horizon: int | None = None
    ) -> list[Evaluation]:
        """One deterministic rollout per morphology (``horizon`` RL steps unless given)."""
        if not morphologies:
            return []
        count = len(morphologies)
        self._start(count)
        parts = 1 if self._local is not None else min(self.workers, count)
        splits = np.array_split(np.arange(count), parts)
        xis = [m.to_array() for m in morphologies]
        obs = np.concatenate(
            self._call("reset", [([xis[i] for i in idx], [self.seed] * len(idx)) for idx in splits])
        )
        running = np.ones(count, dtype=bool)
        fitness, total, energy, work = (np.zeros(count) for _ in range(4))
        cot = np.full(count, np.inf)
        distance, steps = np.zeros(count), np.zeros(count, dtype=int)
        fell = np.zeros(count, dtype=bool)
        weight = 1.0
        for _ in range(horizon or self.horizon):
            actions = np.asarray(policy(obs), dtype=np.float32).reshape(count, -1)
            results = self._call("step", [(actions[idx], running[idx]) for idx in splits])
            step_obs, reward, step_fell, step_distance, step_energy, step_work, step_cot = (
                np.concatenate([r[k] for r in results]) for k in range(7)
            )
            fitness[running] += weight * reward[running]
            total[running] += reward[running]
            energy[running] += step_energy[running]
            work[running] += step_work[running]
            cot[running] = step_cot[running]
            distance[running] = step_distance[running]
            steps[running] += 1
            obs = np.where(running[:, None], step_obs, obs)
            fell |= running & step_fell.astype(bool)
            running &= ~step_fell.astype(bool)
            weight *= self.discount
            if not running.any():
                break
        return [
            Evaluation(
                float(fitness[i]),
                float(total[i]),
                float(distance[i]),
                float(energy[i]),
                int(steps[i]),
                bool(fell[i]),
                float(work[i]),
                float(cot[i]),
            )
            for i in range(count)
        ]

    def close(self) -> None:
        """Stop the workers and close every env."""
        for pipe in self._pipes:
            with contextlib.suppress(BrokenPipeError, OSError):
                pipe.send(("close", ()))
        for process in self._processes:
            process.join(timeout=10)
            if process.is_alive():
                process.terminate()
        self._pipes, self._processes = [], []
        if self._local is not None:
            self._local.close()
            self._local = None

    def __enter__(self) -> CandidateEvaluator:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

"""What ``cpgquad-train`` runs: DualSAC or SB3 SAC trained on one body (Fig. 7), e.g.

cpgquad-train agent=sac env=vanilla morphology.hind_leg_length=1.2 total_timesteps=200000 seed=1

The Hydra run folder receives ``model.zip``, ``episodes.csv`` (one row per finished episode),
``tensorboard/``, with ``eval_freq`` SB3's ``EvalCallback`` output in ``eval/``
(``evaluations.npz``, ``best_model.zip``) and with ``save_freq`` ``CheckpointCallback``'s
models in ``checkpoints/`` (rl-zoo's ``--eval-freq`` and ``--save-freq``). ``episodes.csv``
is written as ``episodes.csv.part`` while training runs and renamed once the model is saved,
so a run that was stopped early is never mistaken for a complete one.
"""

from __future__ import annotations

import csv
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch as th
from stable_baselines3.common.callbacks import BaseCallback, CheckpointCallback, EvalCallback
from stable_baselines3.common.monitor import Monitor

from cpgquad.agents import SACConfig
from cpgquad.errors import require_whole

EPISODE_COLUMNS = (
    "episode", "total_timesteps", "return", "length", "distance", "wall_time_s",
    "agent", "env", "seed",
)  # fmt: skip


@dataclass
class TrainSettings:
    """The keys of ``cpgquad-train`` besides the shared groups and the agent, checked."""

    total_timesteps: int = 100_000  # env steps (RL steps of the chosen env)
    seed: int = 0
    progress_bar: bool = False
    verbose: int = 1  # SB3's progress rows every log_interval episodes
    log_interval: int = 4  # episodes between SB3 log dumps
    eval_freq: int = 10_000  # env steps between EvalCallback evaluations; 0: none
    eval_episodes: int = 3  # deterministic episodes per evaluation
    save_freq: int = 0  # env steps between CheckpointCallback saves; 0: none
    torch_threads: int | None = 1  # intra-op threads; null: torch's default

    def __post_init__(self) -> None:
        for key in ("total_timesteps", "log_interval", "eval_episodes"):
            require_whole(key, getattr(self, key))
        for key in ("eval_freq", "save_freq", "verbose"):
            require_whole(key, getattr(self, key), 0)
        require_whole("torch_threads", self.torch_threads, allow_none=True)


class EpisodeCSV(BaseCallback):
    """Append one row per finished episode (SB3 ``Monitor`` info) to a CSV file."""

    def __init__(self, path: Path, constants: dict[str, Any]) -> None:
        super().__init__()
        self.path = path
        self.constants = constants
        self.episodes = 0

    def _on_training_start(self) -> None:
        self._file = self.path.open("w", newline="")
        self._writer = csv.DictWriter(self._file, fieldnames=EPISODE_COLUMNS)
        self._writer.writeheader()

    def _on_step(self) -> bool:
        for info in self.locals["infos"]:
            episode = info.get("episode")
            if episode is None:
                continue
            self.episodes += 1
            self._writer.writerow({
                "episode": self.episodes,
                "total_timesteps": self.num_timesteps,
                "return": episode["r"],
                "length": episode["l"],
                "distance": episode["distance"],
                "wall_time_s": episode["t"],
                **self.constants,
            })  # fmt: skip
            self._file.flush()
        return True

    def _on_training_end(self) -> None:
        self._file.close()


@dataclass
class Training:
    """One learner trained on one env: ``make_env()`` builds the env, ``agent`` the learner.

    ``env_kind`` (``cpg`` or ``vanilla``) is only recorded in ``episodes.csv``.
    """

    settings: TrainSettings
    agent: SACConfig
    make_env: Callable[[], gym.Env]
    env_kind: str

    def run(self, run_dir: str | Path) -> float:
        """Train and write the run folder's files into ``run_dir``; returns the mean return of
        the last (up to) 10 training episodes (NaN if none finished), the run's objective."""
        settings, agent, run_dir = self.settings, self.agent, Path(run_dir)
        if settings.torch_threads is not None:
            th.set_num_threads(settings.torch_threads)
        env = Monitor(self.make_env(), info_keywords=("distance",))
        model = agent.build(
            env,
            seed=settings.seed,
            tensorboard_log=str(run_dir / "tensorboard"),
            verbose=settings.verbose,
        )
        episodes = run_dir / "episodes.csv"
        partial = episodes.with_name(episodes.name + ".part")
        constants = {"agent": agent.name, "env": self.env_kind, "seed": settings.seed}
        callbacks: list[BaseCallback] = [EpisodeCSV(partial, constants)]
        eval_env = None
        if settings.eval_freq:
            eval_env = Monitor(self.make_env())
            callbacks.append(
                EvalCallback(
                    eval_env,
                    n_eval_episodes=settings.eval_episodes,
                    eval_freq=settings.eval_freq,
                    log_path=str(run_dir / "eval"),
                    best_model_save_path=str(run_dir / "eval"),
                    verbose=settings.verbose,
                )
            )
        if settings.save_freq:
            callbacks.append(
                CheckpointCallback(
                    settings.save_freq, str(run_dir / "checkpoints"), name_prefix=agent.name
                )
            )
        model.learn(
            settings.total_timesteps,
            callback=callbacks,
            log_interval=settings.log_interval,
            tb_log_name=agent.name,
            progress_bar=settings.progress_bar,
        )
        model.save(run_dir / "model.zip")
        os.replace(partial, episodes)
        env.close()
        if eval_env is not None:
            eval_env.close()
        returns = [float(info["r"]) for info in model.ep_info_buffer][-10:]
        return float(np.mean(returns)) if returns else float("nan")

"""What ``cpgquad-train`` runs: DualSAC or SB3 SAC trained on one body (Fig. 7), e.g.

cpgquad-train agent=sac env=vanilla morphology.hind_leg_length=1.2 total_timesteps=200000 seed=1

The Hydra run folder receives ``model.zip``, ``episodes.csv`` (one row per finished episode),
``tensorboard/``, with ``eval_freq`` SB3's ``EvalCallback`` output in ``eval/``
(``evaluations.npz``, ``best_model.zip``) and with ``save_freq`` ``CheckpointCallback``'s
models in ``checkpoints/`` (rl-zoo's ``--eval-freq`` and ``--save-freq``). On the CPG env the
learned gait (:mod:`cpgquad.gaits.learned`) is probed every ``probe_every`` RL steps and at the
end (``probes.csv``: its distance under the evaluation protocol, mean and sd over the evaluation
seeds, which training never used); each probed gait is also scored on ``validation_seeds``
further seeds, and the run keeps the best by those: ``gait.json``, ``evaluation.csv`` (its row)
and ``kept_model.zip`` (the model it was read off). The evaluation seeds never take part in
that choice. ``episodes.csv`` is written as ``episodes.csv.part`` while training runs and
renamed once the model and the evaluation are saved, so a run that was stopped early is never
mistaken for a complete one.
"""

from __future__ import annotations

import csv
import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch as th
from stable_baselines3.common.callbacks import BaseCallback, CheckpointCallback, EvalCallback
from stable_baselines3.common.monitor import Monitor

from cpgquad.agents import SACConfig
from cpgquad.atomic import write_table
from cpgquad.envs import CPG_ENV_ID
from cpgquad.errors import require_whole
from cpgquad.gaits import PHASE_NAMES, GaitRecord
from cpgquad.gaits.probe import LearnedGaitProbe

EPISODE_COLUMNS = (
    "episode", "total_timesteps", "return", "length", "distance", "wall_time_s",
    "agent", "env", "seed",
)  # fmt: skip
KEPT_MODEL = "kept_model.zip"
"""The model of the gait a ``cpgquad-train`` run kept (its ``gait.json``), beside ``model.zip``."""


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
    evaluation_steps: int = 100  # RL steps of each rollout scoring the learned gait (CPG env)
    gait_steps: int = 20  # RL steps whose circular mean of phases is the learned gait
    probe_every: int = 10_000  # CPG env: RL steps between probes of the learned gait; 0: at end
    validation_seeds: int = 3  # CPG env: seeds choosing the probe kept; 0: the final policy's

    def __post_init__(self) -> None:
        for key in (
            "total_timesteps",
            "log_interval",
            "eval_episodes",
            "evaluation_steps",
            "gait_steps",
        ):
            require_whole(key, getattr(self, key))
        for key in ("eval_freq", "save_freq", "verbose", "probe_every", "validation_seeds"):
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

    ``env_kind`` (``cpg`` or ``vanilla``) is recorded in ``episodes.csv``. With
    ``gait_env_kwargs`` (the CPG env's ``gym.make`` kwargs and body) the learned gait is read
    off and scored at the end (``gait.json``, ``evaluation.csv``).
    """

    settings: TrainSettings
    agent: SACConfig
    make_env: Callable[[], gym.Env]
    env_kind: str
    gait_env_kwargs: Mapping[str, Any] | None = None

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
        probe = self._gait_probe(run_dir) if self.gait_env_kwargs is not None else None
        try:
            model.learn(
                agent.learner_steps(settings.total_timesteps)
                if probe is not None
                else settings.total_timesteps,
                callback=callbacks + ([probe] if probe is not None else []),
                log_interval=settings.log_interval,
                tb_log_name=agent.name,
                progress_bar=settings.progress_bar,
            )
        finally:
            if probe is not None:
                probe.close()
        model.save(run_dir / "model.zip")
        if probe is not None:
            self._write_gait(probe, run_dir)
        os.replace(partial, episodes)
        env.close()
        if eval_env is not None:
            eval_env.close()
        returns = [float(info["r"]) for info in model.ep_info_buffer][-10:]
        return float(np.mean(returns)) if returns else float("nan")

    def _gait_probe(self, run_dir: Path) -> LearnedGaitProbe:
        """The probe of the learned gait: every ``probe_every`` RL steps and at the end, into
        ``probes.csv``; with validation seeds it keeps the best gait and saves its model."""
        settings, env_kwargs = self.settings, self.gait_env_kwargs
        assert env_kwargs is not None
        probe = LearnedGaitProbe.for_body(
            env_kwargs,
            settings.seed,
            settings.probe_every,
            self.agent.decision_steps,
            steps=settings.evaluation_steps,
            gait_steps=settings.gait_steps,
            validation_seeds=settings.validation_seeds,
            on_keep=lambda model: model.save(run_dir / KEPT_MODEL),
            final=True,
        )
        probe.on_row = lambda _: write_table(run_dir / "probes.csv", probe.columns, probe.rows)
        return probe

    def _write_gait(self, probe: LearnedGaitProbe, run_dir: Path) -> None:
        """``evaluation.csv`` and ``gait.json``: the kept gait (the last probe's without
        validation seeds), scored under the evaluation protocol when it was probed."""
        row = probe.kept_row()
        write_table(run_dir / "evaluation.csv", probe.columns, [row])
        GaitRecord.create(
            probe.scorer.morphology,
            [row[name] for name in PHASE_NAMES],
            cpg=self.gait_env_kwargs.get("cpg"),  # type: ignore[union-attr]
            name=f"learned_{self.agent.name}",
            metrics={"distance": row["distance"], "distance_sd": row["distance_sd"]},
        ).save(run_dir / "gait.json")


def learning_curve(
    agent: SACConfig,
    env_kwargs: Mapping[str, Any],
    seed: int,
    rl_steps: int,
    every: int,
    episode_steps: int = 200,
    evaluation_steps: int = 100,
    stop_at: float | None = None,
    on_row: Callable[[dict[str, Any]], None] | None = None,
    validation: int = 0,
) -> list[dict[str, Any]]:
    """Train ``agent`` from scratch on the CPG env of ``env_kwargs`` (with its body) for
    ``rl_steps`` RL steps and score the learned gait every ``every`` RL steps.

    Returns the :data:`~cpgquad.gaits.probe.PROBE_COLUMNS` rows, one per probe
    (``wall_time_s`` is training time only); with ``stop_at``, training stops at the first
    probe whose mean distance reaches it; ``on_row`` gets each row as it is measured. With
    ``validation`` seeds, each probed gait is also scored on them and the rows carry the gait
    kept so far (:data:`~cpgquad.gaits.probe.KEEP_COLUMNS`).
    """
    env = Monitor(gym.make(CPG_ENV_ID, max_episode_steps=episode_steps, **env_kwargs))
    model = agent.build(env, seed=seed)
    probe = LearnedGaitProbe.for_body(
        env_kwargs,
        seed,
        every,
        agent.decision_steps,
        steps=evaluation_steps,
        validation_seeds=validation,
        stop_at=stop_at,
        on_row=on_row,
    )
    try:
        model.learn(agent.learner_steps(rl_steps), callback=probe)
    finally:
        probe.close()
        model.env.close()
    return probe.rows

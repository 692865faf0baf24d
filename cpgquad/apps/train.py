"""``cpgquad-train``: train DualSAC or SB3 SAC on one morphology (the runs of Fig. 7), e.g.

cpgquad-train agent=sac env=vanilla morphology.hind_leg_length=1.2 total_timesteps=200000 seed=1

The Hydra run folder receives ``model.zip``, ``episodes.csv`` (one row per finished episode)
and ``tensorboard/``. ``episodes.csv`` is written as ``episodes.csv.part`` while training runs
and renamed once the model is saved, so a run that was stopped early is never mistaken for a
complete one.
"""

from __future__ import annotations

import csv
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import hydra
import torch as th
from hydra.core.config_store import ConfigStore
from hydra.core.hydra_config import HydraConfig
from omegaconf import MISSING, DictConfig, OmegaConf
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.monitor import Monitor

from cpgquad.agents.config import SACConfig, make_agent, register_agent_configs
from cpgquad.apps.errors import report_bad_input
from cpgquad.config import AppGroups, register_configs
from cpgquad.envs import make_env

EPISODE_COLUMNS = (
    "episode", "total_timesteps", "return", "length", "distance", "wall_time_s",
    "agent", "env", "seed",
)  # fmt: skip


@dataclass
class TrainConfig(AppGroups):
    """Root of ``train.yaml``: the shared groups, the agent, and the run's own keys."""

    agent: Any = MISSING
    total_timesteps: int = 100_000
    seed: int = 0
    progress_bar: bool = False
    verbose: int = 0
    log_interval: int = 4
    torch_threads: int | None = 1


register_configs()
register_agent_configs()
ConfigStore.instance().store(name="train_schema", node=TrainConfig)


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


@hydra.main(version_base="1.3", config_path="../conf", config_name="train")
@report_bad_input("cpgquad-train")
def main(cfg: DictConfig) -> Path:
    agent: SACConfig = OmegaConf.to_object(cfg.agent)  # type: ignore[assignment]  # validates
    for key in ("total_timesteps", "log_interval"):
        if cfg[key] <= 0:
            raise ValueError(f"{key} = {cfg[key]} must be a positive integer")
    if cfg.torch_threads is not None:
        if cfg.torch_threads <= 0:
            raise ValueError(f"torch_threads = {cfg.torch_threads} must be positive or null")
        th.set_num_threads(cfg.torch_threads)
    run_dir = Path(HydraConfig.get().runtime.output_dir)
    env = Monitor(make_env(cfg), info_keywords=("distance",))
    model = make_agent(
        agent, env, seed=cfg.seed, tensorboard_log=str(run_dir / "tensorboard"), verbose=cfg.verbose
    )
    episodes = run_dir / "episodes.csv"
    partial = episodes.with_name(episodes.name + ".part")
    constants = {"agent": agent.name, "env": cfg.env.kind, "seed": cfg.seed}
    model.learn(
        cfg.total_timesteps,
        callback=EpisodeCSV(partial, constants),
        log_interval=cfg.log_interval,
        tb_log_name=agent.name,
        progress_bar=cfg.progress_bar,
    )
    model.save(run_dir / "model.zip")
    os.replace(partial, episodes)
    env.close()
    return run_dir


if __name__ == "__main__":
    main()

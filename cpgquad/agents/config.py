"""Hyperparameters of the ``agent`` group (Table I defaults) and the learner they build."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import torch as th
from stable_baselines3 import SAC
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm

from cpgquad.agents.buffers import check_capacity
from cpgquad.agents.device import resolve_device
from cpgquad.agents.dual_sac import DualSAC
from cpgquad.agents.policies import MorphologyPolicy
from cpgquad.errors import ConfigError


@dataclass
class SACConfig:
    """Plain SB3 SAC with the Fig. 4 policy (``agent=sac``, the single-network baseline)."""

    name: str = "sac"
    learning_rate: float = 3e-4  # actor and critic (Table I)
    buffer_size: int = 1_000_000  # D_ind for DualSAC
    learning_starts: int = 100  # uniform-random steps before the first update (SB3's default)
    batch_size: int = 256
    tau: float = 0.005  # target update weight
    gamma: float = 0.99
    train_freq: int = 1  # env steps between updates
    gradient_steps: int = 1  # per update
    target_update_interval: int = 1
    ent_coef: str = "auto"  # "auto", "auto_<initial value>" or a fixed value such as "0.1"
    net_arch: list[int] = field(default_factory=lambda: [256, 256])
    xi_features: int | None = None  # width of the xi FC layer; null: half of e_t (40 : 20)
    device: str = "auto"  # auto (CUDA when present), cpu, cuda, cuda:<index>

    def __post_init__(self) -> None:
        positive = (
            "learning_rate",
            "buffer_size",
            "batch_size",
            "train_freq",
            "target_update_interval",
        )
        for key in positive:
            if not getattr(self, key) > 0:
                raise ConfigError(f"agent.{key} = {getattr(self, key)} must be > 0")
        if self.learning_starts < 0:
            raise ConfigError(f"agent.learning_starts = {self.learning_starts} must be >= 0")
        if self.gradient_steps == 0 or self.gradient_steps < -1:
            raise ConfigError(
                f"agent.gradient_steps = {self.gradient_steps} must be >= 1 "
                "(or -1: as many as env steps collected)"
            )
        if not 0 < self.tau <= 1 or not 0 <= self.gamma <= 1:
            raise ConfigError(
                f"agent.tau = {self.tau} must be in (0, 1], agent.gamma = {self.gamma} in [0, 1]"
            )
        if not self.net_arch or min(self.net_arch) <= 0:
            raise ConfigError(
                f"agent.net_arch = {list(self.net_arch)} must be a non-empty list "
                "of positive layer widths"
            )
        if self.xi_features is not None and self.xi_features <= 0:
            raise ConfigError(f"agent.xi_features = {self.xi_features} must be > 0 or null")
        resolve_device(self.device)
        value = self.ent_coef.removeprefix("auto").removeprefix("_") or "1"
        try:
            valid = float(value) > 0
        except ValueError:
            valid = False
        if not valid:
            raise ConfigError(
                f"agent.ent_coef = {self.ent_coef!r}; allowed: 'auto', "
                "'auto_<initial value>' or a fixed value, all > 0"
            )

    @property
    def torch_device(self) -> th.device:
        """The device ``device`` stands for on this machine (``auto`` resolved)."""
        return resolve_device(self.device)

    def learner_kwargs(
        self, seed: int | None, tensorboard_log: str | None, verbose: int
    ) -> dict[str, Any]:
        """The SB3 keyword arguments these hyperparameters stand for."""
        return {
            "learning_rate": self.learning_rate,
            "buffer_size": self.buffer_size,
            "learning_starts": self.learning_starts,
            "batch_size": self.batch_size,
            "tau": self.tau,
            "gamma": self.gamma,
            "train_freq": self.train_freq,
            "gradient_steps": self.gradient_steps,
            "target_update_interval": self.target_update_interval,
            "ent_coef": self.ent_coef,
            "policy_kwargs": {
                "net_arch": list(self.net_arch),
                "features_extractor_kwargs": {"xi_features": self.xi_features},
            },
            "tensorboard_log": tensorboard_log,
            "verbose": verbose,
            "seed": seed,
            "device": self.torch_device,
        }

    def build(
        self,
        env: gym.Env,
        seed: int | None = None,
        tensorboard_log: str | None = None,
        verbose: int = 0,
    ) -> OffPolicyAlgorithm:
        """SB3 SAC with the Fig. 4 policy on ``env``."""
        spaces = env.observation_space, env.action_space
        check_capacity({"agent.buffer_size": self.buffer_size}, *spaces)
        return SAC(MorphologyPolicy, env, **self.learner_kwargs(seed, tensorboard_log, verbose))


@dataclass
class DualSACConfig(SACConfig):
    """DualSAC (``agent=dual_sac``): population and individual networks and buffers."""

    name: str = "dual_sac"
    pop_buffer_size: int = 10_000_000  # D_pop
    ind_pop_fraction: float = 0.0  # share of D_pop in individual batches (Coadaptation: 0.1)

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.pop_buffer_size <= 0:
            raise ConfigError(f"agent.pop_buffer_size = {self.pop_buffer_size} must be > 0")
        if not 0 <= self.ind_pop_fraction < 1:
            raise ConfigError(f"agent.ind_pop_fraction = {self.ind_pop_fraction} must be in [0, 1)")

    def build(
        self,
        env: gym.Env,
        seed: int | None = None,
        tensorboard_log: str | None = None,
        verbose: int = 0,
    ) -> DualSAC:
        """DualSAC with the Fig. 4 policy on ``env``."""
        return DualSAC(
            MorphologyPolicy,
            env,
            pop_buffer_size=self.pop_buffer_size,
            ind_pop_fraction=self.ind_pop_fraction,
            **self.learner_kwargs(seed, tensorboard_log, verbose),
        )

"""Hyperparameters of the ``agent`` group (Table I defaults) and the learner they build."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import torch as th
from stable_baselines3 import SAC
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm

from cpgquad.agents.buffers import check_capacity
from cpgquad.agents.decisions import HeldDecisions, learner_steps
from cpgquad.agents.device import resolve_device
from cpgquad.agents.dual_sac import DualSAC
from cpgquad.agents.encoder import PLANAR_POSITION
from cpgquad.agents.phases import PhaseActions, is_cpg_env
from cpgquad.agents.policies import MorphologyPolicy
from cpgquad.agents.warmup import HeldWarmup
from cpgquad.errors import ConfigError, require_whole


class CPGSAC(HeldWarmup, SAC):
    """SB3 SAC with the held random warm-up of :class:`~cpgquad.agents.warmup.HeldWarmup`."""

    def __init__(self, *args: Any, warmup_hold: int = 1, **kwargs: Any) -> None:
        self.warmup_hold = warmup_hold
        super().__init__(*args, **kwargs)


@dataclass
class SACConfig:
    """Plain SB3 SAC with the Fig. 4 policy (``agent=sac``, the single-network baseline).

    The defaults are ``agent=sac``'s (``agent=dual_sac``'s for :class:`DualSACConfig`); the
    other fields keep Table I's values. The entropy coefficient and the last five fields are
    the learner's set-up on the CPG env (``conf/agent/*.yaml`` give
    the measured reasons; ``agent=sac_paper`` / ``dual_sac_paper`` switch them all off):
    ``mask_position`` hides the unbounded x, y position from the networks, ``warmup_hold``
    holds each random warm-up gait that many steps, ``phase_range`` and ``relative_phases``
    are the action parametrisation of :mod:`cpgquad.agents.phases`, ``decision_steps`` the
    held decisions of :mod:`cpgquad.agents.decisions`. The last three act on the CPG env only
    (the vanilla env's actions are joint targets).
    """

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
    ent_coef: str = "0.01"  # "auto", "auto_<initial value>" or a fixed value such as "0.1"
    net_arch: list[int] = field(default_factory=lambda: [256, 256])
    xi_features: int | None = None  # width of the xi FC layer; null: half of e_t (40 : 20)
    device: str = "auto"  # auto (CUDA when present), cpu, cuda, cuda:<index>
    mask_position: bool = True  # hide the base's x, y position from the networks
    warmup_hold: int = 10  # steps each random warm-up action is held (1: SB3's i.i.d. draws)
    phase_range: float = 1.5  # actor box half-width in multiples of pi, wrapped onto the circle
    relative_phases: bool = False  # 3 actions: FR, HL, HR relative to FL
    decision_steps: int = 1  # RL steps one learner action is held (semi-Markov step)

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
        require_whole("agent.warmup_hold", self.warmup_hold)
        require_whole("agent.decision_steps", self.decision_steps)
        if not self.phase_range >= 1.0:
            raise ConfigError(f"agent.phase_range = {self.phase_range} must be >= 1 (times pi)")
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
            "gamma": self.gamma**self.decision_steps,
            "train_freq": self.train_freq,
            "gradient_steps": self.gradient_steps,
            "target_update_interval": self.target_update_interval,
            "ent_coef": self.ent_coef,
            "policy_kwargs": {
                "net_arch": list(self.net_arch),
                "features_extractor_kwargs": {
                    "xi_features": self.xi_features,
                    "masked": PLANAR_POSITION if self.mask_position else (),
                },
            },
            "tensorboard_log": tensorboard_log,
            "verbose": verbose,
            "seed": seed,
            "device": self.torch_device,
            "warmup_hold": self.warmup_hold,
        }

    def learner_env(self, env: gym.Env) -> gym.Env:
        """``env`` as the learner sees it: on the CPG env, the action parametrisation and the
        held decisions; any other env unchanged."""
        if not is_cpg_env(env):
            return env
        if self.phase_range != 1.0 or self.relative_phases:
            env = PhaseActions(env, self.phase_range, self.relative_phases)
        if self.decision_steps > 1:
            env = HeldDecisions(env, self.decision_steps, self.gamma)
        return env

    def learner_steps(self, rl_steps: int) -> int:
        """Learner steps (``learn``'s ``total_timesteps``) that cover ``rl_steps`` RL steps."""
        return learner_steps(rl_steps, self.decision_steps)

    def build(
        self,
        env: gym.Env,
        seed: int | None = None,
        tensorboard_log: str | None = None,
        verbose: int = 0,
    ) -> OffPolicyAlgorithm:
        """SB3 SAC with the Fig. 4 policy on :meth:`learner_env` of ``env``."""
        env = self.learner_env(env)
        spaces = env.observation_space, env.action_space
        check_capacity({"agent.buffer_size": self.buffer_size}, *spaces)
        kwargs = self.learner_kwargs(seed, tensorboard_log, verbose)
        return CPGSAC(MorphologyPolicy, env, **kwargs)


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
        """DualSAC with the Fig. 4 policy on :meth:`learner_env` of ``env``."""
        return DualSAC(
            MorphologyPolicy,
            self.learner_env(env),
            pop_buffer_size=self.pop_buffer_size,
            ind_pop_fraction=self.ind_pop_fraction,
            **self.learner_kwargs(seed, tensorboard_log, verbose),
        )

"""Structured configs of the ``agent`` group (Table I defaults) and the learner they build."""

from __future__ import annotations

from dataclasses import dataclass, field

import gymnasium as gym
from hydra.core.config_store import ConfigStore
from stable_baselines3 import SAC

from cpgquad.agents.dual_sac import DualSAC
from cpgquad.agents.policies import MorphologyPolicy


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
    device: str = "cpu"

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
                raise ValueError(f"agent.{key} = {getattr(self, key)} must be > 0")
        if self.learning_starts < 0:
            raise ValueError(f"agent.learning_starts = {self.learning_starts} must be >= 0")
        if self.gradient_steps == 0 or self.gradient_steps < -1:
            raise ValueError(
                f"agent.gradient_steps = {self.gradient_steps} must be >= 1 "
                "(or -1: as many as env steps collected)"
            )
        if not 0 < self.tau <= 1 or not 0 <= self.gamma <= 1:
            raise ValueError(
                f"agent.tau = {self.tau} must be in (0, 1], agent.gamma = {self.gamma} in [0, 1]"
            )
        if not self.net_arch or min(self.net_arch) <= 0:
            raise ValueError(
                f"agent.net_arch = {list(self.net_arch)} must be a non-empty list "
                "of positive layer widths"
            )
        if self.xi_features is not None and self.xi_features <= 0:
            raise ValueError(f"agent.xi_features = {self.xi_features} must be > 0 or null")
        value = self.ent_coef.removeprefix("auto").removeprefix("_") or "1"
        try:
            valid = float(value) > 0
        except ValueError:
            valid = False
        if not valid:
            raise ValueError(
                f"agent.ent_coef = {self.ent_coef!r}; allowed: 'auto', "
                "'auto_<initial value>' or a fixed value, all > 0"
            )


@dataclass
class DualSACConfig(SACConfig):
    """DualSAC (``agent=dual_sac``): population and individual networks and buffers."""

    name: str = "dual_sac"
    pop_buffer_size: int = 10_000_000  # D_pop
    ind_pop_fraction: float = 0.0  # share of D_pop in individual batches (Coadaptation: 0.1)

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.pop_buffer_size <= 0:
            raise ValueError(f"agent.pop_buffer_size = {self.pop_buffer_size} must be > 0")
        if not 0 <= self.ind_pop_fraction < 1:
            raise ValueError(f"agent.ind_pop_fraction = {self.ind_pop_fraction} must be in [0, 1)")


def register_agent_configs() -> None:
    """Put the ``agent`` schemas in Hydra's ConfigStore (conf/agent/*.yaml extend them)."""
    store = ConfigStore.instance()
    store.store(group="agent", name="sac_schema", node=SACConfig)
    store.store(group="agent", name="dual_sac_schema", node=DualSACConfig)


def make_agent(
    config: SACConfig,
    env: gym.Env,
    seed: int | None = None,
    tensorboard_log: str | None = None,
    verbose: int = 0,
) -> SAC | DualSAC:
    """The learner a validated agent config describes: DualSAC or SB3 SAC, same networks."""
    kwargs = {
        "learning_rate": config.learning_rate,
        "buffer_size": config.buffer_size,
        "learning_starts": config.learning_starts,
        "batch_size": config.batch_size,
        "tau": config.tau,
        "gamma": config.gamma,
        "train_freq": config.train_freq,
        "gradient_steps": config.gradient_steps,
        "target_update_interval": config.target_update_interval,
        "ent_coef": config.ent_coef,
        "policy_kwargs": {
            "net_arch": list(config.net_arch),
            "features_extractor_kwargs": {"xi_features": config.xi_features},
        },
        "tensorboard_log": tensorboard_log,
        "verbose": verbose,
        "seed": seed,
        "device": config.device,
    }
    if isinstance(config, DualSACConfig):
        return DualSAC(
            MorphologyPolicy,
            env,
            pop_buffer_size=config.pop_buffer_size,
            ind_pop_fraction=config.ind_pop_fraction,
            **kwargs,
        )
    return SAC(MorphologyPolicy, env, **kwargs)

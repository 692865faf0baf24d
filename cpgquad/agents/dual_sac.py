"""DualSAC: SAC with population and individual networks and replay buffers (eqs 26-29, Alg. 1)."""

from __future__ import annotations

import io
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any, ClassVar, Literal, TypeVar

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.buffers import DictReplayBuffer, ReplayBuffer
from stable_baselines3.common.noise import ActionNoise
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.policies import BasePolicy, ContinuousCritic
from stable_baselines3.common.type_aliases import (
    GymEnv,
    MaybeCallback,
    ReplayBufferSamples,
    Schedule,
)
from stable_baselines3.common.utils import polyak_update
from stable_baselines3.sac.policies import Actor, SACPolicy

from cpgquad.agents.buffers import (
    HistoryReplayBuffer,
    ReplayLog,
    check_capacity,
    log_after_restore,
    read_manifest,
    restore_buffer,
    write_manifest,
)
from cpgquad.agents.policies import MorphologyPolicy
from cpgquad.agents.safe_load import load_checked, load_options
from cpgquad.agents.twin import TwinSAC, copy_first_half
from cpgquad.agents.warmup import HeldWarmup
from cpgquad.errors import ConfigError
from cpgquad.morphology import Morphology

SelfDualSAC = TypeVar("SelfDualSAC", bound="DualSAC")

Network = Literal["population", "individual"]

REPLAY_MANIFEST = "replay_buffers.json"
"""The manifest :meth:`DualSAC.save_replay_buffers` writes: D_pop ("pop") and D_ind ("ind")."""


class DualSAC(HeldWarmup, OffPolicyAlgorithm):
    """Soft Actor-Critic with a population and an individual network (paper §IV-B, Alg. 1).

    Two SB3 ``SACPolicy`` objects of the same architecture: ``pop_policy`` (pi_pop, Q_pop and
    its target) and ``policy`` (pi_ind, Q_ind, target), and two replay buffers:
    ``pop_replay_buffer`` (D_pop, every transition ever collected) and ``replay_buffer``
    (D_ind, the transitions of the current morphology). As in SB3, ``policy``/``replay_buffer``
    and the ``actor``/``critic`` aliases are the individual ones, which collect the experience
    (Alg. 1 line 8). Every transition goes to both buffers; every gradient step trains the
    population networks on a D_pop batch (eqs 26-27) and the individual networks on a D_ind
    batch (eqs 28-29), each exactly as an SB3 SAC step would, but both in one batched pass
    (see :mod:`cpgquad.agents.twin`) under one Adam per role (actor, critic, entropy
    coefficient; torch's fused kernel when the policy's optimizer is Adam). Adam is elementwise,
    so this equals one Adam per network. Each network has its own entropy coefficient (learned
    by default, ``ent_coef="auto"``).

    Defaults are Table I's: gamma 0.99, tau 5e-3, lr 3e-4, batch 256, one gradient step and one
    target update per env step, D_ind capacity 1e6, D_pop capacity 1e7. SB3's ReplayBuffer
    allocates with ``np.zeros``, which the OS maps lazily: resident memory grows with the
    transitions stored, not with the capacity.

    :param pop_buffer_size: capacity of D_pop (``buffer_size`` is the capacity of D_ind)
    :param ind_pop_fraction: fraction of each individual batch drawn from D_pop instead of D_ind
        (0 = the paper; ksluck/Coadaptation uses 0.1)
    :param warmup_hold: steps each random warm-up action is held (1 = SB3's fresh draw per
        step; see :class:`~cpgquad.agents.warmup.HeldWarmup`)
    Other parameters are those of ``stable_baselines3.SAC`` (gSDE is not supported).
    """

    policy_aliases: ClassVar[dict[str, type[BasePolicy]]] = {
        "MlpPolicy": SACPolicy,
        "MorphologyPolicy": MorphologyPolicy,
    }
    policy: SACPolicy
    pop_policy: SACPolicy
    actor: Actor
    critic: ContinuousCritic
    critic_target: ContinuousCritic

    def __init__(
        self,
        policy: str | type[SACPolicy],
        env: GymEnv | str | None,
        learning_rate: float | Schedule = 3e-4,
        buffer_size: int = 1_000_000,
        pop_buffer_size: int = 10_000_000,
        ind_pop_fraction: float = 0.0,
        warmup_hold: int = 1,
        learning_starts: int = 100,
        batch_size: int = 256,
        tau: float = 0.005,
        gamma: float = 0.99,
        train_freq: int | tuple[int, str] = 1,
        gradient_steps: int = 1,
        action_noise: ActionNoise | None = None,
        replay_buffer_class: type[ReplayBuffer] | None = None,
        replay_buffer_kwargs: dict[str, Any] | None = None,
        optimize_memory_usage: bool = False,
        n_steps: int = 1,
        ent_coef: str | float = "auto",
        target_update_interval: int = 1,
        target_entropy: str | float = "auto",
        stats_window_size: int = 100,
        tensorboard_log: str | None = None,
        policy_kwargs: dict[str, Any] | None = None,
        verbose: int = 0,
        seed: int | None = None,
        device: th.device | str = "auto",
        _init_setup_model: bool = True,
    ) -> None:
        # counts the rows it was given, so that saves append only the new ones
        replay_buffer_class = replay_buffer_class or HistoryReplayBuffer
        if not 0.0 <= ind_pop_fraction < 1.0:
            raise ConfigError(f"ind_pop_fraction={ind_pop_fraction} must be in [0, 1)")
        if pop_buffer_size < 1:
            raise ConfigError(f"pop_buffer_size={pop_buffer_size} must be positive")
        super().__init__(
            policy,
            env,  # type: ignore[arg-type]
            learning_rate,
            buffer_size,
            learning_starts,
            batch_size,
            tau,
            gamma,
            train_freq,
            gradient_steps,
            action_noise,
            replay_buffer_class=replay_buffer_class,
            replay_buffer_kwargs=replay_buffer_kwargs,
            optimize_memory_usage=optimize_memory_usage,
            n_steps=n_steps,
            policy_kwargs=policy_kwargs,
            stats_window_size=stats_window_size,
            tensorboard_log=tensorboard_log,
            verbose=verbose,
            device=device,
            seed=seed,
            sde_support=False,
            supported_action_spaces=(spaces.Box,),
            support_multi_env=True,
        )
        self.pop_buffer_size = pop_buffer_size
        self.warmup_hold = warmup_hold
        self.ind_pop_fraction = ind_pop_fraction
        self.pop_replay_buffer: ReplayBuffer | None = None
        self.target_entropy = target_entropy
        self.ent_coef = ent_coef
        self.target_update_interval = target_update_interval
        self.log_ent_coef: th.Tensor | None = None
        self.ent_coef_optimizer: th.optim.Adam | None = None
        self._replay_logs: dict[str, ReplayLog] = {}
        if _init_setup_model:
            self._setup_model()

    def _setup_model(self) -> None:
        check_capacity(
            {"agent.buffer_size": self.buffer_size, "agent.pop_buffer_size": self.pop_buffer_size},
            self.observation_space,
            self.action_space,
            self.n_envs,
            self.optimize_memory_usage,
        )
        super()._setup_model()  # lr schedule, seeding, D_ind, the individual policy
        assert self.replay_buffer_class is not None
        if issubclass(self.replay_buffer_class, DictReplayBuffer):
            raise TypeError("DualSAC needs a Box observation and a (non-dict) ReplayBuffer")
        self.pop_policy = self.policy_class(  # type: ignore[assignment]
            self.observation_space, self.action_space, self.lr_schedule, **self.policy_kwargs
        ).to(self.device)
        # stacked population first, individual second (the order the copy and the noise use)
        self._twin = TwinSAC(self.pop_policy, self.policy)
        if self.pop_replay_buffer is None:
            self.pop_replay_buffer = self.replay_buffer_class(
                self.pop_buffer_size,
                self.observation_space,
                self.action_space,
                device=self.device,
                n_envs=self.n_envs,
                optimize_memory_usage=self.optimize_memory_usage,
                **self.replay_buffer_kwargs,
            )
        self._create_aliases()

        optimizer_class = self.policy.optimizer_class
        optimizer_kwargs = dict(self.policy.optimizer_kwargs)
        if optimizer_class is th.optim.Adam:
            # one multi-tensor kernel per step instead of a Python loop over the tensors
            optimizer_kwargs.setdefault("fused", True)
        lr = self.lr_schedule(1)
        # one optimizer per role over the stacked parameters of both networks; the per-network
        # optimizers that SACPolicy builds are not used for training
        self.actor_optimizer = optimizer_class(
            self._twin.actor.leaves(),
            lr=lr,
            **optimizer_kwargs,  # type: ignore[call-arg]
        )
        self.critic_optimizer = optimizer_class(
            self._twin.critic.leaves(),
            lr=lr,
            **optimizer_kwargs,  # type: ignore[call-arg]
        )

        if self.target_entropy == "auto":
            self.target_entropy = float(-np.prod(self.action_space.shape).astype(np.float32))
        else:
            self.target_entropy = float(self.target_entropy)
        if isinstance(self.ent_coef, str) and self.ent_coef.startswith("auto"):
            init_value = float(self.ent_coef.split("_")[1]) if "_" in self.ent_coef else 1.0
            if init_value <= 0.0:
                raise ConfigError(
                    f"the initial value of ent_coef must be > 0, got {self.ent_coef!r}"
                )
            # log(alpha) of the population and of the individual network, as in SB3's SAC
            self.log_ent_coef = th.log(th.ones(2, device=self.device) * init_value)
            self.log_ent_coef.requires_grad_(True)
            self.ent_coef_optimizer = th.optim.Adam([self.log_ent_coef], lr=lr)
        else:
            self.ent_coef_tensor = th.tensor(float(self.ent_coef), device=self.device)
        self._copy_population_to_individual()  # Alg. 1 line 3 for the first morphology

    def _create_aliases(self) -> None:
        self.actor = self.policy.actor
        self.critic = self.policy.critic
        self.critic_target = self.policy.critic_target

    def _copy_population_to_individual(self) -> None:
        stacked = self._twin.leaves()
        optimizers = [self.actor_optimizer, self.critic_optimizer]
        if self.ent_coef_optimizer is not None and self.log_ent_coef is not None:
            stacked.append(self.log_ent_coef)
            optimizers.append(self.ent_coef_optimizer)
        for optimizer in optimizers:  # Adam moments, same shape as their parameter
            for group in optimizer.param_groups:
                for param in group["params"]:
                    stacked += [
                        value
                        for value in optimizer.state.get(param, {}).values()
                        if isinstance(value, th.Tensor) and value.shape == param.shape
                    ]
        copy_first_half(stacked)

    def start_morphology(self, morphology: Morphology | Sequence[float]) -> None:
        """Algorithm 1 lines 3-5: pi_ind <- pi_pop, Q_ind <- Q_pop, empty D_ind, xi <- xi_new.

        The individual actor, critic and critic target become copies of the population ones.
        Their Adam moments (and the individual log entropy coefficient with its Adam moments)
        are copied from the population too: the moments estimate the gradient statistics at
        these very parameters, whereas the individual's old moments belong to parameters just
        overwritten, and fresh moments would make the first steps on the tiny new D_ind full
        ``lr``-sized sign steps that can wreck the copied policy; a reset entropy coefficient
        (alpha = 1) would likewise make the copied policy explore far more than it learned to.
        D_pop is kept; D_ind is emptied (its memory is reused). The env gets the morphology
        through its reset options (``VecEnv.set_options``) and is reset, so the next collected
        step is on the new body; the episode in progress is abandoned.

        :param morphology: a ``Morphology`` or its 6 scale factors (validated first)
        """
        if self.env is None:
            raise ValueError("start_morphology needs an environment: pass env= or call set_env()")
        if not isinstance(morphology, Morphology):
            morphology = Morphology.from_array(morphology)
        self.env.set_options({"morphology": morphology})
        try:
            self._last_obs = self.env.reset()  # type: ignore[assignment]
        finally:
            self.env.set_options({})  # a failed reset must not leave the body for the next one
        self._copy_population_to_individual()
        assert self.replay_buffer is not None
        self.replay_buffer.reset()
        self._last_episode_starts = np.ones((self.env.num_envs,), dtype=bool)
        if self._vec_normalize_env is not None:
            self._last_original_obs = self._vec_normalize_env.get_original_obs()

    def _store_transition(
        self,
        replay_buffer: ReplayBuffer,
        buffer_action: np.ndarray,
        new_obs: np.ndarray | dict[str, np.ndarray],
        reward: np.ndarray,
        dones: np.ndarray,
        infos: list[dict[str, Any]],
    ) -> None:
        """Store the transition in D_pop and in ``replay_buffer`` (D_ind), Alg. 1 line 15."""
        # SB3's _store_transition advances _last_obs; rewind it so both buffers get the same
        # transition
        assert self.pop_replay_buffer is not None
        last_obs, last_original_obs = self._last_obs, self._last_original_obs
        super()._store_transition(
            self.pop_replay_buffer, buffer_action, new_obs, reward, dones, infos
        )
        self._last_obs, self._last_original_obs = last_obs, last_original_obs
        super()._store_transition(replay_buffer, buffer_action, new_obs, reward, dones, infos)

    def _sample_individual(self, batch_size: int) -> ReplayBufferSamples:
        assert self.replay_buffer is not None and self.pop_replay_buffer is not None
        n_pop = round(self.ind_pop_fraction * batch_size)
        ind = self.replay_buffer.sample(batch_size - n_pop, env=self._vec_normalize_env)
        if n_pop == 0:
            return ind
        pop = self.pop_replay_buffer.sample(n_pop, env=self._vec_normalize_env)
        return ReplayBufferSamples(
            *(None if a is None else th.cat([a, b]) for a, b in zip(ind, pop, strict=True))
        )

    def train(self, gradient_steps: int, batch_size: int = 64) -> None:
        for policy in (self.pop_policy, self.policy):
            policy.set_training_mode(True)
        optimizers = [self.actor_optimizer, self.critic_optimizer]
        if self.ent_coef_optimizer is not None:
            optimizers.append(self.ent_coef_optimizer)
        self._update_learning_rate(optimizers)
        assert self.pop_replay_buffer is not None

        stats = []
        for gradient_step in range(gradient_steps):
            pop_batch = self.pop_replay_buffer.sample(batch_size, env=self._vec_normalize_env)
            stats.append(self._twin_step(pop_batch, self._sample_individual(batch_size)))
            if gradient_step % self.target_update_interval == 0:
                polyak_update(
                    self._twin.critic.leaves(), self._twin.critic_target.leaves(), self.tau
                )
        self._n_updates += gradient_steps

        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
        means = th.stack(stats).mean(dim=0).tolist()
        names = ["ent_coef", "actor_loss", "critic_loss"]
        if self.ent_coef_optimizer is not None:
            names.append("ent_coef_loss")
        for name, values in zip(names, means, strict=True):
            for network, value in zip(("pop", "ind"), values, strict=True):
                self.logger.record(f"train/{network}/{name}", value)

    def _twin_step(self, pop: ReplayBufferSamples, ind: ReplayBufferSamples) -> th.Tensor:
        """One SAC gradient step of both networks, each on its own batch.

        Returns the (ent_coef, actor_loss, critic_loss[, ent_coef_loss]) of both networks,
        shape (3 or 4, 2).
        """

        def stacked(name: str) -> th.Tensor:
            return th.stack([getattr(pop, name), getattr(ind, name)])

        obs, actions, next_obs = (
            stacked("observations"),
            stacked("actions"),
            stacked("next_observations"),
        )
        discounts = self.gamma if pop.discounts is None else stacked("discounts")
        # draw the noise in the order two SB3 SAC steps (pop, then ind) would draw it
        noise = [th.empty(actions.shape[1:], device=self.device).normal_() for _ in range(4)]
        noise_pi, noise_next = th.stack(noise[0::2]), th.stack(noise[1::2])
        twin = self._twin

        actions_pi, log_prob = twin.action_log_prob(obs, noise_pi)
        if self.ent_coef_optimizer is not None and self.log_ent_coef is not None:
            ent_coef = th.exp(self.log_ent_coef.detach())
            assert isinstance(self.target_entropy, float)
            ent_coef_loss = -self.log_ent_coef * (log_prob + self.target_entropy).detach().mean(
                dim=1
            )
            self.ent_coef_optimizer.zero_grad()
            ent_coef_loss.sum().backward()
            self.ent_coef_optimizer.step()
        else:
            ent_coef = self.ent_coef_tensor.expand(2)
        alpha = ent_coef.view(2, 1)

        with th.no_grad():
            next_actions, next_log_prob = twin.action_log_prob(next_obs, noise_next)
            next_q = twin.critic_target(next_obs, next_actions).min(dim=1).values
            next_q = next_q - (alpha * next_log_prob).unsqueeze(-1)
            target_q = stacked("rewards") + (1 - stacked("dones")) * discounts * next_q

        current_q = twin.critic(obs, actions)
        critic_loss = 0.5 * ((current_q - target_q.unsqueeze(1)) ** 2).mean(dim=(2, 3)).sum(dim=1)
        self.critic_optimizer.zero_grad()
        critic_loss.sum().backward()
        self.critic_optimizer.step()

        # the updated critic, as in SB3; detached: the actor loss needs no critic gradients
        q_pi = twin.critic(obs, actions_pi, detach=True).min(dim=1).values.squeeze(-1)
        actor_loss = (alpha * log_prob - q_pi).mean(dim=1)
        self.actor_optimizer.zero_grad()
        actor_loss.sum().backward()
        self.actor_optimizer.step()

        stats = [ent_coef, actor_loss.detach(), critic_loss.detach()]
        if self.ent_coef_optimizer is not None:
            stats.append(ent_coef_loss.detach())
        return th.stack(stats)

    def predict(
        self,
        observation: np.ndarray | dict[str, np.ndarray],
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = False,
        network: Network = "individual",
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...] | None]:
        """SB3's ``predict`` with ``network="individual"`` (pi_ind) or ``"population"`` (pi_pop)."""
        if network == "individual":
            policy = self.policy
        elif network == "population":
            policy = self.pop_policy
        else:
            raise ValueError(f"network={network!r}; allowed: 'individual', 'population'")
        return policy.predict(observation, state, episode_start, deterministic)

    def learn(
        self: SelfDualSAC,
        total_timesteps: int,
        callback: MaybeCallback = None,
        log_interval: int = 4,
        tb_log_name: str = "DualSAC",
        reset_num_timesteps: bool = True,
        progress_bar: bool = False,
    ) -> SelfDualSAC:
        return super().learn(
            total_timesteps=total_timesteps,
            callback=callback,
            log_interval=log_interval,
            tb_log_name=tb_log_name,
            reset_num_timesteps=reset_num_timesteps,
            progress_bar=progress_bar,
        )

    def _buffers(self) -> dict[str, ReplayBuffer]:
        assert self.replay_buffer is not None and self.pop_replay_buffer is not None
        return {"pop": self.pop_replay_buffer, "ind": self.replay_buffer}

    def save_replay_buffers(
        self, directory: str | Path, log_directory: str | Path | None = None
    ) -> Path:
        """Save D_pop and D_ind: the rows added since the last save, and a manifest.

        The new rows of each buffer go as one chunk file into ``log_directory/pop`` and
        ``log_directory/ind`` (default ``directory/replay``); ``directory/replay_buffers.json``
        lists the chunks that hold each buffer (see :mod:`cpgquad.agents.buffers`). Saving
        into the same ``log_directory`` again writes only what is new, so the cost of a save
        does not grow with the buffers. Chunks the new manifest no longer lists are not
        deleted here (an older manifest may still need them): see
        :func:`~cpgquad.agents.buffers.prune_log`. Returns the manifest's path.
        """
        directory = Path(directory)
        log_directory = Path(log_directory) if log_directory else directory / "replay"
        states = {}
        for name, buffer in self._buffers().items():
            folder = (log_directory / name).resolve()
            log = self._replay_logs.get(name)
            if log is None or log.directory != folder:
                log = self._replay_logs[name] = ReplayLog(folder)
            states[name] = log.sync(buffer)
        return write_manifest(directory / REPLAY_MANIFEST, states)

    def load_replay_buffers(self, directory: str | Path) -> None:
        """Restore D_pop and D_ind from the manifest :meth:`save_replay_buffers` wrote there."""
        states = read_manifest(Path(directory) / REPLAY_MANIFEST)
        for name, buffer in self._buffers().items():
            if name not in states:
                raise ConfigError(f"{Path(directory) / REPLAY_MANIFEST} lists no {name!r} buffer")
            restore_buffer(buffer, states[name], name=f"{name} buffer")
            log = log_after_restore(states[name])
            if log is None:
                self._replay_logs.pop(name, None)
            else:
                self._replay_logs[name] = log

    @classmethod
    def load(  # type: ignore[override]
        cls: type[SelfDualSAC],
        path: str | Path,
        env: GymEnv | None = None,
        device: th.device | str = "auto",
        trust: bool = False,
        **kwargs: Any,
    ) -> SelfDualSAC:
        """Load a DualSAC zip without unpickling anything from it (see
        :mod:`cpgquad.agents.safe_load`).

        A zip with pickled entries that cannot be rebuilt from plain data is refused unless
        ``trust=True``; a missing, broken or plain-SAC zip raises
        :class:`~cpgquad.agents.safe_load.ModelFileError` naming the file. ``kwargs`` are
        SB3's (``train_freq`` too: SB3 pickles it, so pass the config's to continue training).
        """
        objects = load_options(
            path, env, trust, kwargs.get("train_freq", 1), required=("policy", "pop_policy")
        )
        return load_checked(super(), path, env=env, device=device, custom_objects=objects, **kwargs)

    def save_replay_buffer(self, path: str | Path | io.BufferedIOBase) -> None:
        """SB3's call (``CheckpointCallback(save_replay_buffer=True)``, rl-zoo): both D_ind and
        D_pop, written as :meth:`save_replay_buffers` does into the folder ``path``."""
        self.save_replay_buffers(_buffer_folder(path, mkdir=True))

    def load_replay_buffer(
        self, path: str | Path | io.BufferedIOBase, truncate_last_traj: bool = True
    ) -> None:
        """Restore D_ind and D_pop from a folder written by :meth:`save_replay_buffer`.

        ``truncate_last_traj`` is SB3's option for HER buffers; DualSAC's buffers are plain
        ``ReplayBuffer``s, so it has nothing to do.
        """
        self.load_replay_buffers(_buffer_folder(path, mkdir=False))

    def get_parameters(self) -> dict[str, dict]:
        # the modules' parameters are views of the stacked tensors; clone them so that each
        # network's file holds that network only
        return {
            name: {
                key: value.clone() if name.endswith("policy") else value
                for key, value in state.items()
            }
            for name, state in super().get_parameters().items()
        }

    def _excluded_save_params(self) -> list[str]:
        return [
            *super()._excluded_save_params(),
            "actor",
            "critic",
            "critic_target",
            "pop_replay_buffer",
            "_twin",
            "_replay_logs",
        ]

    def _get_torch_save_params(self) -> tuple[list[str], list[str]]:
        state_dicts = ["policy", "pop_policy", "actor_optimizer", "critic_optimizer"]
        if self.ent_coef_optimizer is not None:
            state_dicts.append("ent_coef_optimizer")
            return state_dicts, ["log_ent_coef"]
        return state_dicts, ["ent_coef_tensor"]


def _buffer_folder(path: str | Path | io.BufferedIOBase, mkdir: bool) -> Path:
    """The folder of both buffers; a file object cannot hold two, so it is refused."""
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(
            f"DualSAC keeps two replay buffers (D_ind and D_pop) and writes them into a folder; "
            f"give a path, not {type(path).__name__}"
        )
    folder = Path(path)
    if mkdir:
        folder.mkdir(parents=True, exist_ok=True)
    elif not folder.is_dir():
        raise FileNotFoundError(
            f"{folder} is not a DualSAC replay-buffer folder (save_replay_buffer writes one)"
        )
    return folder

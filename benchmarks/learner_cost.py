"""Learner cost: wall time per env step of DualSAC / SB3 SAC, side by side in one process.

Same env (the CPG env, nominal body), same networks (MorphologyPolicy, net_arch 256 x 256),
batch 256, one gradient step per env step. After a warm-up that fills the buffers, the two
learners take turns in short rounds (order alternating); the ratio is the median over rounds
of DualSAC's time / the baseline's, so that load from other processes on a shared machine
hits both alike. DualSAC uses torch's fused Adam kernel; for comparison the
benchmark also times SB3 SAC with ``optimizer_kwargs={"fused": True}`` ("SAC+fused").

It then compares DualSAC's time per gradient step (``DualSAC.train``: replay sampling and the
twin update of both networks) with its compute floor: the same stacked tensor ops (forward,
backward and fused Adam of both networks' actor, twin critics and entropy coefficient, the
Polyak update) written flat on plain tensors of the same shapes and timed alone on fixed
batches in the same process, in alternating rounds. Prints the ratio to plain SB3 SAC last.

torch runs on one intra-op thread by default: on a shared 2-core machine more threads mostly
wait for each other (``--threads 0`` keeps torch's default).

    python benchmarks/learner_cost.py [--steps 25] [--rounds 16] [--threads 1]
"""

from __future__ import annotations

import argparse
import itertools
import statistics
import time

import gymnasium as gym
import torch as th
from stable_baselines3 import SAC
from stable_baselines3.common.base_class import BaseAlgorithm

from cpgquad import CPG_ENV_ID
from cpgquad.agents import DualSAC, MorphologyPolicy
from cpgquad.observation import MORPHOLOGY_SLICE

K = 2  # stacked networks: population and individual


class FloorUpdate:
    """The SAC update of K stacked networks as bare tensor ops: DualSAC's compute floor."""

    def __init__(self, obs_dim: int, act_dim: int, hidden: list[int], batch: int) -> None:
        xi_dim = MORPHOLOGY_SLICE.stop - MORPHOLOGY_SLICE.start
        self.e_dim, features = obs_dim - xi_dim, obs_dim - xi_dim + (obs_dim - xi_dim) // 2

        def layers(sizes: list[int]) -> list[list[th.Tensor]]:
            return [
                [(th.randn(K, i, o) / i**0.5).requires_grad_(), th.zeros(K, 1, o).requires_grad_()]
                for i, o in itertools.pairwise(sizes)
            ]

        encoder = [xi_dim, (obs_dim - xi_dim) // 2]
        self.actor = {
            "enc": layers(encoder),
            "latent": layers([features, *hidden]),
            "mu": layers([hidden[-1], act_dim]),
            "log_std": layers([hidden[-1], act_dim]),
        }
        self.critic = {"enc": layers(encoder)} | {
            f"q{k}": layers([features + act_dim, *hidden, 1]) for k in range(2)
        }
        self.target = {k: [[t.detach().clone() for t in layer] for layer in v]
                       for k, v in self.critic.items()}  # fmt: skip
        self.log_alpha = th.zeros(K, requires_grad=True)
        self.optimizers = [
            th.optim.Adam(self._flat(net), lr=3e-4, fused=True) for net in (self.actor, self.critic)
        ]
        self.alpha_optimizer = th.optim.Adam([self.log_alpha], lr=3e-4)
        self.batch = [
            th.randn(K, batch, obs_dim),
            th.rand(K, batch, act_dim) * 2 - 1,
            th.randn(K, batch, 1),
            th.zeros(K, batch, 1),
            th.randn(K, batch, obs_dim),
        ]
        self.target_entropy = -float(act_dim)

    @staticmethod
    def _flat(net: dict) -> list[th.Tensor]:
        return [t for layers in net.values() for layer in layers for t in layer]

    @staticmethod
    def _mlp(layers: list[list[th.Tensor]], x: th.Tensor, detach: bool = False) -> th.Tensor:
        for index, (weight, bias) in enumerate(layers):
            if detach:
                weight, bias = weight.detach(), bias.detach()
            x = th.baddbmm(bias, x, weight)
            if index < len(layers) - 1:
                x = th.relu(x)
        return x

    def _features(self, net: dict, obs: th.Tensor, detach: bool = False) -> th.Tensor:
        xi = th.relu(self._mlp(net["enc"], obs[..., self.e_dim :], detach))
        return th.cat([obs[..., : self.e_dim], xi], dim=-1)

    def _act(self, obs: th.Tensor) -> tuple[th.Tensor, th.Tensor]:
        latent = th.relu(self._mlp(self.actor["latent"], self._features(self.actor, obs)))
        mean = self._mlp(self.actor["mu"], latent)
        log_std = self._mlp(self.actor["log_std"], latent).clamp(-20, 2)
        noise = th.randn_like(mean)
        actions = th.tanh(mean + noise * log_std.exp())
        log_prob = (-0.5 * noise**2 - log_std - 0.9189385332046727).sum(-1)
        return actions, log_prob - th.log(1 - actions**2 + 1e-6).sum(-1)

    def _q(self, net: dict, obs: th.Tensor, actions: th.Tensor, detach: bool = False):
        x = th.cat([self._features(net, obs, detach), actions], dim=-1)
        return th.stack([self._mlp(net[f"q{k}"], x, detach) for k in range(2)], dim=1)

    def step(self) -> None:
        obs, actions, rewards, dones, next_obs = self.batch
        actions_pi, log_prob = self._act(obs)
        alpha_loss = -(self.log_alpha * (log_prob + self.target_entropy).detach().mean(1)).sum()
        self.alpha_optimizer.zero_grad()
        alpha_loss.backward()
        self.alpha_optimizer.step()
        alpha = self.log_alpha.detach().exp().view(K, 1)
        with th.no_grad():
            next_actions, next_log_prob = self._act(next_obs)
            next_q = self._q(self.target, next_obs, next_actions).min(dim=1).values
            target_q = rewards + (1 - dones) * 0.99 * (next_q - (alpha * next_log_prob)[..., None])
        critic_loss = 0.5 * ((self._q(self.critic, obs, actions) - target_q[:, None]) ** 2)
        critic_optimizer, actor_optimizer = self.optimizers[1], self.optimizers[0]
        critic_optimizer.zero_grad()
        critic_loss.mean(dim=(2, 3)).sum().backward()
        critic_optimizer.step()
        q_pi = self._q(self.critic, obs, actions_pi, detach=True).min(dim=1).values.squeeze(-1)
        actor_optimizer.zero_grad()
        (alpha * log_prob - q_pi).mean(dim=1).sum().backward()
        actor_optimizer.step()
        with th.no_grad():
            th._foreach_lerp_(self._flat(self.target), self._flat(self.critic), 0.005)


def _learner(
    cls: type[BaseAlgorithm], batch_size: int, seed: int, optimizer_kwargs: dict | None = None
) -> BaseAlgorithm:
    return cls(
        MorphologyPolicy,
        gym.make(CPG_ENV_ID),
        buffer_size=20_000,
        batch_size=batch_size,
        learning_starts=batch_size,
        train_freq=1,
        gradient_steps=1,
        policy_kwargs={"net_arch": [256, 256], "optimizer_kwargs": optimizer_kwargs or {}},
        seed=seed,
        device="cpu",
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=25, help="env steps per learner per round")
    parser.add_argument("--rounds", type=int, default=16)
    parser.add_argument("--batch-size", type=int, default=256)
    parser.add_argument("--threads", type=int, default=1, help="torch threads (0: default)")
    args = parser.parse_args()
    if args.threads > 0:
        th.set_num_threads(args.threads)

    learners = {
        "SAC": _learner(SAC, args.batch_size, seed=0),
        "SAC+fused": _learner(SAC, args.batch_size, seed=0, optimizer_kwargs={"fused": True}),
        "DualSAC": _learner(DualSAC, args.batch_size, seed=0),
    }
    for model in learners.values():  # fill the buffers past learning_starts, untimed
        model.learn(args.batch_size + 50)
    seconds: dict[str, list[float]] = {name: [] for name in learners}
    for round_ in range(args.rounds):
        order = list(learners) if round_ % 2 == 0 else list(reversed(learners))
        for name in order:
            start = time.perf_counter()
            learners[name].learn(args.steps, reset_num_timesteps=False)
            seconds[name].append(time.perf_counter() - start)
    print(f"torch threads: {th.get_num_threads()}, {args.rounds} rounds of {args.steps} env steps")
    for name, times in seconds.items():
        median_ms = 1e3 * statistics.median(times) / args.steps
        print(f"{name:9s} {median_ms:7.2f} ms per env step (median round, incl. one gradient step)")
    # per-round ratios of neighbouring runs, then the median: robust to load from other jobs
    dual = learners["DualSAC"]
    floor = FloorUpdate(
        dual.observation_space.shape[0], dual.action_space.shape[0], [256, 256], args.batch_size
    )
    grad_seconds: dict[str, list[float]] = {"DualSAC.train": [], "floor": []}
    steps = {"DualSAC.train": lambda: dual.train(1, batch_size=args.batch_size),
             "floor": floor.step}  # fmt: skip
    for step in steps.values():
        step()  # warm-up
    for round_ in range(args.rounds):
        for name in list(steps) if round_ % 2 == 0 else list(reversed(steps)):
            start = time.perf_counter()
            for _ in range(args.steps):
                steps[name]()
            grad_seconds[name].append(time.perf_counter() - start)
    for name, times in grad_seconds.items():
        median_ms = 1e3 * statistics.median(times) / args.steps
        print(f"{name:13s} {median_ms:7.2f} ms per gradient step of both networks")
    floor_ratio = statistics.median(
        d / f for d, f in zip(grad_seconds["DualSAC.train"], grad_seconds["floor"], strict=True)
    )
    print(f"DualSAC gradient step / its stacked tensor ops alone: {floor_ratio:.2f}")
    for baseline in ("SAC+fused", "SAC"):
        ratio = statistics.median(
            d / b for d, b in zip(seconds["DualSAC"], seconds[baseline], strict=True)
        )
        print(f"DualSAC / {baseline} cost per env step: {ratio:.2f}")


if __name__ == "__main__":
    main()

"""Learner cost: wall time per env step of DualSAC / SB3 SAC, side by side in one process.

Same env (the CPG env, nominal body), same networks (MorphologyPolicy, net_arch 256 x 256),
batch 256, one gradient step per env step. After a warm-up that fills the buffers, the two
learners take turns in short rounds (order alternating); the ratio is the median over rounds
of DualSAC's time / the baseline's, so that load from other processes on a shared machine
hits both alike. DualSAC uses torch's fused Adam kernel; for comparison the
benchmark also times SB3 SAC with ``optimizer_kwargs={"fused": True}`` ("SAC+fused"). Prints
the ratio to plain SB3 SAC last.

torch runs on one intra-op thread by default: on a shared 2-core machine more threads mostly
wait for each other (``--threads 0`` keeps torch's default).

    python benchmarks/learner_cost.py [--steps 25] [--rounds 16] [--threads 1]
"""

from __future__ import annotations

import argparse
import statistics
import time

import gymnasium as gym
import torch as th
from stable_baselines3 import SAC
from stable_baselines3.common.base_class import BaseAlgorithm

from cpgquad import CPG_ENV_ID
from cpgquad.agents import DualSAC, MorphologyPolicy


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
    for baseline in ("SAC+fused", "SAC"):
        ratio = statistics.median(
            d / b for d, b in zip(seconds["DualSAC"], seconds[baseline], strict=True)
        )
        print(f"DualSAC / {baseline} cost per env step: {ratio:.2f}")


if __name__ == "__main__":
    main()

"""Candidate-evaluation throughput against raw PyBullet, side by side in one process.

The evaluator rolls out a batch of candidate bodies over ``--workers`` processes, as the
search does: with a pi_pop snapshot (:class:`~cpgquad.rollouts.ActorPolicy` of an untrained
DualSAC, 256 x 256), which each worker holds and runs itself. For context it also runs a fixed
trot given as a plain function, which the evaluator keeps in this process and so exchanges
actions and observations with the workers every RL step. Each simulation rate (mini-steps
per second, summed over all candidates) is divided by the raw PyBullet rate of one process
(``benchmarks.env_throughput.raw_rate``, in mini-steps of ``sim.substeps`` physics steps)
times the number of workers, measured in the same run. As context it also prints pi_pop's rate
against the env's own floor (servo command + raw stepping + the state reads the observation
needs, ``benchmarks.env_throughput``) times the workers: the share lost to running the search
rather than to the env's necessary work.

    python -m benchmarks.search_throughput [--workers 2] [--candidates 30] [--horizon 20]

The last line is the pi_pop ratio (median over interleaved rounds).
"""

from __future__ import annotations

import argparse
import statistics
import time

import gymnasium as gym
import numpy as np
import torch as th

import cpgquad
from benchmarks.env_throughput import raw_rate
from cpgquad.agents import DualSAC, MorphologyPolicy
from cpgquad.gaits import CLASSICAL_GAITS
from cpgquad.rollouts import ActorPolicy, CandidateEvaluator


def trot(obs: np.ndarray) -> np.ndarray:
    return np.tile(CLASSICAL_GAITS["trot"], (len(obs), 1)).astype(np.float32)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--candidates", type=int, default=30)
    parser.add_argument("--horizon", type=int, default=20, help="RL steps per rollout")
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    bodies = [cpgquad.MorphologyBounds().sample(rng) for _ in range(args.candidates)]
    robot, sim = cpgquad.RobotSpec(), cpgquad.envs.SimParams()
    steps_per_cycle = cpgquad.CPGParams().steps_per_cycle
    targets = np.tile(cpgquad.CPG().cycle(CLASSICAL_GAITS["trot"]), (args.horizon * 4, 1))

    th.set_num_threads(1)
    agent = DualSAC(MorphologyPolicy, gym.make(cpgquad.CPG_ENV_ID), device="cpu", seed=0)
    policies = {
        "trot (per-step trips)": trot,
        "pi_pop (in the workers)": ActorPolicy(agent.pop_policy),
    }
    ratios: dict[str, list[float]] = {name: [] for name in policies}
    floor_ratios: list[float] = []
    with CandidateEvaluator(horizon=args.horizon, workers=args.workers) as evaluator:
        for policy in policies.values():  # start the workers, hand them pi_pop
            evaluator.evaluate(policy, bodies[: max(args.workers, 1)])
        for round_index in range(args.rounds):
            for name, policy in policies.items():
                start = time.perf_counter()
                results = evaluator.evaluate(policy, bodies)
                elapsed = time.perf_counter() - start
                sim_steps = sum(r.steps for r in results) * steps_per_cycle
                raw = raw_rate(targets, robot, sim, read_state=False)
                ratios[name].append(sim_steps / elapsed / (raw * max(args.workers, 1)))
                print(
                    f"round {round_index} {name}: evaluation {sim_steps / elapsed:9.0f} sim "
                    f"steps/s with {args.workers} workers | raw PyBullet {raw:9.0f} steps/s "
                    "(1 process)"
                )
            # the policy run last is pi_pop
            floor = raw_rate(targets, robot, sim, read_state=True)
            floor_ratios.append(sim_steps / elapsed / (floor * max(args.workers, 1)))
    print(
        "context, pi_pop: evaluation sim steps/s / (env floor: servo + raw + state reads, x "
        f"workers) = {statistics.median(floor_ratios):.3f}"
    )
    for name, values in ratios.items():
        print(
            f"{name}: evaluation sim steps/s / (raw PyBullet steps/s x workers) = "
            f"{statistics.median(values):.3f}"
        )


if __name__ == "__main__":
    main()

"""The GP's share of a BO search: bayes_opt's proposals against the rollouts they plan.

For each documented profile (``quick``: 10 random + 10 GP-UCB steps, rollouts of 2400 physics
steps, i.e. its 40 RL steps of the 4 Hz ``cpg=mg90s``, here 100 steps of the default 10 Hz CPG;
``paper``: 30 + 30, 1000-step rollouts; both in pairs over 2 workers), the benchmark runs the
real :class:`~cpgquad.search.bo.BayesianSearcher` search loop (ask/tell, its Optuna journal)
on a cheap stand-in fitness and times the searcher's own work, then times the rollouts the
search would run: its batches (the random ones at once, then the GP-UCB pairs) evaluated with
an untrained pi_pop snapshot over ``--workers`` processes for ``--horizon`` steps, scaled to
the profile's horizon. Both are measured in this process, side by side.

    python -m benchmarks.gp_cost [--horizon 20] [--workers 2] [--profiles quick paper]

The last line is the largest GP share of a search over the profiles (target <= 0.10).
"""

from __future__ import annotations

import argparse
import tempfile
import time

import gymnasium as gym
import numpy as np
import torch as th

from cpgquad import CPG_ENV_ID, MorphologyBounds
from cpgquad.agents import DualSAC, MorphologyPolicy
from cpgquad.rollouts import ActorPolicy, CandidateEvaluator, Evaluation
from cpgquad.search import create_searcher

PROFILES = {"quick": (10, 10, 100), "paper": (30, 30, 1000)}  # random, GP-UCB, horizon
OPTIMUM = np.array([0.9, 1.1, 0.85, 1.0, 1.15, 0.95])


def proposal_seconds(random_steps: int, bo_steps: int) -> tuple[float, list[int]]:
    """Time of the searcher's own work over one search, and the sizes of its batches."""
    searcher = create_searcher(
        "bo", MorphologyBounds(), seed=0, random_steps=random_steps, bo_steps=bo_steps
    )
    batches = []
    with tempfile.TemporaryDirectory() as tmp:
        searcher.bind(tmp)
        start = time.perf_counter()
        searcher.begin(0)
        while candidates := searcher.ask():
            batches.append(len(candidates))
            fitness = [-float(((m.to_array() - OPTIMUM) ** 2).sum()) for m in candidates]
            searcher.tell(candidates, [Evaluation(f, f, 0.0, 0.0, 1, False) for f in fitness])
        searcher.best()
        return time.perf_counter() - start, batches


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--horizon", type=int, default=20, help="RL steps timed per rollout")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--profiles", nargs="+", choices=sorted(PROFILES), default=list(PROFILES))
    args = parser.parse_args()
    th.set_num_threads(1)
    agent = DualSAC(MorphologyPolicy, gym.make(CPG_ENV_ID), device="cpu", seed=0)
    pi_pop = ActorPolicy(agent.pop_policy)
    rng = np.random.default_rng(0)
    shares = {}
    with CandidateEvaluator(horizon=args.horizon, workers=args.workers) as evaluator:
        evaluator.evaluate(pi_pop, [MorphologyBounds().sample(rng) for _ in range(2)])  # start
        for name in args.profiles:
            random_steps, bo_steps, horizon = PROFILES[name]
            gp, batches = proposal_seconds(random_steps, bo_steps)
            rollouts = 0.0
            for size in sorted(set(batches)):
                bodies = [MorphologyBounds().sample(rng) for _ in range(size)]
                start = time.perf_counter()
                results = evaluator.evaluate(pi_pop, bodies)
                elapsed = time.perf_counter() - start
                steps = max(r.steps for r in results)  # a batch lasts as long as its longest
                rollouts += batches.count(size) * elapsed * horizon / steps
            shares[name] = gp / (gp + rollouts)
            print(
                f"{name}: {random_steps} random + {bo_steps} GP-UCB, horizon {horizon}: "
                f"searcher {gp:6.2f} s ({gp / max(1, len(batches) - 1):.3f} s per batch), "
                f"rollouts {rollouts:7.2f} s (scaled from {args.horizon} steps) -> GP share "
                f"{shares[name]:.3f}"
            )
    worst = max(shares, key=shares.get)
    print(f"largest GP share of a search ({worst}): {shares[worst]:.3f}")


if __name__ == "__main__":
    main()

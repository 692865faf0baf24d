"""The GP's share of a BO search, and what the acquisition settings do to the search's quality.

For each documented profile (``quick``: 10 random + 10 GP-UCB steps, rollouts of 2400 physics
steps, i.e. its 40 RL steps of the 4 Hz ``cpg=mg90s``, here 100 steps of the default 10 Hz CPG;
``paper``: 30 + 30, 1000-step rollouts; both in pairs over 2 workers), the benchmark runs the
real :class:`~cpgquad.search.bo.BayesianSearcher` search loop (ask/tell, its Optuna journal)
and times the searcher's own work, then times the rollouts the search would run: its batches
(the random ones at once, then the GP-UCB pairs) evaluated with an untrained pi_pop snapshot
over ``--workers`` processes for ``--horizon`` steps, scaled to the profile's horizon. Both
are measured in this process, side by side.

Two settings of the acquisition's optimiser (``optimizer.acquisition_samples`` /
``acquisition_restarts``, bayes_opt's ``n_random`` / ``n_smart``) are compared: bayes_opt's
defaults (10000, 10) and the configured ones. The stand-in fitness is the Hartmann-6 test
function (maximum 3.32237) on the morphology bounds mapped to [0, 1]^6; the quality of a
search is its regret, 3.32237 - the best fitness it found, averaged over ``--seeds`` seeds
(each seed runs the same random phase under both settings).

    python -m benchmarks.gp_cost [--horizon 20] [--workers 2] [--seeds 10] [--profiles ...]

The searcher's time is the mean over those seeded searches, the rollouts' time is measured once
per profile (their batches do not depend on the settings). The last line is the largest GP
share of a search over the profiles with the configured settings (target <= 0.10).
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
import warnings

import gymnasium as gym
import numpy as np
import torch as th

from cpgquad import CPG_ENV_ID, MorphologyBounds
from cpgquad.agents import DualSAC, MorphologyPolicy
from cpgquad.morphology import Morphology
from cpgquad.rollouts import ActorPolicy, CandidateEvaluator, Evaluation
from cpgquad.search import create_searcher
from cpgquad.search.bo import BOConfig

PROFILES = {"quick": (10, 10, 100), "paper": (30, 30, 1000)}  # random, GP-UCB, horizon
SETTINGS = {
    "bayes_opt defaults (10000, 10)": (10_000, 10),
    f"configured ({BOConfig.acquisition_samples}, {BOConfig.acquisition_restarts})": (
        BOConfig.acquisition_samples,
        BOConfig.acquisition_restarts,
    ),
}
# Hartmann-6 (Dixon and Szego 1978): the usual 6-D test function of Bayesian optimisation.
HARTMANN_MAX = 3.32237
_ALPHA = np.array([1.0, 1.2, 3.0, 3.2])
_A = np.array(
    [
        [10, 3, 17, 3.5, 1.7, 8],
        [0.05, 10, 17, 0.1, 8, 14],
        [3, 3.5, 1.7, 10, 17, 8],
        [17, 8, 0.05, 10, 0.1, 14],
    ]
)
_P = 1e-4 * np.array(
    [
        [1312, 1696, 5569, 124, 8283, 5886],
        [2329, 4135, 8307, 3736, 1004, 9991],
        [2348, 1451, 3522, 2883, 3047, 6650],
        [4047, 8828, 8732, 5743, 1091, 381],
    ]
)


def hartmann(body: Morphology, bounds: MorphologyBounds) -> float:
    """Hartmann-6 at the body's scale factors, mapped from ``bounds`` to the unit cube."""
    low, high = np.array(bounds.low), np.array(bounds.high)
    u = (body.to_array() - low) / (high - low)
    return float(_ALPHA @ np.exp(-(_A * (u - _P) ** 2).sum(axis=1)))


def search(
    random_steps: int, bo_steps: int, seed: int, samples: int, restarts: int
) -> tuple[float, list[int], float]:
    """One search: the searcher's own seconds, its batch sizes and its regret."""
    bounds = MorphologyBounds()
    searcher = create_searcher(
        "bo",
        bounds,
        seed=seed,
        random_steps=random_steps,
        bo_steps=bo_steps,
        acquisition_samples=samples,
        acquisition_restarts=restarts,
    )
    batches = []
    with tempfile.TemporaryDirectory() as tmp:
        searcher.bind(tmp)
        start = time.perf_counter()
        searcher.begin(0)
        while candidates := searcher.ask():
            batches.append(len(candidates))
            fitness = [hartmann(m, bounds) for m in candidates]
            searcher.tell(candidates, [Evaluation(f, f, 0.0, 0.0, 1, False) for f in fitness])
        searcher.best()
        seconds = time.perf_counter() - start
    best = max(e.fitness for e in searcher.evaluations)
    return seconds, batches, HARTMANN_MAX - best


def rollout_seconds(
    evaluator: CandidateEvaluator, pi_pop: ActorPolicy, batches: list[int], horizon: int, rng
) -> float:
    """Wall time of the search's batches of rollouts, scaled from the evaluator's horizon."""
    total = 0.0
    for size in sorted(set(batches)):
        bodies = [MorphologyBounds().sample(rng) for _ in range(size)]
        start = time.perf_counter()
        results = evaluator.evaluate(pi_pop, bodies)
        elapsed = time.perf_counter() - start
        steps = max(r.steps for r in results)  # a batch lasts as long as its longest
        total += batches.count(size) * elapsed * horizon / steps
    return total


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--horizon", type=int, default=20, help="RL steps timed per rollout")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--seeds", type=int, default=10, help="seeded searches per setting")
    parser.add_argument("--profiles", nargs="+", choices=sorted(PROFILES), default=list(PROFILES))
    args = parser.parse_args()
    th.set_num_threads(1)
    warnings.filterwarnings("ignore", module="sklearn")  # hyperparameters at their bounds
    configured = list(SETTINGS)[-1]
    search(2, 2, 0, *SETTINGS[configured])  # imports bayes_opt and scikit-learn (seconds)

    agent = DualSAC(MorphologyPolicy, gym.make(CPG_ENV_ID), device="cpu", seed=0)
    pi_pop = ActorPolicy(agent.pop_policy)
    rng = np.random.default_rng(0)
    shares = {}
    with CandidateEvaluator(horizon=args.horizon, workers=args.workers) as evaluator:
        evaluator.evaluate(pi_pop, [MorphologyBounds().sample(rng) for _ in range(2)])  # start
        for name in args.profiles:
            random_steps, bo_steps, horizon = PROFILES[name]
            rollouts, regrets = None, {}
            for label, (samples, restarts) in SETTINGS.items():
                runs = [
                    search(random_steps, bo_steps, seed, samples, restarts)
                    for seed in range(args.seeds)
                ]
                batches = runs[0][1]  # the same for every seed and setting
                if rollouts is None:
                    rollouts = rollout_seconds(evaluator, pi_pop, batches, horizon, rng)
                gp = statistics.mean(seconds for seconds, _, _ in runs)
                regrets[label] = [regret for _, _, regret in runs]
                shares[name, label] = gp / (gp + rollouts)
                print(
                    f"{name}, {label}: Hartmann-6 regret mean "
                    f"{statistics.mean(regrets[label]):.3f} (median "
                    f"{statistics.median(regrets[label]):.3f}) over {args.seeds} seeds; "
                    f"{random_steps} random + {bo_steps} GP-UCB: searcher {gp:5.2f} s "
                    f"({gp / max(1, len(batches) - 1):.3f} s per batch), rollouts of horizon "
                    f"{horizon} {rollouts:6.1f} s (scaled from {args.horizon} steps) -> GP share "
                    f"{shares[name, label]:.3f}"
                )
            old, new = regrets.values()
            change = [b - a for a, b in zip(old, new, strict=True)]  # paired: same random phase
            error = statistics.stdev(change) / len(change) ** 0.5 if len(change) > 1 else 0.0
            print(
                f"{name}: regret configured - defaults, paired by seed: "
                f"{statistics.mean(change):+.3f} +- {error:.3f} (standard error)"
            )
    worst = max(args.profiles, key=lambda name: shares[name, configured])
    print(f"largest GP share of a search, {configured} ({worst}): {shares[worst, configured]:.3f}")


if __name__ == "__main__":
    main()

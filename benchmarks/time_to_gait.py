"""Time to gait: DualSAC vs the PSO gait search, wall time to the best classical gait's distance.

On the nominal body, side by side in one process: DualSAC (the default ``agent=dual_sac``)
trains and its learned gait is scored every ``--every`` RL steps; the PSO gait search
(``--particles`` x ``--iterations``, uniform start: a swarm seeded with the classical gaits
would start at the target; one core like DualSAC unless ``--workers``) has its best
gait so far scored after every generation. Both are scored under the evaluation protocol
(mean distance over 5 rollout seeds that neither training nor the search used), and so is
the target, the best of walk, trot and pace; scoring pauses the clock. A method that does not
reach the target within its budget reports its whole budget's time, marked ``not reached``,
and the ratio becomes a bound (``>=`` if DualSAC did not reach it).

    python benchmarks/time_to_gait.py [--cpg mg90s] [--budget 20000] [--every 1000]

Prints the ratio DualSAC / PSO last (below 1: the learner is faster).
"""

from __future__ import annotations

import argparse
import time

import optuna
import torch as th
from hydra import compose, initialize_config_module
from omegaconf import OmegaConf

from cpgquad.config import env_kwargs_from_config, register_all
from cpgquad.gaits import CLASSICAL_GAITS
from cpgquad.gaits.search import PSOTrial, pso_gait_search, score_gait
from cpgquad.rollouts import CandidateEvaluator, EvaluationProtocol
from cpgquad.training import learning_curve


def _setup(agent: str, cpg: str) -> tuple[object, dict]:
    register_all()
    with initialize_config_module("cpgquad.conf", version_base="1.3"):
        cfg = compose("train", overrides=[f"agent={agent}", f"cpg={cpg}"])
    return OmegaConf.to_object(cfg.agent), env_kwargs_from_config(cfg)[1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--agent", default="dual_sac", help="agent config (default: dual_sac)")
    parser.add_argument("--cpg", default="mg90s", help="cpg config (mg90s: the robot's servos)")
    parser.add_argument("--steps", type=int, default=100, help="RL steps per scoring rollout")
    parser.add_argument("--budget", type=int, default=20_000, help="DualSAC RL steps at most")
    parser.add_argument("--every", type=int, default=1000, help="RL steps between scorings")
    parser.add_argument("--episode-steps", type=int, default=200)
    parser.add_argument("--particles", type=int, default=30)
    parser.add_argument("--iterations", type=int, default=100)
    parser.add_argument("--workers", type=int, default=0, help="PSO rollout processes")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    th.set_num_threads(1)
    optuna.logging.set_verbosity(optuna.logging.WARNING)

    agent, env_kwargs = _setup(args.agent, args.cpg)
    body = env_kwargs["morphology"]
    rollout_kwargs = {k: v for k, v in env_kwargs.items() if k != "morphology"}
    protocol = EvaluationProtocol(training_seeds=(args.seed,))
    with CandidateEvaluator(rollout_kwargs, args.steps, 1.0, workers=0) as evaluator:
        classical = {
            name: score_gait(evaluator, body, phases, protocol, args.steps).mean()
            for name, phases in CLASSICAL_GAITS.items()
        }
    best_name = max(classical, key=classical.__getitem__)
    target = classical[best_name]
    scores = ", ".join(f"{n} {d:.3f}" for n, d in classical.items())
    print(f"target: {best_name} {target:.3f} m ({scores}) over {len(protocol.seeds)} seeds")

    rows = learning_curve(
        agent, env_kwargs, args.seed, args.budget, args.every, args.episode_steps,
        args.steps, stop_at=target,
    )  # fmt: skip
    learner = rows[-1]
    learner_reached = learner["distance"] >= target
    print(
        f"DualSAC ({args.agent}): {learner['distance']:.3f} m after {learner['rl_steps']} RL "
        f"steps, {learner['wall_time_s']:.1f} s" + ("" if learner_reached else " (not reached)")
    )

    search = {"paused": 0.0, "distance": float("-inf"), "generations": 0}
    with (
        CandidateEvaluator(rollout_kwargs, args.steps, 1.0, args.workers, args.seed) as searcher,
        CandidateEvaluator(rollout_kwargs, args.steps, 1.0, workers=0) as scorer,
    ):

        def reached(best: PSOTrial) -> bool:
            paused = time.monotonic()
            summary = score_gait(scorer, body, best.phases, protocol, args.steps)
            search["distance"], search["generations"] = summary.mean(), best.generation + 1
            search["paused"] += time.monotonic() - paused
            return search["distance"] < target

        started = time.monotonic()
        pso_gait_search(
            searcher, body, args.steps, args.particles, args.iterations, args.seed + 1,
            after_generation=reached,
        )  # fmt: skip
        pso_time = time.monotonic() - started - search["paused"]
    pso_reached = search["distance"] >= target
    print(
        f"PSO ({args.particles} particles): {search['distance']:.3f} m after "
        f"{search['generations']} generations, {pso_time:.1f} s"
        + ("" if pso_reached else " (not reached)")
    )
    ratio = learner["wall_time_s"] / pso_time
    # a method that did not reach the target would have needed longer than its time
    bound = {(True, True): "", (False, True): ">= ", (True, False): "<= "}.get(
        (learner_reached, pso_reached), "unknown, neither reached it; budgets' ratio "
    )
    print(f"time to gait, DualSAC / PSO: {bound}{ratio:.3f}")


if __name__ == "__main__":
    main()

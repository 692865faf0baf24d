"""What one RL step costs at other physics steps and solver iterations, side by side in one process.

Each setting ``SxI`` is ``sim.substeps = S`` physics steps per CPG mini-step and ``I`` solver
iterations; the RL step stays one CPG cycle (N mini-steps of 1/240 s). Every setting runs the
same constant trot on the nominal body through the same rollouts (one
:class:`~cpgquad.rollouts.CandidateEvaluator` each, interleaved rounds, medians):

    python -m benchmarks.step_cost [--cpg-hz 10] [--settings 5x50 20x10] [--steps 30]

The last line is the first setting's cost per RL step divided by the default's (``sim.substeps``
and ``sim.solver_iterations`` of :class:`~cpgquad.envs.SimParams`).
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from cpgquad.cpg import CPGParams
from cpgquad.envs import SimParams
from cpgquad.gaits import CLASSICAL_GAITS
from cpgquad.gaits.search import ConstantPhases
from cpgquad.morphology import Morphology, RobotSpec
from cpgquad.rollouts import CandidateEvaluator


def parse(text: str) -> tuple[int, int]:
    """``SxI`` as (substeps, solver iterations)."""
    substeps, _, iterations = text.partition("x")
    return int(substeps), int(iterations)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cpg-hz", type=float, default=10.0, help="CPG frequency f (Hz)")
    parser.add_argument("--settings", nargs="+", default=["5x50", "20x10"], help="SxI, see above")
    parser.add_argument("--steps", type=int, default=30, help="RL steps per rollout")
    parser.add_argument("--rounds", type=int, default=3, help="interleaved measurement rounds")
    args = parser.parse_args()
    default = (SimParams().substeps, SimParams().solver_iterations)
    settings = [parse(s) for s in args.settings]
    if default not in settings:
        settings.append(default)
    phases = ConstantPhases(np.array([CLASSICAL_GAITS["trot"]]))
    times: dict[tuple[int, int], list[float]] = {s: [] for s in settings}
    sims = {(s, i): SimParams(substeps=s, solver_iterations=i) for s, i in settings}
    evaluators = {
        setting: CandidateEvaluator(
            {"sim": sim, "cpg": CPGParams(f=args.cpg_hz, dt=sim.dt), "robot": RobotSpec()},
            args.steps,
            seed=0,
        )
        for setting, sim in sims.items()
    }
    try:
        for round_index in range(args.rounds):
            for setting, evaluator in evaluators.items():
                start = time.perf_counter()
                evaluator.evaluate(phases, [Morphology.nominal()], seeds=[round_index])
                times[setting].append((time.perf_counter() - start) / args.steps)
    finally:
        for evaluator in evaluators.values():
            evaluator.close()
    cost = {s: statistics.median(t) for s, t in times.items()}
    reference = cost[default]
    for (substeps, iterations), seconds in cost.items():
        print(
            f"1/{round(1 / sims[substeps, iterations].physics_dt)} s, {iterations} it: "
            f"{1e3 * seconds:6.1f} ms per RL step "
            f"at {args.cpg_hz:g} Hz, {seconds / reference:.2f}x the default's"
        )
    first = settings[0]
    print(f"RL step cost {first[0]}x{first[1]} / default = {cost[first] / reference:.3f}")


if __name__ == "__main__":
    main()

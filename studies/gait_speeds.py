"""Nominal-body speeds of the classical gaits, in cm/s and body lengths/s.

    python studies/gait_speeds.py [--steps 100] [sim.key=value ...] [robot.key=value ...]

Each gait is one deterministic rollout of ``--steps`` RL steps (one CPG cycle each) at the
paper's CPG (10 Hz) and at ``cpg=mg90s`` (4 Hz); the speed is the distance covered over the
time the robot was up (steps / f). The paper's physical robot moves about 3.6 cm/s (§VI).
Overrides are ``group.key=value`` pairs for the ``sim`` and ``robot`` dataclasses.
"""

from __future__ import annotations

import argparse
import dataclasses

import yaml

from cpgquad.cpg import CPGParams
from cpgquad.envs import SimParams
from cpgquad.gaits import CLASSICAL_GAITS
from cpgquad.gaits.search import evaluate_gaits
from cpgquad.morphology import Morphology, RobotSpec
from cpgquad.rollouts import CandidateEvaluator

CPGS = {"paper": 10.0, "mg90s": 4.0}
"""CPG frequency f in Hz of conf/cpg/paper.yaml and conf/cpg/mg90s.yaml (R, X the same)."""


def overrides(pairs: list[str]) -> dict[str, dict]:
    """``["sim.substeps=5", ...]`` as ``{"sim": {"substeps": 5}, "robot": {}}``."""
    out: dict[str, dict] = {"sim": {}, "robot": {}}
    for pair in pairs:
        key, _, value = pair.partition("=")
        group, _, name = key.partition(".")
        if group not in out or not name or not value:
            raise SystemExit(
                f"override {pair!r}: expected sim.<key>=<value> or robot.<key>=<value>"
            )
        out[group][name] = yaml.safe_load(value)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=100, help="RL steps per rollout")
    parser.add_argument("overrides", nargs="*", help="sim.<key>=<value> | robot.<key>=<value>")
    args = parser.parse_args()
    extra = overrides(args.overrides)
    sim = dataclasses.replace(SimParams(), **extra["sim"])
    robot = dataclasses.replace(RobotSpec(), **extra["robot"])
    body = Morphology.nominal()
    print("| cpg | gait | distance (m) | steps | fell | cm/s | body lengths/s |")
    print("| --- | --- | ---: | ---: | --- | ---: | ---: |")
    for cpg_name, f in CPGS.items():
        cpg = CPGParams(f=f, dt=sim.dt)
        kwargs = {"sim": sim, "robot": robot, "cpg": cpg}
        with CandidateEvaluator(env_kwargs=kwargs, horizon=args.steps, seed=0) as evaluator:
            results = evaluate_gaits(evaluator, body, list(CLASSICAL_GAITS.values()), args.steps)
        for gait, result in zip(CLASSICAL_GAITS, results, strict=True):
            speed = result.distance / (result.steps / f)
            print(
                f"| {cpg_name} | {gait} | {result.distance:.3f} | {result.steps} | "
                f"{result.fell} | {100 * speed:.1f} | {speed / robot.body_length:.2f} |"
            )


if __name__ == "__main__":
    main()

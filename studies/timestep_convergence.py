"""Convergence of the 100-step distance in the physics step and the solver iterations.

    python studies/timestep_convergence.py [--steps 100] [--cpg paper] [--servo hobby]
        [--settings 1x50 2x50 4x50 5x50 8x50 10x50 5x100 5x50+] [--out table.md]

The RL step stays one CPG cycle of N mini-steps of dt = 1/240 s (eq 23); a setting ``SxI`` is
S physics steps per mini-step (``sim.substeps``: physics dt = 1/(240 S) s) and I PyBullet
solver iterations; ``SxI+`` is the same with every phase moved by 1e-6 rad, which shows how
much a rollout's distance changes for a perturbation far below any physics error (the
sensitivity floor of the comparison). Every rollout of one (CPG, body, gait) uses the same
seed. A setting counts as converged for a rollout when its distance is within 5 % (or 1 cm)
of the next finer setting's: the next larger S at the same I; for more iterations, the same S
at the fewest iterations; for ``+``, the unperturbed setting.
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from pathlib import Path

import numpy as np

from cpgquad.cpg import CPGParams
from cpgquad.envs import SimParams
from cpgquad.gaits import CLASSICAL_GAITS
from cpgquad.gaits.search import evaluate_gaits
from cpgquad.morphology import Morphology, RobotSpec
from cpgquad.rollouts import CandidateEvaluator

BODIES = {
    "nominal": Morphology.nominal(),
    "hind legs longer": Morphology(1.0, 1.0, 0.9, 1.0, 1.1, 1.0),
    "large body, thin legs": Morphology(1.1, 1.1, 1.0, 0.9, 1.0, 0.9),
}
CPGS = {"paper": 10.0, "mg90s": 4.0}
"""CPG frequency f in Hz of conf/cpg/paper.yaml and conf/cpg/mg90s.yaml."""
TOLERANCE, FLOOR, PERTURBATION = 0.05, 0.01, 1e-6
Setting = tuple[int, int, bool]


def parse(text: str) -> Setting:
    substeps, _, iterations = text.rstrip("+").partition("x")
    return int(substeps), int(iterations), text.endswith("+")


def name(setting: Setting) -> str:
    substeps, iterations, perturbed = setting
    return f"1/{240 * substeps} s, {iterations} it" + (", +1e-6 rad" if perturbed else "")


def distances(steps: int, cpgs: list[str], servo: str, settings: list[Setting]) -> dict:
    """``{(cpg, body, gait): {setting: distance in m}}``."""
    out: dict = {}
    gaits = np.array(list(CLASSICAL_GAITS.values()))
    for cpg_name in cpgs:
        for setting in settings:
            substeps, iterations, perturbed = setting
            sim = dataclasses.replace(SimParams(), substeps=substeps, solver_iterations=iterations)
            kwargs = {
                "sim": sim,
                "cpg": CPGParams(f=CPGS[cpg_name], dt=sim.dt),
                "robot": RobotSpec(servo=servo),
            }
            phases = gaits + (PERTURBATION if perturbed else 0.0)
            start = time.perf_counter()
            with CandidateEvaluator(env_kwargs=kwargs, horizon=steps, seed=0) as evaluator:
                for body_name, body in BODIES.items():
                    results = evaluate_gaits(evaluator, body, phases, steps)
                    for gait, result in zip(CLASSICAL_GAITS, results, strict=True):
                        key = (cpg_name, body_name, gait)
                        out.setdefault(key, {})[setting] = result.distance
            print(f"{cpg_name} {name(setting)}: {time.perf_counter() - start:.0f} s", flush=True)
    return out


def reference(setting: Setting, settings: list[Setting]) -> Setting | None:
    """The setting ``setting`` is compared with (see the module docstring)."""
    substeps, iterations, perturbed = setting
    if perturbed:
        return (substeps, iterations, False) if (substeps, iterations, False) in settings else None
    fewest = min(i for _, i, p in settings if not p)
    if iterations > fewest:
        return (substeps, fewest, False) if (substeps, fewest, False) in settings else None
    finer = sorted(s for s, i, p in settings if i == iterations and not p and s > substeps)
    return (finer[0], iterations, False) if finer else None


def converged(coarse: float, fine: float) -> bool:
    return abs(coarse - fine) <= max(TOLERANCE * abs(fine), FLOOR)


def table(results: dict, settings: list[Setting]) -> str:
    refs = {s: reference(s, settings) for s in settings}
    lines = [
        "| CPG | body | gait | " + " | ".join(name(s) for s in settings) + " |",
        "| --- | --- | --- |" + " ---: |" * len(settings),
    ]
    within = dict.fromkeys(settings, 0)
    for (cpg, body, gait), row in results.items():
        cells = []
        for setting in settings:
            ref = refs[setting]
            ok = ref is None or converged(row[setting], row[ref])
            within[setting] += ok
            cells.append(f"{row[setting]:.3f}{'' if ok else ' *'}")
        lines.append(f"| {cpg} | {body} | {gait} | " + " | ".join(cells) + " |")
    lines += [
        "",
        "Distance in m after the rollout; `*`: more than 5 % (and 1 cm) from its reference.",
        "",
        "| setting | compared with | rollouts within 5 % |",
        "| --- | --- | ---: |",
    ]
    for setting, ref in refs.items():
        if ref is not None:
            lines.append(f"| {name(setting)} | {name(ref)} | {within[setting]} / {len(results)} |")
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=100, help="RL steps per rollout")
    parser.add_argument("--cpg", nargs="+", default=list(CPGS), choices=list(CPGS))
    parser.add_argument("--servo", default="hobby", help="robot.servo: hobby or ideal")
    parser.add_argument(
        "--settings",
        nargs="+",
        default=["1x50", "2x50", "4x50", "5x50", "8x50", "10x50", "5x100", "5x50+"],
        help="SxI: S physics steps per mini-step, I solver iterations; + perturbs the phases",
    )
    parser.add_argument("--out", type=Path, default=None, help="write the table here too")
    args = parser.parse_args()
    settings = [parse(s) for s in args.settings]
    text = table(distances(args.steps, args.cpg, args.servo, settings), settings)
    print(text)
    if args.out is not None:
        args.out.write_text(text)


if __name__ == "__main__":
    main()

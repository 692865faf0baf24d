"""Convergence of the 100-step distance in the physics step and the solver iterations.

    python studies/timestep_convergence.py [--steps 100] [--out studies/timestep_convergence.md]

The RL step stays one CPG cycle of N mini-steps of dt = 1/240 s (eq 23); what changes is the
number of physics steps per mini-step (``sim.substeps``: physics dt = 1/240 ... 1/1920 s) and
PyBullet's solver iterations. Every rollout of one (CPG, body, gait) uses the same seed, so the
differences between settings are the physics' alone. A setting counts as converged for a
rollout when its distance is within 5 % of the next finer setting's (or within 1 cm, for
rollouts that barely move).
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from pathlib import Path

from cpgquad.cpg import CPGParams
from cpgquad.envs import SimParams
from cpgquad.gaits import CLASSICAL_GAITS
from cpgquad.gaits.search import evaluate_gaits
from cpgquad.morphology import Morphology
from cpgquad.rollouts import CandidateEvaluator

SETTINGS = [(1, 50), (2, 50), (4, 50), (5, 50), (8, 50), (5, 100)]
"""(substeps, solver iterations): physics dt = (1/240) / substeps."""
BODIES = {
    "nominal": Morphology.nominal(),
    "hind legs longer": Morphology(1.0, 1.0, 0.9, 1.0, 1.1, 1.0),
    "large body, thin legs": Morphology(1.1, 1.1, 1.0, 0.9, 1.0, 0.9),
}
CPGS = {"paper": 10.0, "mg90s": 4.0}
"""CPG frequency f in Hz of conf/cpg/paper.yaml and conf/cpg/mg90s.yaml."""
TOLERANCE, FLOOR = 0.05, 0.01


def distances(
    steps: int, cpgs: list[str]
) -> dict[tuple[str, str, str], dict[tuple[int, int], float]]:
    """``{(cpg, body, gait): {(substeps, iterations): distance in m}}``."""
    out: dict = {}
    for cpg_name in cpgs:
        f = CPGS[cpg_name]
        for substeps, iterations in SETTINGS:
            sim = dataclasses.replace(SimParams(), substeps=substeps, solver_iterations=iterations)
            kwargs = {"sim": sim, "cpg": CPGParams(f=f, dt=sim.dt)}
            start = time.perf_counter()
            with CandidateEvaluator(env_kwargs=kwargs, horizon=steps, seed=0) as evaluator:
                for body_name, body in BODIES.items():
                    results = evaluate_gaits(evaluator, body, list(CLASSICAL_GAITS.values()), steps)
                    for gait, result in zip(CLASSICAL_GAITS, results, strict=True):
                        key = (cpg_name, body_name, gait)
                        out.setdefault(key, {})[(substeps, iterations)] = result.distance
            print(
                f"{cpg_name} substeps={substeps} iterations={iterations}: "
                f"{time.perf_counter() - start:.0f} s",
                flush=True,
            )
    return out


def converged(coarse: float, fine: float) -> bool:
    return abs(coarse - fine) <= max(TOLERANCE * abs(fine), FLOOR)


def table(results: dict) -> str:
    names = [f"1/{240 * s} s, {i} it" for s, i in SETTINGS]
    lines = [
        "| CPG | body | gait | " + " | ".join(names) + " |",
        "| --- | --- | --- |" + " ---: |" * len(SETTINGS),
    ]
    # next finer setting in dt at the same iterations, and more iterations at the same dt
    finer = {(1, 50): (2, 50), (2, 50): (4, 50), (4, 50): (5, 50), (5, 50): (8, 50)}
    finer[(5, 100)] = (5, 50)  # more iterations at the chosen dt
    verdict = dict.fromkeys(finer, 0)
    for (cpg, body, gait), row in results.items():
        cells = []
        for setting in SETTINGS:
            mark = ""
            if setting in finer:
                ok = converged(row[setting], row[finer[setting]])
                verdict[setting] += ok
                mark = "" if ok else " *"
            cells.append(f"{row[setting]:.3f}{mark}")
        lines.append(f"| {cpg} | {body} | {gait} | " + " | ".join(cells) + " |")
    lines.append("")
    lines.append(
        "Distance in m after the rollout; `*`: more than 5 % (and 1 cm) away from the next finer "
        "setting (the next smaller dt at 50 iterations; for 1/1200 s at 100 iterations, the "
        "same dt at 50)."
    )
    lines.append("")
    lines.append("| setting | next finer | rollouts within 5 % |")
    lines.append("| --- | --- | ---: |")
    for setting, other in finer.items():
        lines.append(
            f"| 1/{240 * setting[0]} s, {setting[1]} it | 1/{240 * other[0]} s, {other[1]} it | "
            f"{verdict[setting]} / {len(results)} |"
        )
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=100, help="RL steps per rollout")
    parser.add_argument("--out", type=Path, default=None, help="write the table here too")
    parser.add_argument("--cpg", nargs="+", default=list(CPGS), choices=list(CPGS))
    args = parser.parse_args()
    text = table(distances(args.steps, args.cpg))
    print(text)
    if args.out is not None:
        args.out.write_text(text)


if __name__ == "__main__":
    main()

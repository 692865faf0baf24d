"""Convergence of the 100-step distance in the physics step and the solver iterations.

    python studies/timestep_convergence.py [--steps 100] [--cpg paper] [--servo hobby]
        [--settings 1x50 2x50 4x50 5x50 8x50 10x50 5x100 5x50+] [--seeds 1] [--out table.md]

The RL step stays one CPG cycle of N mini-steps of dt = 1/240 s (eq 23); a setting ``SxI`` is
S physics steps per mini-step (``sim.substeps``: physics dt = 1/(240 S) s) and I PyBullet
solver iterations; ``SxI+`` is the same with every phase moved by 1e-6 rad, which shows how
much a rollout's distance changes for a perturbation far below any physics error (the
sensitivity floor of the comparison). With ``--seeds 1`` every rollout of one (CPG, body,
gait) uses seed 0, and a setting counts as converged for a rollout when its distance is within
5 % (or 1 cm) of the next finer setting's: the next larger S at the same I; for more
iterations, the same S at the fewest iterations; for ``+``, the unperturbed setting.

With ``--seeds K`` (K > 1) each cell is the mean +- sd over rollout seeds 0..K-1 (the seed sets
the CPG's random start phases, as in the evaluation protocol), and the criterion is applied to
the means: a chaotic rollout's single distance need not settle, its distribution must.
Welch's t-test then says whether a mean difference beyond 5 % is resolved by the K seeds.
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from pathlib import Path

import numpy as np
from scipy import stats

from cpgquad.cpg import CPGParams
from cpgquad.envs import SimParams
from cpgquad.gaits import CLASSICAL_GAITS
from cpgquad.gaits.search import ConstantPhases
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


def distances(
    steps: int, cpgs: list[str], servo: str, settings: list[Setting], seeds: int = 1
) -> dict:
    """``{(cpg, body, gait): {setting: distances in m, one per rollout seed 0..seeds-1}}``."""
    out: dict = {}
    gaits = np.repeat(np.array(list(CLASSICAL_GAITS.values())), seeds, axis=0)
    rollout_seeds = list(range(seeds)) * len(CLASSICAL_GAITS)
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
                    results = evaluator.evaluate(
                        ConstantPhases(phases), [body] * len(phases), steps, rollout_seeds
                    )
                    for index, gait in enumerate(CLASSICAL_GAITS):
                        rows = results[index * seeds : (index + 1) * seeds]
                        key = (cpg_name, body_name, gait)
                        out.setdefault(key, {})[setting] = np.array([r.distance for r in rows])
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


def cell(values: np.ndarray) -> str:
    if len(values) == 1:
        return f"{values[0]:.3f}"
    return f"{values.mean():.3f} +- {values.std(ddof=1):.3f}"


def table(results: dict, settings: list[Setting]) -> str:
    refs = {s: reference(s, settings) for s in settings}
    seeds = len(next(iter(next(iter(results.values())).values())))
    resolved = dict.fromkeys(settings, 0)
    lines = [
        "| CPG | body | gait | " + " | ".join(name(s) for s in settings) + " |",
        "| --- | --- | --- |" + " ---: |" * len(settings),
    ]
    within = dict.fromkeys(settings, 0)
    for (cpg, body, gait), row in results.items():
        cells = []
        for setting in settings:
            ref = refs[setting]
            ok = ref is None or converged(row[setting].mean(), row[ref].mean())
            within[setting] += ok
            if not ok and seeds > 1:
                p_value = stats.ttest_ind(row[setting], row[ref], equal_var=False).pvalue
                resolved[setting] += p_value < 0.05
            cells.append(f"{cell(row[setting])}{'' if ok else ' *'}")
        lines.append(f"| {cpg} | {body} | {gait} | " + " | ".join(cells) + " |")
    what = "the rollout" if seeds == 1 else f"the rollout, mean +- sd over {seeds} rollout seeds"
    lines += [
        "",
        f"Distance in m after {what}; `*`: more than 5 % (and 1 cm) from its reference.",
        "",
        "| setting | compared with | within 5 % |"
        + (" beyond 5 % and p < 0.05 |" if seeds > 1 else ""),
        "| --- | --- | ---: |" + (" ---: |" if seeds > 1 else ""),
    ]
    for setting, ref in refs.items():
        if ref is not None:
            extra = f" {resolved[setting]} |" if seeds > 1 else ""
            lines.append(
                f"| {name(setting)} | {name(ref)} | {within[setting]} / {len(results)} |{extra}"
            )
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
    parser.add_argument("--seeds", type=int, default=1, help="rollout seeds 0..K-1 per cell")
    parser.add_argument("--out", type=Path, default=None, help="write the table here too")
    args = parser.parse_args()
    settings = [parse(s) for s in args.settings]
    results: dict = {}
    for cpg in args.cpg:  # the table so far after each CPG, so a stopped run keeps its part
        results.update(distances(args.steps, [cpg], args.servo, settings, args.seeds))
        text = table(results, settings)
        print(text, flush=True)
        if args.out is not None:
            args.out.write_text(text)


if __name__ == "__main__":
    main()

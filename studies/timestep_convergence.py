"""Convergence of the 100-step distance in the physics step and the solver iterations.

    python studies/timestep_convergence.py [--steps 100] [--cpg paper] [--servo hobby] [--foot flat]
        [--settings 1x50 2x50 4x50 5x50 8x50 10x50 5x100 5x50+] [--seeds 1] [--first-seed 0]
        [--bodies nominal ...] [--gaits walk ...] [--raw rollouts.csv] [--out table.md]
    python studies/timestep_convergence.py --table-from a.csv b.csv [--settings ...] [--out t.md]

The RL step stays one CPG cycle of N mini-steps of dt = 1/240 s (eq 23); a setting ``SxI`` is
S physics steps per mini-step (``sim.substeps``: physics dt = 1/(240 S) s) and I PyBullet
solver iterations; ``SxIeE`` sets PyBullet's contact ERP to E (the fraction of a penetration
removed per physics step; default ``sim.contact_erp``); ``SxI+`` is the same with every phase
moved by 1e-6 rad, which shows how much a rollout's distance changes for a perturbation far
below any physics error (the sensitivity floor of the comparison). With ``--seeds 1`` every
rollout of one (CPG, body, gait) uses seed 0, and a setting counts as converged for a rollout
when its distance is within 5 % (or 1 cm) of the next finer setting's: the next larger S at
the same I (whatever its ERP: list one ERP per S); for more iterations, the same S at the
fewest iterations; for ``+``, the unperturbed setting.

With ``--seeds K`` (K > 1) each cell is the mean +- sd over rollout seeds 0..K-1 (the seed sets
the CPG's random start phases, as in the evaluation protocol), and the criterion is applied to
the means: a chaotic rollout's single distance need not settle, its distribution must. A last
table gives each difference of means with its 95 % confidence interval from the paired per-seed
differences (both settings run the same seeds), and the summary counts the cells whose interval
lies inside +-5 % (shown to agree) and outside it (shown to differ).

``--raw`` keeps every rollout's distance in a CSV, rewritten whole after each batch of
``--batch`` seeds, so a stopped run keeps its finished rollouts and a rerun with the same
``--raw`` does only the missing ones. Runs over different seed ranges (``--first-seed``) can go
on separate cores; ``--table-from`` merges their CSVs into one table without simulating.
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy import stats

from cpgquad.atomic import write_table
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
DEFAULT_ERP = SimParams().contact_erp
Setting = tuple[int, int, bool, float]
"""(substeps S, solver iterations I, phases perturbed, contact ERP)."""
RAW_COLUMNS = (
    "engine",
    "steps",
    "servo",
    "foot",
    "cpg",
    "substeps",
    "iterations",
    "perturbed",
    "contact_erp",
    "body",
    "gait",
    "seed",
    "distance",
)


def parse(text: str) -> Setting:
    """``SxI``, ``SxIeE`` (contact ERP E instead of the default), either with ``+``."""
    substeps, _, rest = text.rstrip("+").partition("x")
    iterations, _, erp = rest.partition("e")
    return int(substeps), int(iterations), text.endswith("+"), float(erp or DEFAULT_ERP)


def name(setting: Setting) -> str:
    substeps, iterations, perturbed, erp = setting
    return (
        f"1/{240 * substeps} s, {iterations} it"
        + (f", ERP {erp:g}" if erp != DEFAULT_ERP else "")
        + (", +1e-6 rad" if perturbed else "")
    )


@dataclass(frozen=True)
class Conditions:
    """What every rollout of a run shares: RL steps, ``robot.servo``, ``robot.foot`` and the
    physics engine (``studies/mujoco_timestep.py`` writes ``mujoco``)."""

    steps: int = 100
    servo: str = "hobby"
    foot: str = "flat"
    engine: str = "pybullet"

    def __str__(self) -> str:
        return f"{self.steps}-step rollouts on {self.engine}, servo {self.servo}, foot {self.foot}"


def read_raw(paths: list[Path], conditions: Conditions) -> dict[tuple, float]:
    """``{(cpg, setting, body, gait, seed): distance}`` of the rollouts in ``--raw`` CSVs,
    which must all be of ``conditions``."""
    rollouts: dict[tuple, float] = {}
    for path in paths:
        with path.open(newline="") as handle:
            for row in csv.DictReader(handle):
                # files written before the engine column are PyBullet's
                engine = row.get("engine") or "pybullet"
                held = Conditions(int(row["steps"]), row["servo"], row["foot"], engine)
                if held != conditions:
                    raise SystemExit(
                        f"{path} holds {held}; this run is of {conditions} "
                        "(--steps, --servo, --foot; the engine is the script that wrote it)"
                    )
                setting = (
                    int(row["substeps"]),
                    int(row["iterations"]),
                    row["perturbed"] == "1",
                    float(row["contact_erp"]),
                )
                key = (row["cpg"], setting, row["body"], row["gait"], int(row["seed"]))
                rollouts[key] = float(row["distance"])
    return rollouts


def write_raw(path: Path, rollouts: dict[tuple, float], conditions: Conditions) -> None:
    """Save ``rollouts`` (as :func:`read_raw` returns them) to ``path``, atomically; each
    distance is written in full, so the tables of a resumed run are those of an unbroken one."""
    rows = [
        {
            "engine": conditions.engine,
            "steps": conditions.steps,
            "servo": conditions.servo,
            "foot": conditions.foot,
            "cpg": cpg,
            "substeps": substeps,
            "iterations": iterations,
            "perturbed": int(perturbed),
            "contact_erp": erp,
            "body": body,
            "gait": gait,
            "seed": seed,
            "distance": f"{distance:.17g}",
        }
        for (cpg, (substeps, iterations, perturbed, erp), body, gait, seed), distance in sorted(
            rollouts.items()
        )
    ]
    write_table(path, RAW_COLUMNS, rows)


def evaluator_for(setting: Setting, cpg_name: str, conditions: Conditions) -> CandidateEvaluator:
    substeps, iterations, _, erp = setting
    sim = SimParams(substeps=substeps, solver_iterations=iterations, contact_erp=erp)
    kwargs = {
        "sim": sim,
        "cpg": CPGParams(f=CPGS[cpg_name], dt=sim.dt),
        "robot": RobotSpec(servo=conditions.servo, foot=conditions.foot),
    }
    return CandidateEvaluator(env_kwargs=kwargs, horizon=conditions.steps, seed=0)


def simulate(
    conditions: Conditions,
    cpg_name: str,
    settings: list[Setting],
    seeds: list[int],
    rollouts: dict[tuple, float],
    raw: Path | None = None,
    batch: int = 10,
    bodies: list[str] | None = None,
    gaits: list[str] | None = None,
) -> None:
    """Add to ``rollouts`` the distance in m of every (setting, body, gait, seed) it lacks,
    for ``bodies`` of ``BODIES`` and ``gaits`` of ``CLASSICAL_GAITS`` (default all).

    ``batch`` seeds at a time go through every setting and body, so a stopped run has its
    settings compared on the same seeds; ``rollouts`` is saved to ``raw`` after each batch.
    """
    bodies, gaits = bodies or list(BODIES), gaits or list(CLASSICAL_GAITS)
    start = time.perf_counter()
    with contextlib.ExitStack() as stack:
        evaluators = {
            s: stack.enter_context(evaluator_for(s, cpg_name, conditions)) for s in settings
        }
        for first in range(0, len(seeds), batch):
            for setting, evaluator in evaluators.items():
                for body_name in bodies:
                    todo = [
                        (gait, seed)
                        for gait in gaits
                        for seed in seeds[first : first + batch]
                        if (cpg_name, setting, body_name, gait, seed) not in rollouts
                    ]
                    if not todo:
                        continue
                    offset = PERTURBATION if setting[2] else 0.0
                    phases = np.array([CLASSICAL_GAITS[gait] for gait, _ in todo]) + offset
                    results = evaluator.evaluate(
                        ConstantPhases(phases),
                        [BODIES[body_name]] * len(todo),
                        seeds=[s for _, s in todo],
                    )
                    for (gait, seed), result in zip(todo, results, strict=True):
                        rollouts[(cpg_name, setting, body_name, gait, seed)] = result.distance
            if raw is not None:
                write_raw(raw, rollouts, conditions)
            done = min(first + batch, len(seeds))
            print(f"{cpg_name}: {done} seeds, {time.perf_counter() - start:.0f} s", flush=True)


def distances(rollouts: dict[tuple, float], settings: list[Setting]) -> dict:
    """``{(cpg, body, gait): {setting: distances in m, by seed}}`` for the seeds that every
    setting of the cell has, so that each comparison is between the same rollout seeds."""
    out: dict = {}
    for cpg in CPGS:
        for body in BODIES:
            for gait in CLASSICAL_GAITS:
                by_setting = {
                    s: {k[4]: d for k, d in rollouts.items() if k[:4] == (cpg, s, body, gait)}
                    for s in settings
                }
                common = sorted(set.intersection(*(set(d) for d in by_setting.values())))
                if common:
                    out[(cpg, body, gait)] = {
                        s: np.array([d[seed] for seed in common]) for s, d in by_setting.items()
                    }
    return out


def reference(setting: Setting, settings: list[Setting]) -> Setting | None:
    """The setting ``setting`` is compared with (see the module docstring)."""
    substeps, iterations, perturbed, erp = setting
    if perturbed:
        unperturbed = (substeps, iterations, False, erp)
        return unperturbed if unperturbed in settings else None
    fewest = min(i for _, i, p, _ in settings if not p)
    if iterations > fewest:
        fewer = (substeps, fewest, False, erp)
        return fewer if fewer in settings else None
    finer = sorted(s for s in settings if s[1] == iterations and not s[2] and s[0] > substeps)
    return finer[0] if finer else None


def tolerance(fine: float) -> float:
    """How far (m) a mean may lie from its reference's mean ``fine``: 5 %, at least 1 cm."""
    return max(TOLERANCE * abs(fine), FLOOR)


def converged(coarse: float, fine: float) -> bool:
    return abs(coarse - fine) <= tolerance(fine)


def cell(values: np.ndarray) -> str:
    if len(values) == 1:
        return f"{values[0]:.3f}"
    return f"{values.mean():.3f} +- {values.std(ddof=1):.3f}"


def interval(coarse: np.ndarray, fine: np.ndarray) -> tuple[float, float, float]:
    """The mean of the paired per-seed differences ``coarse - fine`` in m, and its 95 %
    confidence interval (Student's t)."""
    low, high = stats.ttest_rel(coarse, fine).confidence_interval(0.95)
    return (coarse - fine).mean(), low, high


def difference(coarse: np.ndarray, fine: np.ndarray) -> str:
    """:func:`interval` as % of the mean of ``fine``."""
    scale = 100.0 / abs(fine.mean())
    mean, low, high = (value * scale for value in interval(coarse, fine))
    return f"{mean:+.1f} % [{low:+.1f}, {high:+.1f}]"


def table(results: dict, settings: list[Setting], label: Callable[[Setting], str] = name) -> str:
    """The tables of :func:`distances`' ``results``, each setting headed by ``label``."""
    refs = {s: reference(s, settings) for s in settings}
    compared = {s: ref for s, ref in refs.items() if ref is not None}
    counts = {len(next(iter(row.values()))) for row in results.values()}
    seeds = min(counts)
    within, shown_within, shown_beyond = ({s: 0 for s in compared} for _ in range(3))
    lines = [
        "| CPG | body | gait | " + " | ".join(label(s) for s in settings) + " |",
        "| --- | --- | --- |" + " ---: |" * len(settings),
    ]
    for (cpg, body, gait), row in results.items():
        ok = {s: converged(row[s].mean(), row[r].mean()) for s, r in compared.items()}
        for setting, ref in compared.items():
            within[setting] += ok[setting]
            if seeds > 1:
                allowed = tolerance(row[ref].mean())
                _, low, high = interval(row[setting], row[ref])
                shown_within[setting] += -allowed <= low and high <= allowed
                shown_beyond[setting] += low > allowed or high < -allowed
        cells = [cell(row[s]) + ("" if ok.get(s, True) else " *") for s in settings]
        lines.append(f"| {cpg} | {body} | {gait} | " + " | ".join(cells) + " |")
    count = f"{seeds}" if len(counts) == 1 else f"{seeds}-{max(counts)}"
    what = "the rollout" if seeds == 1 else f"the rollout, mean +- sd over {count} rollout seeds"
    lines += ["", f"Distance in m after {what}; `*`: more than 5 % (and 1 cm) from its reference."]
    if not compared:  # e.g. contact times side by side: nothing is any other's reference
        return "\n".join(lines) + "\n"
    lines += [
        "",
        "| setting | compared with | within 5 % |"
        + (" 95 % CI within 5 % | 95 % CI beyond 5 % |" if seeds > 1 else ""),
        "| --- | --- | ---: |" + (" ---: | ---: |" if seeds > 1 else ""),
    ]
    for setting, ref in compared.items():
        extra = f" {shown_within[setting]} | {shown_beyond[setting]} |" if seeds > 1 else ""
        lines.append(
            f"| {label(setting)} | {label(ref)} | {within[setting]} / {len(results)} |{extra}"
        )
    if seeds > 1:
        lines += [
            "",
            "| CPG | body | gait | "
            + " | ".join(f"{label(s)} - {label(r)}" for s, r in compared.items())
            + " |",
            "| --- | --- | --- |" + " ---: |" * len(compared),
        ]
        for (cpg, body, gait), row in results.items():
            cells = [difference(row[s], row[r]) for s, r in compared.items()]
            lines.append(f"| {cpg} | {body} | {gait} | " + " | ".join(cells) + " |")
        lines += [
            "",
            "Difference of the means as % of the reference's mean, with its 95 % confidence "
            "interval from the paired per-seed differences (both settings ran the same seeds). "
            "`95 % CI within 5 %`: the interval lies inside +-5 % (or +-1 cm), so the means are "
            "shown to agree; `beyond`: it lies outside, so they are shown to differ.",
        ]
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=100, help="RL steps per rollout")
    parser.add_argument("--cpg", nargs="+", default=list(CPGS), choices=list(CPGS))
    parser.add_argument("--servo", default="hobby", help="robot.servo: hobby or ideal")
    parser.add_argument("--foot", default="flat", help="robot.foot: flat or round")
    parser.add_argument(
        "--settings",
        nargs="+",
        default=["1x50", "2x50", "4x50", "5x50", "8x50", "10x50", "5x100", "5x50+"],
        help="SxI[eE]: S physics steps per mini-step, I solver iterations, contact ERP E; "
        "+ perturbs the phases",
    )
    parser.add_argument("--seeds", type=int, default=1, help="rollout seeds per cell")
    parser.add_argument("--first-seed", type=int, default=0, help="the first rollout seed")
    parser.add_argument("--batch", type=int, default=10, help="seeds per evaluator call")
    parser.add_argument("--bodies", nargs="+", default=None, choices=list(BODIES))
    parser.add_argument("--gaits", nargs="+", default=None, choices=list(CLASSICAL_GAITS))
    parser.add_argument("--raw", type=Path, default=None, help="keep every rollout here (CSV)")
    parser.add_argument(
        "--table-from", type=Path, nargs="+", default=None, help="only tabulate these --raw CSVs"
    )
    parser.add_argument("--out", type=Path, default=None, help="write the table here too")
    args = parser.parse_args()
    settings = [parse(s) for s in args.settings]
    conditions = Conditions(args.steps, args.servo, args.foot)
    steps_listed = [s[:3] for s in settings]
    if len(set(steps_listed)) < len(steps_listed):
        parser.error(f"--settings {' '.join(args.settings)}: one ERP per S, I and + only")
    if args.table_from is not None:
        rollouts = read_raw(args.table_from, conditions)
        cpgs = sorted({key[0] for key in rollouts}, key=list(CPGS).index)
    else:
        existing = [args.raw] if args.raw is not None and args.raw.exists() else []
        rollouts, cpgs = read_raw(existing, conditions), args.cpg
    seeds = list(range(args.first_seed, args.first_seed + args.seeds))
    for cpg in cpgs:  # the table so far after each CPG, so a stopped run keeps its part
        if args.table_from is None:
            simulate(
                conditions,
                cpg,
                settings,
                seeds,
                rollouts,
                args.raw,
                args.batch,
                args.bodies,
                args.gaits,
            )
        text = table(distances(rollouts, settings), settings)
        print(text, flush=True)
        if args.out is not None:
            args.out.write_text(text)


if __name__ == "__main__":
    main()

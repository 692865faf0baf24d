"""Table III on one body: learned gait vs PSO vs walk/trot/pace, mean +- sd, Welch t-tests.

``pso`` runs the PSO gait search (``--particles`` x ``--iterations``, swarm seeded with the
classical gaits as in ``cpgquad-gaits mode=pso``) once per ``--seeds`` and scores each best
gait under the evaluation protocol (5 rollout seeds the search never used); rows go to
``--out``. Each search keeps its generations in ``--journals``/<body>_<particles>x_s<seed>
(:mod:`cpgquad.gaits.pso_journal`), where a stopped search continues when run again; its
``wall_time_s`` is then the last run's. ``budget`` reads finished searches' journals back and
scores the best gait of their first 1, 2, 5, ... generations the same way: PSO at smaller
budgets, for comparing with the learner at the same number of rollout steps. ``validated``
reads them back too and keeps, of each search's ``--top`` best gaits (``--separation`` rad
apart), the best on ``--validation`` validation seeds (as the learner keeps its probes),
scored the same way. ``table`` joins the ``pso`` (and ``validated``) rows with a learning-curve CSV
(``learning_curves.py``: the learned gaits at their last probe, one row per training seed, and
the classical gaits scored the same way) and prints the table with Welch's t-test of each row
against the first learned row. With validation columns (``learning_curves.py run --validation
K``) a row of each run's gait kept by the validation seeds comes first. ``pi_pop`` scores the
population network of each given ``cpgquad-coopt`` run (its last checkpoint, the paper's
pi_pop after the search) on the body; ``table`` adds their row. ``bodies`` takes each given
run's best body instead and compares the gait the run kept there with walk, trot and pace (the
table of the co-optimised bodies).

Every rollout steps the physics at 1/1200 s (``sim=pybullet_fast``, ``learning_curves.SAMPLE_SIM``),
as the committed samples were made, not at the package's default 1/4800 s.

Samples: learned, pi_pop and PSO, one value per training / co-optimisation / search seed
(each the mean over the 5 evaluation rollouts); a classical gait has no training, so its
sample is its 5 rollouts.

    python samples/table3/table3.py pso --body nominal --seeds 0 1 2 --particles 10 --iterations 5
    python samples/table3/table3.py budget --body nominal --seeds 0 --generations 1 10 100
    python samples/table3/table3.py validated --body nominal --seeds 0 --top 10 --validation 3
    python samples/table3/table3.py pi_pop --body nominal --runs multirun/fig5_s*/0
    python samples/table3/table3.py bodies --runs samples/morphology_search_kept_gaits/*_s*
    python samples/table3/table3.py table --body nominal --curves samples/learning_curves/curves.csv
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import math
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from cpgquad.gaits.pso_journal import PSOJournal

HERE = Path(__file__).parent
GAITS = ("walk", "trot", "pace")
sys.path.insert(0, str(HERE.parent / "learning_curves"))

from learning_curves import (  # noqa: E402  (the same set-up)
    _classical_rows,
    _setup,
    kept_by_validation,
)


@contextlib.contextmanager
def _appending(path: str, columns: list[str]) -> Iterator[tuple[Any, csv.DictWriter]]:
    """(file handle, writer) appending rows of ``columns`` to ``path``; a new or empty file
    gets the header first, on disk before any row."""
    out = Path(path)
    with out.open("a", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=columns, extrasaction="ignore")
        if handle.tell() == 0:  # new or empty (a run stopped before its first row)
            writer.writeheader()
            handle.flush()
        yield handle, writer


def _run_config(run: Path) -> dict:
    """The Hydra config a ``cpgquad-coopt`` run folder was made with."""
    import yaml

    return yaml.safe_load((run / ".hydra" / "config.yaml").read_text())


def _search_setup(args: argparse.Namespace) -> tuple[dict, Any, dict]:
    """The gait searches' env kwargs on ``args.body`` at ``args.cpg``, that body, and the
    kwargs without it (what :class:`~cpgquad.rollouts.CandidateEvaluator` takes)."""
    _, env_kwargs = _setup("dual_sac", args.cpg, args.body)
    kwargs = {k: v for k, v in env_kwargs.items() if k != "morphology"}
    return env_kwargs, env_kwargs["morphology"], kwargs


def _journal(args: argparse.Namespace, env_kwargs: dict, seed: int) -> PSOJournal:
    """The journal of the search with ``seed`` on ``args.body`` (``pso`` writes it, ``budget``
    and ``validated`` read it): ``--journals``/<body>_<particles>x_s<seed>."""
    from cpgquad.gaits import CLASSICAL_GAITS
    from cpgquad.gaits.pso_journal import PSOJournal

    return PSOJournal(
        Path(args.journals) / f"{args.body}_{args.particles}x_s{seed}",
        env_kwargs=env_kwargs, steps=args.steps, rollout_seed=seed,
        particles=args.particles, swarm_seed=seed, initial=CLASSICAL_GAITS,
    )  # fmt: skip


def pso(args: argparse.Namespace) -> None:
    import optuna

    from cpgquad.gaits import CLASSICAL_GAITS, PHASE_NAMES
    from cpgquad.gaits.search import pso_gait_search, score_gait
    from cpgquad.rollouts import CandidateEvaluator, EvaluationProtocol

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    env_kwargs, body, kwargs = _search_setup(args)
    columns = [
        "method", "body", "seed", "cpg", "particles", "iterations", "wall_time_s",
        *PHASE_NAMES, "search_distance", "distance", "distance_sd", "seeds", "fell",
    ]  # fmt: skip
    with _appending(args.out, columns) as (handle, writer):
        for seed in args.seeds:
            protocol = EvaluationProtocol(training_seeds=(seed,))  # the search's rollout seed
            journal = _journal(args, env_kwargs, seed)
            with (
                journal.lock(),
                CandidateEvaluator(kwargs, args.steps, 1.0, args.workers, seed) as evaluator,
            ):
                started = time.monotonic()
                result = pso_gait_search(
                    evaluator, body, args.steps, args.particles, args.iterations, seed,
                    CLASSICAL_GAITS, done=journal.read(), on_generation=journal.append,
                )  # fmt: skip
                wall = time.monotonic() - started
                summary = score_gait(evaluator, body, result.phases, protocol, args.steps)
            writer.writerow({
                "method": "pso", "body": args.body, "seed": seed, "cpg": args.cpg,
                "particles": args.particles, "iterations": args.iterations, "wall_time_s": wall,
                **dict(zip(PHASE_NAMES, result.phases, strict=True)),
                "search_distance": result.evaluation.distance, **summary.to_row(("distance",)),
            })  # fmt: skip
            handle.flush()
            found = result.evaluation.distance
            print(f"pso seed {seed}: {summary.mean():.3f} +- {summary.sd():.3f} m "
                  f"(search: {found:.3f} m), {wall:.0f} s", flush=True)  # fmt: skip


def budget(args: argparse.Namespace) -> None:
    """PSO at smaller budgets, read off finished searches: for each search seed and each of
    ``--generations``, the best gait of the first that many generations of the search's journal
    (as the search ranks them, on its own rollout seed), scored under the evaluation protocol.
    Rows go to ``--out`` with the rollout steps the search had spent (``rl_steps``)."""
    from cpgquad.gaits import PHASE_NAMES
    from cpgquad.gaits.search import score_gait
    from cpgquad.rollouts import CandidateEvaluator, EvaluationProtocol, SeedSummary

    if min(args.generations) < 1:
        raise SystemExit(f"--generations {args.generations}: each must be >= 1")
    env_kwargs, body, kwargs = _search_setup(args)
    columns = [
        "method", "body", "seed", "cpg", "particles", "generations", "rl_steps", *PHASE_NAMES,
        "search_distance", "distance", "distance_sd", "seeds", "fell",
    ]  # fmt: skip
    with _appending(args.out, columns) as (handle, writer):
        for seed in args.seeds:
            journal = _journal(args, env_kwargs, seed)
            trials = journal.read()
            done = 1 + max((t.generation for t in trials), default=-1)
            if done < max(args.generations):
                raise SystemExit(
                    f"{journal.run_dir}: {done} generations on disk; --generations asks for "
                    f"{max(args.generations)}"
                )
            protocol = EvaluationProtocol(training_seeds=(seed,))
            with CandidateEvaluator(kwargs, args.steps, 1.0, args.workers, seed) as evaluator:
                scored: dict[tuple[float, ...], SeedSummary] = {}  # a best kept for long
                for generations in args.generations:
                    seen = [t for t in trials if t.generation < generations]
                    best = max(seen, key=lambda t: t.evaluation.distance)
                    if best.phases not in scored:
                        scored[best.phases] = score_gait(
                            evaluator, body, best.phases, protocol, args.steps
                        )
                    summary = scored[best.phases]
                    writer.writerow({
                        "method": "pso", "body": args.body, "seed": seed, "cpg": args.cpg,
                        "particles": args.particles, "generations": generations,
                        "rl_steps": len(seen) * args.steps,
                        **dict(zip(PHASE_NAMES, best.phases, strict=True)),
                        "search_distance": best.evaluation.distance,
                        **summary.to_row(("distance",)),
                    })  # fmt: skip
                    handle.flush()
                    print(f"pso seed {seed}, {generations} generations ({len(seen)} rollouts): "
                          f"{summary.mean():.3f} +- {summary.sd():.3f} m "
                          f"(search: {best.evaluation.distance:.3f} m)", flush=True)  # fmt: skip


def validated(args: argparse.Namespace) -> None:
    """PSO's gait kept by validation, read off finished searches: for each search seed, of the
    ``--top`` best gaits of its journal ``--separation`` rad apart (as the search ranks them, on
    its own rollout seed), the one best over ``--validation`` validation seeds
    (:func:`cpgquad.gaits.search.keep_by_validation`, as the learner keeps its probes), scored
    under the evaluation protocol. One row per search goes to ``--out``."""
    from cpgquad.gaits import PHASE_NAMES
    from cpgquad.gaits.search import keep_by_validation, score_gait
    from cpgquad.rollouts import CandidateEvaluator, EvaluationProtocol, validation_protocol

    env_kwargs, body, kwargs = _search_setup(args)
    columns = [
        "method", "body", "seed", "cpg", "particles", "generations", "top", "separation",
        "validation", *PHASE_NAMES, "search_distance", "validation_distance", "distance",
        "distance_sd", "seeds", "fell",
    ]  # fmt: skip
    with _appending(args.out, columns) as (handle, writer):
        for seed in args.seeds:
            trials = _journal(args, env_kwargs, seed).read()
            if not trials:
                raise SystemExit(f"{args.body}, search seed {seed}: no journal in {args.journals}")
            validation = validation_protocol(args.validation, training_seeds=(seed,))
            protocol = EvaluationProtocol(training_seeds=(seed,))
            with CandidateEvaluator(kwargs, args.steps, 1.0, args.workers, seed) as evaluator:
                kept = keep_by_validation(
                    evaluator, body, trials, args.top, validation, args.steps, args.separation
                )
                summary = score_gait(evaluator, body, kept.trial.phases, protocol, args.steps)
            writer.writerow({
                "method": "pso_validated", "body": args.body, "seed": seed, "cpg": args.cpg,
                "particles": args.particles, "generations": 1 + trials[-1].generation,
                "top": kept.candidates, "separation": args.separation,
                "validation": args.validation,
                **dict(zip(PHASE_NAMES, kept.trial.phases, strict=True)),
                "search_distance": kept.trial.evaluation.distance,
                "validation_distance": kept.validation.mean(), **summary.to_row(("distance",)),
            })  # fmt: skip
            handle.flush()
            print(f"pso seed {seed}, kept by {args.validation} validation seeds among its "
                  f"{kept.candidates} best gaits: {summary.mean():.3f} +- {summary.sd():.3f} m "
                  f"(search: {kept.trial.evaluation.distance:.3f} m, validation: "
                  f"{kept.validation.mean():.3f} m)", flush=True)  # fmt: skip


def pi_pop(args: argparse.Namespace) -> None:
    """Score the population network of each co-optimisation run in ``--runs`` (its last
    checkpoint) on the body: its learned gait under the evaluation protocol, avoiding the run's
    training seed. One row per run goes to ``--out``."""

    from cpgquad.agents import DualSAC
    from cpgquad.coopt.run_folder import RunFolder
    from cpgquad.gaits import PHASE_NAMES
    from cpgquad.gaits.probe import GaitScorer
    from cpgquad.rollouts import EvaluationProtocol

    _, env_kwargs = _setup("dual_sac", args.cpg, args.body)
    columns = ["method", "body", "seed", "cpg", "optimizer", "bodies_trained", *PHASE_NAMES,
               "distance", "distance_sd", "seeds", "fell"]  # fmt: skip
    with _appending(args.out, columns) as (handle, writer):
        for run in map(Path, args.runs):
            latest = RunFolder(run).latest_checkpoint()
            if latest is None:
                raise SystemExit(f"{run}: no checkpoint (not a cpgquad-coopt run folder?)")
            folder, state = latest
            config = _run_config(run)
            model = DualSAC.load(folder / "model.zip", device="cpu")
            protocol = EvaluationProtocol(training_seeds=(config["seed"],))
            scorer = GaitScorer.on_body(env_kwargs, protocol, args.steps, network="population")
            try:
                gait = scorer.gait(model)
                summary = scorer.score(gait)
            finally:
                scorer.close()
            writer.writerow({
                "method": "pi_pop", "body": args.body, "seed": config["seed"], "cpg": args.cpg,
                "optimizer": config["optimizer"]["name"],
                "bodies_trained": state["completed_iterations"],
                **dict(zip(PHASE_NAMES, gait, strict=True)), **summary.to_row(("distance",)),
            })  # fmt: skip
            handle.flush()
            print(f"pi_pop of {run} (seed {config['seed']}): {summary.mean():.3f} +- "
                  f"{summary.sd():.3f} m", flush=True)  # fmt: skip


def bodies(args: argparse.Namespace) -> None:
    """On the best body of each co-optimisation run in ``--runs`` (its iteration of highest
    fitness), the gait the run kept there against walk, trot and pace, all under the evaluation
    protocol. One row per run is added to ``--out`` (a run already there, by optimizer and
    seed, is skipped), then the paired comparison per optimizer is printed from all its rows."""
    import pandas as pd

    from cpgquad.morphology import MORPHOLOGY_FIELDS

    out = Path(args.out)
    done = pd.read_csv(out) if out.is_file() else pd.DataFrame()
    measured = set(zip(done["optimizer"], done["seed"], strict=True)) if len(done) else set()
    rows = []
    for run in map(Path, args.runs):
        config = _run_config(run)
        if (config["optimizer"]["name"], config["seed"]) in measured:
            continue
        iterations = pd.read_csv(run / "iterations.csv")
        best = iterations.loc[iterations["fitness"].idxmax()]
        xi = [best[f"xi{i}"] for i in range(1, len(MORPHOLOGY_FIELDS) + 1)]
        body = ",".join(f"{v:.4f}" for v in xi)
        classical = {r["agent"]: r for r in _classical_rows([body], args.cpg)}
        rows.append({
            "optimizer": config["optimizer"]["name"], "seed": config["seed"], "body": body,
            "iteration": int(best["iteration"]), "fitness": best["fitness"],
            "kept": best["gait_distance"], "kept_sd": best["gait_distance_sd"],
            **{f"{g}{suffix}": classical[g][f"distance{suffix}"]
               for g in GAITS for suffix in ("", "_sd")},
        })  # fmt: skip
        gaits = ", ".join(f"{g} {classical[g]['distance']:.3f} m" for g in GAITS)
        print(f"{run}: body {body}, kept {best['gait_distance']:.3f} m, {gaits}", flush=True)
    table = pd.concat([f for f in (done, pd.DataFrame(rows)) if len(f)], ignore_index=True)
    table["best_classical"] = table[list(GAITS)].max(axis=1)
    table.to_csv(out, index=False)
    print(f"{out}: {len(rows)} runs added, {len(table)} in all")
    _print_bodies(table)


def _print_bodies(table) -> None:
    from scipy.stats import ttest_rel

    print("| optimizer | runs | kept gait | walk | trot | pace | best classical | kept / best "
          "classical | p (paired, kept vs best classical) |")  # fmt: skip
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for optimizer, runs in table.groupby("optimizer", sort=False):
        cells = [f"{runs[c].mean():.2f} ± {runs[c].std(ddof=1):.2f}"
                 for c in ("kept", *GAITS, "best_classical")]  # fmt: skip
        ratio = runs["kept"].mean() / runs["best_classical"].mean()
        p = ttest_rel(runs["kept"], runs["best_classical"]).pvalue if len(runs) > 1 else math.nan
        print(f"| {optimizer} | {len(runs)} | " + " | ".join(cells) + f" | {ratio:.2f} | {p:.3g} |")


def _samples(args: argparse.Namespace) -> dict[str, tuple[float, float, int]]:
    """{method: (mean, sd, n)} of the body."""
    import pandas as pd

    curves = pd.read_csv(args.curves)
    curves = curves[curves["body"] == args.body]
    stats: dict[str, tuple[float, float, int]] = {}
    for agent in args.agents:
        runs = curves[curves["agent"] == agent]
        if runs.empty:
            continue
        steps = int(runs["rl_steps"].max())
        if "validation_distance" in runs and runs["validation_distance"].notna().any():
            kept = kept_by_validation(runs)
            kept = kept[kept["rl_steps"] == steps]["distance"]
            label = f"learned ({agent}, {steps} RL steps, kept by validation)"
            stats[label] = (kept.mean(), kept.std(ddof=1), len(kept))
        last = runs[runs["rl_steps"] == steps]["distance"]
        stats[f"learned ({agent}, {steps} RL steps)"] = (last.mean(), last.std(ddof=1), len(last))
    if Path(args.pso).is_file():
        pso_rows = pd.read_csv(args.pso)
        pso_rows = pso_rows[pso_rows["body"] == args.body]
        for (particles, iterations), runs in pso_rows.groupby(["particles", "iterations"]):
            stats[f"PSO ({particles} x {iterations})"] = (
                runs["distance"].mean(), runs["distance"].std(ddof=1), len(runs)
            )  # fmt: skip
    if Path(args.pso_validated).is_file():
        kept = pd.read_csv(args.pso_validated)
        kept = kept[kept["body"] == args.body]
        groups = ["particles", "generations", "top", "separation", "validation"]
        for (particles, generations, top, apart, k), runs in kept.groupby(groups):
            label = (f"PSO ({particles} x {generations}, kept of its {top} best gaits "
                     f"{apart} rad apart by {k} validation seeds)")  # fmt: skip
            stats[label] = (runs["distance"].mean(), runs["distance"].std(ddof=1), len(runs))
    if Path(args.pi_pop).is_file():
        pop = pd.read_csv(args.pi_pop)
        pop = pop[pop["body"] == args.body]
        if len(pop):
            label = (f"pi_pop (after a {pop['optimizer'].iloc[0]} co-optimisation, "
                     f"{pop['bodies_trained'].iloc[0]} bodies)")  # fmt: skip
            stats[label] = (pop["distance"].mean(), pop["distance"].std(ddof=1), len(pop))
    for gait in GAITS:
        row = curves[curves["agent"] == gait]
        if len(row):
            r = row.iloc[0]
            stats[gait] = (r["distance"], r["distance_sd"], int(r["seeds"]))
    return stats


def _p_value(reference: tuple[float, float, int], other: tuple[float, float, int]) -> float:
    """Welch's p of two samples given as (mean, sd, n); against a single value (n = 1, e.g.
    one PSO search), the one-sample t-test of the reference sample, which cannot include the
    spread of the single value's method."""
    from scipy.stats import t, ttest_ind_from_stats

    (m0, s0, n0), (m, s, n) = reference, other
    if n0 < 2:
        return math.nan
    if n == 1:
        return float(2 * t.sf(abs(m0 - m) / (s0 / math.sqrt(n0)), n0 - 1))
    return float(ttest_ind_from_stats(m0, s0, n0, m, s, n, equal_var=False).pvalue)


def table(args: argparse.Namespace) -> None:
    stats = _samples(args)
    reference = next(iter(stats))
    print(f"Table III, body {args.body}: distance in 100 RL steps (m); Welch t-test vs {reference}")
    print("| gait | mean | sd | n | p (Welch, vs learned; one-sample if n = 1) |")
    print("| --- | --- | --- | --- | --- |")
    for label, (m, s, n) in stats.items():
        p = math.nan if label == reference else _p_value(stats[reference], (m, s, n))
        sd = f"{s:.3f}" if n > 1 else ""
        print(f"| {label} | {m:.3f} | {sd} | {n} | {'' if math.isnan(p) else f'{p:.3g}'} |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    runner = sub.add_parser("pso")
    runner.add_argument("--body", default="nominal")
    runner.add_argument("--cpg", default="mg90s")
    runner.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2, 3, 4])
    runner.add_argument("--particles", type=int, default=30)
    runner.add_argument("--iterations", type=int, default=100)
    runner.add_argument("--steps", type=int, default=100)
    runner.add_argument("--workers", type=int, default=0)
    runner.add_argument("--out", default=str(HERE / "pso.csv"))
    runner.add_argument(
        "--journals", default=str(HERE / "pso_journals"),
        help="one folder per search, where a stopped search continues (cpgquad.gaits.pso_journal)",
    )  # fmt: skip
    budgeter = sub.add_parser("budget")
    budgeter.add_argument("--body", default="nominal")
    budgeter.add_argument("--cpg", default="mg90s")
    budgeter.add_argument("--seeds", nargs="+", type=int, default=[0])
    budgeter.add_argument("--particles", type=int, default=30)
    budgeter.add_argument("--generations", nargs="+", type=int, default=[1, 2, 5, 10, 20, 50, 100])
    budgeter.add_argument("--steps", type=int, default=100)
    budgeter.add_argument("--workers", type=int, default=0)
    budgeter.add_argument("--journals", default=str(HERE / "pso_journals"))
    budgeter.add_argument("--out", default=str(HERE / "pso_budget.csv"))
    keeper = sub.add_parser("validated")
    keeper.add_argument("--body", default="nominal")
    keeper.add_argument("--cpg", default="mg90s")
    keeper.add_argument("--seeds", nargs="+", type=int, default=[0])
    keeper.add_argument("--particles", type=int, default=30)
    keeper.add_argument("--top", type=int, default=10)
    keeper.add_argument("--separation", type=float, default=0.3, help="rad, on some leg")
    keeper.add_argument("--validation", type=int, default=3)
    keeper.add_argument("--steps", type=int, default=100)
    keeper.add_argument("--workers", type=int, default=0)
    keeper.add_argument("--journals", default=str(HERE / "pso_journals"))
    keeper.add_argument("--out", default=str(HERE / "pso_validated.csv"))
    popper = sub.add_parser("pi_pop")
    popper.add_argument("--body", default="nominal")
    popper.add_argument("--cpg", default="mg90s")
    popper.add_argument("--runs", nargs="+", required=True, help="cpgquad-coopt run folders")
    popper.add_argument("--steps", type=int, default=100)
    popper.add_argument("--out", default=str(HERE / "pi_pop.csv"))
    bodier = sub.add_parser("bodies")
    bodier.add_argument("--runs", nargs="+", required=True, help="cpgquad-coopt run folders")
    bodier.add_argument("--cpg", default="mg90s")
    bodier.add_argument("--out", default=str(HERE / "coopt_bodies.csv"))
    tabler = sub.add_parser("table")
    tabler.add_argument("--body", default="nominal")
    tabler.add_argument("--curves", default=str(HERE.parent / "learning_curves" / "curves.csv"))
    tabler.add_argument("--pso", default=str(HERE / "pso.csv"))
    tabler.add_argument("--pso-validated", default=str(HERE / "pso_validated.csv"))
    tabler.add_argument("--pi-pop", default=str(HERE / "pi_pop.csv"))
    tabler.add_argument("--agents", nargs="+", default=["dual_sac", "dual_sac_paper"])
    args = parser.parse_args()
    commands = {
        "pso": pso, "budget": budget, "validated": validated, "pi_pop": pi_pop, "bodies": bodies,
        "table": table,
    }  # fmt: skip
    commands[args.command](args)


if __name__ == "__main__":
    main()

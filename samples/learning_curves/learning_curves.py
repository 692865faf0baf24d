"""Learning curves of the CPG learner: RL steps -> distance of the learned gait, mean +- sd.

``run`` trains each (agent, body, seed) from scratch on the CPG env and scores the learned
gait (:mod:`cpgquad.gaits.learned`) every ``--every`` RL steps under the evaluation protocol
(mean over 5 rollout seeds training never used); rows are appended to ``--out`` as each
job finishes. ``plot`` draws mean +- sd over the training seeds per agent and body, with the
best classical gait of each body (scored the same way) as a dashed line.

    python samples/learning_curves/learning_curves.py run --agents dual_sac dual_sac_paper \
        --bodies nominal front_longer small_thick --seeds 0 1 2 --steps 3000 --every 500
    python samples/learning_curves/learning_curves.py plot --out curves.csv
    python samples/learning_curves/learning_curves.py summary --out curves.csv

An agent is a ``conf/agent`` name, optionally followed by agent keys to measure a variant:
``--agents dual_sac dual_sac:gamma=0.9``. ``--sim`` is the ``conf/sim`` option; it defaults to
``pybullet_fast`` (1/1200 s), the physics step of every committed curve since issue 11, not to
the package's 1/4800 s. Rows do not record it: give each ``--sim`` its own ``--out``.
"""

from __future__ import annotations

import argparse
import csv
import fcntl
import itertools
import multiprocessing as mp
import time
from pathlib import Path

HERE = Path(__file__).parent
BODIES = {
    "nominal": [1.0, 1.0, 1.0, 1.0, 1.0, 1.0],
    "front_longer": [1.0, 1.0, 1.1, 1.0, 0.9, 1.0],
    "small_thick": [0.9, 0.9, 1.0, 1.1, 1.0, 1.1],
    "hind_longer": [1.0, 1.0, 0.9, 1.0, 1.1, 1.0],
    "large_thin": [1.1, 1.1, 1.0, 0.9, 1.0, 0.9],
}
"""The co-optimisation's five hand-set bodies (``coopt.yaml``), by name; any other body is
given as its six factors, ``--bodies 1.0,0.9,1.1,1.0,1.2,0.9``."""


def body_factors(body: str) -> list[float]:
    """The six morphology factors of a body named in :data:`BODIES` or spelled as factors."""
    if body in BODIES:
        return BODIES[body]
    factors = [float(v) for v in body.split(",")]
    if len(factors) != 6:
        raise SystemExit(f"body {body!r}: name one of {sorted(BODIES)} or give 6 factors")
    return factors


KEYS = ("agent", "body", "seed", "cpg")
SAMPLE_SIM = "pybullet_fast"
"""The ``conf/sim`` option (1/1200 s) of every committed curve and Table III sample since issue
11; ``table3.py`` and ``diagnose.py`` run at it too."""


def _setup(agent: str, cpg: str, body: str, sim: str = SAMPLE_SIM):
    """The agent config and env kwargs of ``agent`` (a conf/agent name, optionally with agent
    keys, ``dual_sac:gamma=0.9:gradient_steps=2``) on ``body`` at ``cpg``, physics ``sim``."""
    from hydra import compose, initialize_config_module
    from omegaconf import OmegaConf

    from cpgquad.config import env_kwargs_from_config, register_all
    from cpgquad.morphology import MORPHOLOGY_FIELDS

    register_all()
    values = zip(MORPHOLOGY_FIELDS, body_factors(body), strict=True)
    factors = [f"morphology.{n}={v}" for n, v in values]
    with initialize_config_module("cpgquad.conf", version_base="1.3"):
        name, *keys = agent.split(":")
        agent_keys = [f"agent.{key}" for key in keys]
        overrides = [f"agent={name}", *agent_keys, f"cpg={cpg}", f"sim={sim}", *factors]
        cfg = compose("train", overrides=overrides)
    return OmegaConf.to_object(cfg.agent), env_kwargs_from_config(cfg)[1]


def _append(path: Path, row: dict) -> None:
    from cpgquad.gaits.probe import KEEP_COLUMNS, PROBE_COLUMNS

    with path.open("a+", newline="") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)  # the jobs of the pool append to one file
        handle.seek(0)
        header = handle.readline().strip()  # an existing file keeps its columns
        names = header.split(",") if header else [*KEYS, *PROBE_COLUMNS, *KEEP_COLUMNS]
        writer = csv.DictWriter(handle, fieldnames=names, extrasaction="ignore")
        if not header:
            writer.writeheader()
        writer.writerow(row)


def _job(args: tuple) -> list[dict]:
    import torch as th

    from cpgquad.training import learning_curve

    agent_name, body, seed, cpg, sim, steps, every, episode_steps, validation, out = args
    th.set_num_threads(1)
    agent, env_kwargs = _setup(agent_name, cpg, body, sim)
    keys = dict(zip(KEYS, (agent_name, body, seed, cpg), strict=True))
    rows = learning_curve(
        agent, env_kwargs, seed, steps, every, episode_steps,
        on_row=lambda row: _append(Path(out), {**keys, **row}), validation=validation,
    )  # fmt: skip
    return [{**keys, **row} for row in rows]


def _classical_rows(bodies: list[str], cpg: str, sim: str) -> list[dict]:
    from cpgquad.gaits import CLASSICAL_GAITS
    from cpgquad.gaits.search import score_gait
    from cpgquad.rollouts import CandidateEvaluator, EvaluationProtocol

    rows = []
    for body in bodies:
        _, env_kwargs = _setup("dual_sac", cpg, body, sim)
        kwargs = {k: v for k, v in env_kwargs.items() if k != "morphology"}
        with CandidateEvaluator(kwargs, 100, 1.0) as evaluator:
            for name, phases in CLASSICAL_GAITS.items():
                s = score_gait(
                    evaluator, env_kwargs["morphology"], phases, EvaluationProtocol(), 100
                )
                rows.append({"agent": name, "body": body, "seed": "", "cpg": cpg, "rl_steps": 0,
                             **s.to_row()})  # fmt: skip
    return rows


def run(args: argparse.Namespace) -> None:
    """Every (agent, body, seed) job appends its rows to ``--out`` as it measures them (file
    locked per row), so a run stopped early keeps every probe done."""
    out = Path(args.out)
    if args.classical:
        for row in _classical_rows(args.bodies, args.cpg, args.sim):
            _append(out, row)
    jobs = [
        (agent, body, seed, args.cpg, args.sim, args.steps, args.every, args.episode_steps,
         args.validation, str(out))
        for seed, body, agent in itertools.product(args.seeds, args.bodies, args.agents)
    ]  # fmt: skip
    started = time.monotonic()
    with mp.get_context("spawn").Pool(args.jobs) as pool:
        for rows in pool.imap_unordered(_job, jobs):
            last = rows[-1]
            print(f"{time.monotonic() - started:7.0f} s  {last['agent']} {last['body']} "
                  f"seed {last['seed']}: {last['distance']:.3f} m", flush=True)  # fmt: skip


def plot(args: argparse.Namespace) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import pandas as pd

    learned, classical = _learned_and_classical(args.out)
    if args.classical_from:  # runs without --classical: the same bodies' rows from another file
        extra = _learned_and_classical(args.classical_from)[1]
        classical = pd.concat([classical, extra]).drop_duplicates(["body", "agent"])
    if args.kept:
        kept = kept_by_validation(learned)
        learned = pd.concat([learned, kept.assign(agent=kept["agent"] + " (kept)")])
    bodies = list(dict.fromkeys(learned["body"]))
    colours = {agent: f"C{i}" for i, agent in enumerate(sorted(learned["agent"].unique()))}
    figure, axes = plt.subplots(1, len(bodies), figsize=(4.5 * len(bodies), 3.6), sharey=True)
    for ax, body in zip(list(axes) if len(bodies) > 1 else [axes], bodies, strict=True):
        for agent, rows in learned[learned["body"] == body].groupby("agent"):
            curve = rows.groupby("rl_steps")["distance"].agg(["mean", "std", "count"])
            ax.plot(
                curve.index, curve["mean"], marker="o", color=colours[agent],
                label=f"{agent} (n={curve['count'].max()})",
            )  # fmt: skip
            ax.fill_between(curve.index, curve["mean"] - curve["std"].fillna(0),
                            curve["mean"] + curve["std"].fillna(0), alpha=0.2,
                            color=colours[agent])  # fmt: skip
        gaits = classical[classical["body"] == body]
        if len(gaits):
            best = gaits.loc[gaits["distance"].idxmax()]
            ax.axhline(best["distance"], ls="--", c="k", label=f"best classical ({best['agent']})")
        ax.set(title=body, xlabel="RL steps (CPG cycles)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    (axes[0] if len(bodies) > 1 else axes).set_ylabel("distance in 100 RL steps (m)")
    figure.tight_layout()
    figure.savefig(args.figure, dpi=120)
    print(f"wrote {args.figure}")


def _learned_and_classical(path: str):
    import pandas as pd

    table = pd.read_csv(path)
    classical = table[table["agent"].isin(["walk", "trot", "pace"])]
    return table[~table.index.isin(classical.index)], classical


def _print_table(learned, classical) -> None:
    steps = sorted(learned["rl_steps"].unique())
    print("| body | agent | " + " | ".join(f"{s} steps" for s in steps) + " |")
    print("| --- | --- |" + " --- |" * len(steps))
    for (body, agent), rows in learned.groupby(["body", "agent"], sort=False):
        stats = rows.groupby("rl_steps")["distance"].agg(["mean", "std", "count"])
        cells = [
            f"{stats.loc[s, 'mean']:.2f} ± {stats.loc[s, 'std']:.2f} ({stats.loc[s, 'count']})"
            if s in stats.index else "" for s in steps
        ]  # fmt: skip
        print(f"| {body} | {agent} | " + " | ".join(cells).replace("± nan ", "") + " |")
    for body, rows in classical.groupby("body", sort=False):
        gaits = ", ".join(
            f"{r.agent} {r.distance:.2f} ± {r.distance_sd:.2f}" for r in rows.itertuples()
        )
        print(f"| {body} | classical (5 rollouts) | {gaits} |" + " |" * (len(steps) - 1))


def summary(args: argparse.Namespace) -> None:
    """Markdown table: per body and agent, mean +- sd (n) over training seeds at each probe,
    and the classical gaits as scored in the same file."""
    _print_table(*_learned_and_classical(args.out))


def kept_by_validation(learned):
    """Per (agent, body, seed), each probe's row replaced by the row of the best probe so far
    by ``validation_distance`` (keeping its own ``rl_steps``): what a learner that kept its best
    gait by the validation seeds would report at each probe. Rows without validation dropped.

    This is ``LearnedGaitProbe``'s rule (the first best ``validation_distance`` so far) rebuilt
    from the rows, because most runs in ``curves_validation.csv`` (3 of the 5 dual_sac seeds, all
    gradient_steps=4 runs) were scored on the validation seeds before the probe wrote ``kept_*``."""
    import pandas as pd

    learned = learned.dropna(subset=["validation_distance"]).sort_values("rl_steps")
    kept = []
    for _, rows in learned.groupby(["agent", "body", "seed"], sort=False):
        validation = rows["validation_distance"].to_numpy()
        chosen = [rows.index[validation[: i + 1].argmax()] for i in range(len(rows))]
        kept.append(rows.loc[chosen].assign(rl_steps=rows["rl_steps"].to_numpy()))
    return pd.concat(kept) if kept else learned


def select(args: argparse.Namespace) -> None:
    """As ``summary``, but each training seed's value at a probe is the evaluation distance of
    its best gait so far by the validation seeds (``run --validation K``): the gait a learner
    would keep if it scored its probes on rollouts the report does not use."""
    learned, classical = _learned_and_classical(args.out)
    table = kept_by_validation(learned)
    _print_table(table.assign(agent=table["agent"] + " (kept by validation)"), classical)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    runner = sub.add_parser("run")
    runner.add_argument("--agents", nargs="+", default=["dual_sac", "dual_sac_paper"])
    runner.add_argument(
        "--bodies",
        nargs="+",
        default=["nominal", "front_longer", "small_thick"],
        help=f"one of {', '.join(BODIES)}, or six comma-separated factors",
    )
    runner.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2])
    runner.add_argument("--cpg", default="mg90s")
    runner.add_argument("--sim", default=SAMPLE_SIM, help="conf/sim option (see above)")
    runner.add_argument("--steps", type=int, default=3000)
    runner.add_argument("--every", type=int, default=500)
    runner.add_argument("--episode-steps", type=int, default=200)
    runner.add_argument("--jobs", type=int, default=2)
    runner.add_argument("--classical", action="store_true", help="also score walk/trot/pace")
    runner.add_argument(
        "--validation", type=int, default=0, metavar="K",
        help="also score each probed gait on K validation seeds (20000..) and report the gait "
        "kept by them (cpgquad.gaits.probe.LearnedGaitProbe; `select` tabulates it)",
    )  # fmt: skip
    runner.add_argument("--out", default=str(HERE / "curves.csv"))
    plotter = sub.add_parser("plot")
    plotter.add_argument("--out", default=str(HERE / "curves.csv"))
    plotter.add_argument("--figure", default=str(HERE / "curves.png"))
    plotter.add_argument(
        "--kept", action="store_true", help="also draw the gait each run keeps (see `select`)"
    )
    plotter.add_argument(
        "--classical-from", metavar="CSV", help="also take walk/trot/pace rows from this file"
    )
    summariser = sub.add_parser("summary")
    summariser.add_argument("--out", default=str(HERE / "curves.csv"))
    selector = sub.add_parser("select")
    selector.add_argument("--out", default=str(HERE / "curves.csv"))
    args = parser.parse_args()
    {"run": run, "plot": plot, "summary": summary, "select": select}[args.command](args)


if __name__ == "__main__":
    main()

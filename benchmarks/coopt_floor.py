"""One co-optimisation iteration against what its physics and its gradient steps must cost.

Runs a real ``cpgquad-coopt`` (composed from the package's configs, ``experiment=quick`` by
default) on one hand-set body plus two searched ones, and takes the middle iteration: it
trains on a searched body, evaluates it and searches the next one. Its wall time (the loop's
own ``time_iteration``) is divided by its floor, measured in the same process right after
(each rate the best of ``--repeats`` timings):

- physics: the iteration's mini-steps at the raw PyBullet rate with the state reads the
  observation needs (``benchmarks.env_throughput.raw_rate``); the share of the candidates and
  of the gait probes' scoring rollouts divided by the evaluation workers, which step them in
  parallel (a probe's gait read-out is one rollout);
- learning: its gradient steps at DualSAC's measured time per gradient step
  (``DualSAC.train`` on the run's own buffers).

Everything else (Python in the env and the loop, pipes to the workers, the GP, checkpoint,
tracking) is the overhead the ratio shows.

    python -m benchmarks.coopt_floor [--experiment quick] [override ...]

The last line is that ratio (target <= 1.3).
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import tempfile
import time
from pathlib import Path

import numpy as np
from hydra import compose, initialize_config_module

from benchmarks.env_throughput import raw_rate
from cpgquad.config import make_coopt, register_all
from cpgquad.coopt.timing import TIME_PARTS
from cpgquad.cpg import CPG
from cpgquad.gaits import CLASSICAL_GAITS


def rows(path: Path) -> list[dict]:
    with path.open(newline="") as handle:
        return list(csv.DictReader(handle))


def _time_gradient_steps(agent, steps: int) -> float:
    """Seconds per gradient step of ``agent`` over ``steps`` of them."""
    start = time.perf_counter()
    agent.train(steps, batch_size=agent.batch_size)
    return (time.perf_counter() - start) / steps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--experiment", default="quick")
    parser.add_argument("--grad-steps", type=int, default=100, help="timed gradient steps")
    parser.add_argument("--repeats", type=int, default=3, help="timings of each floor (best kept)")
    parser.add_argument("overrides", nargs="*", help="more cpgquad-coopt overrides")
    args = parser.parse_args()
    register_all()
    with initialize_config_module(config_module="cpgquad.conf", version_base="1.3"):
        cfg = compose(
            config_name="coopt",
            overrides=[
                f"experiment={args.experiment}",
                "iterations=2",
                "initial_morphologies=[[1,1,1,1,1,1]]",
                *args.overrides,
            ],
        )
    with tempfile.TemporaryDirectory() as tmp:
        run = make_coopt(cfg, Path(tmp) / "run", log=print)
        run.run()
        iterations = rows(Path(tmp) / "run" / "iterations.csv")
        candidates = rows(Path(tmp) / "run" / "candidates.csv")
        probes = rows(Path(tmp) / "run" / "probes.csv")
    row = iterations[1]
    settings, agent = run.settings, run.agent
    n = run.env_kwargs["cpg"].steps_per_cycle
    train_steps = int(row["timesteps"]) - int(iterations[0]["timesteps"])
    learning_starts = agent.learning_starts
    grad_steps = max(0, train_steps - max(0, learning_starts - int(iterations[0]["timesteps"])))
    # a rollout may end early with a fall: its horizon is an upper bound of its steps
    evaluation = settings.evaluation
    eval_steps = evaluation.horizon
    probed = sum(p["iteration"] == row["iteration"] for p in probes)
    read_out_steps = probed * evaluation.gait_steps  # one rollout each, in turn
    scored = probed * evaluation.validation_seeds + len(run.protocol.seeds)  # side by side
    probe_rollout_steps = scored * evaluation.gait_rollout_steps
    searched = [c for c in candidates if c["iteration"] == row["iteration"]]
    candidate_steps = sum(int(c["steps"]) for c in searched)
    workers = max(1, settings.evaluation.workers)

    cpg = CPG(**dataclasses.asdict(run.env_kwargs["cpg"]))
    targets = np.tile(cpg.cycle(CLASSICAL_GAITS["trot"]), (40, 1))
    # a floor is the fastest of a few timings: on a shared machine one timing can run at half
    # speed (an unlucky one made a quiet run's ratio 0.58)
    raw = max(
        raw_rate(targets, run.env_kwargs["robot"], run.env_kwargs["sim"], read_state=True)
        for _ in range(args.repeats)
    )
    agent.train(10, batch_size=agent.batch_size)  # warm-up
    per_grad = min(_time_gradient_steps(agent, args.grad_steps) for _ in range(args.repeats))

    floors = {
        "training": train_steps * n / raw + grad_steps * per_grad,
        "gait_probes": read_out_steps * n / raw + probe_rollout_steps * n / (raw * workers),
        "evaluation": eval_steps * n / raw,
        "search_rollouts": candidate_steps * n / (raw * workers),
    }
    print(
        f"iteration {row['iteration']}: {train_steps} RL steps trained ({grad_steps} gradient "
        f"steps at {1e3 * per_grad:.2f} ms), {len(searched)} candidates ({candidate_steps} RL "
        f"steps over {workers} workers), {probed} gait probes ({read_out_steps} RL steps read "
        f"off, {probe_rollout_steps} scoring); raw + state reads {raw:.0f} mini-steps/s, N = {n}"
    )
    for part in TIME_PARTS:
        seconds = float(row[f"time_{part}"])
        floor = floors.get(part)
        versus = f"floor {floor:8.2f} s  ratio {seconds / floor:5.2f}" if floor else "no floor"
        print(f"  {part:17s} {seconds:8.2f} s   {versus}")
    total = float(row["time_iteration"])
    floor = sum(floors.values())
    print(f"  {'iteration':17s} {total:8.2f} s   floor {floor:8.2f} s")
    print(f"co-optimisation iteration wall time / (physics + gradient steps) = {total / floor:.3f}")


if __name__ == "__main__":
    main()

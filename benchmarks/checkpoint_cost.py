"""Checkpoint cost over a run whose D_pop grows 10x: last checkpoint / first one.

A co-optimisation checkpoints after every outer iteration: ``model.zip``, the replay buffers
(D_pop keeps every transition of the run, D_ind only the current body's), the tables and
``gait.json`` it publishes, and the commit that drops what the new checkpoint no longer needs.
This benchmark runs that sequence through the real :class:`~cpgquad.coopt.run_folder.RunFolder`
and ``DualSAC.save_replay_buffers`` on ``--iterations`` bodies of ``--rows`` transitions each
(random transitions written into the buffers directly: the benchmark measures persistence, not
learning), so D_pop grows from ``rows`` to ``iterations x rows``. For context it also times the
whole-file save of the filled buffers (what every checkpoint used to write) at the first and the
last iteration.

    python -m benchmarks.checkpoint_cost [--rows 1000] [--iterations 10] [--rounds 3]

The last line is the ratio of the last checkpoint's time to the first one's (median over
rounds; 1 = a cost that does not grow with the run).
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch as th

from cpgquad import CPG_ENV_ID, Morphology
from cpgquad.agents import DualSAC, MorphologyPolicy
from cpgquad.agents.buffers import stored_size
from cpgquad.coopt.run_folder import RunFolder
from cpgquad.gaits import CLASSICAL_GAITS, GaitRecord


def add_rows(model: DualSAC, rows: int, rng: np.random.Generator) -> None:
    obs_dim = model.observation_space.shape[0]
    act_dim = model.action_space.shape[0]
    for _ in range(rows):
        obs, next_obs = rng.standard_normal((2, 1, obs_dim)).astype(np.float32)
        action = rng.uniform(-1, 1, (1, act_dim)).astype(np.float32)
        for buffer in (model.pop_replay_buffer, model.replay_buffer):
            buffer.add(obs, next_obs, action, np.zeros(1), np.zeros(1), [{}])


def whole_file_save(model: DualSAC, path: Path) -> float:
    start = time.perf_counter()
    arrays = {
        f"{role}_{name}": getattr(buffer, name)[: stored_size(buffer)]
        for role, buffer in (("pop", model.pop_replay_buffer), ("ind", model.replay_buffer))
        for name in ("observations", "next_observations", "actions", "rewards", "dones")
    }
    np.savez(path, **arrays)
    return time.perf_counter() - start


def one_run(rows: int, iterations: int, seed: int) -> tuple[list[float], list[float]]:
    """Checkpoint times and whole-file times of one run, one per iteration."""
    rng = np.random.default_rng(seed)
    model = DualSAC(
        MorphologyPolicy,
        gym.make(CPG_ENV_ID),
        buffer_size=rows,
        pop_buffer_size=rows * iterations,
        device="cpu",
        seed=seed,
    )
    checkpoint_times, whole_times = [], []
    with tempfile.TemporaryDirectory() as tmp:
        folder = RunFolder(Path(tmp) / "run")
        for iteration in range(iterations):
            model.replay_buffer.reset()  # D_ind holds the current body only
            add_rows(model, rows, rng)
            start = time.perf_counter()
            checkpoint = folder.checkpoint_dir(iteration)
            checkpoint.mkdir(parents=True)
            model.save(checkpoint / "model.zip")
            model.save_replay_buffers(checkpoint, folder.replay_log)
            # the small files the loop publishes with every checkpoint (empty tables here)
            GaitRecord.create(Morphology(), CLASSICAL_GAITS["trot"]).save(checkpoint / "gait.json")
            folder.write_tables(checkpoint, [], [], [])
            folder.commit_checkpoint(iteration, {"completed_iterations": iteration + 1})
            checkpoint_times.append(time.perf_counter() - start)
            whole_times.append(whole_file_save(model, Path(tmp) / "whole.npz"))
    return checkpoint_times, whole_times


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", type=int, default=1000, help="transitions per body")
    parser.add_argument("--iterations", type=int, default=10, help="bodies (D_pop growth)")
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    th.set_num_threads(1)
    ratios, whole_ratios = [], []
    for round_index in range(args.rounds):
        times, whole = one_run(args.rows, args.iterations, seed=round_index)
        # first and last as the mean of two neighbours: one checkpoint is a short, noisy event
        first, last = statistics.mean(times[:2]), statistics.mean(times[-2:])
        ratios.append(last / first)
        whole_ratios.append(statistics.mean(whole[-2:]) / statistics.mean(whole[:2]))
        print(
            f"round {round_index}: checkpoint {1e3 * first:7.1f} ms at D_pop {args.rows} rows, "
            f"{1e3 * last:7.1f} ms at {args.rows * args.iterations} | whole-file buffers "
            f"{1e3 * whole[0]:7.1f} -> {1e3 * whole[-1]:7.1f} ms"
        )
    print(f"whole-file buffer save, last / first: {statistics.median(whole_ratios):.2f} (context)")
    print(
        f"checkpoint cost, last / first over a {args.iterations}x D_pop growth: "
        f"{statistics.median(ratios):.2f}"
    )


if __name__ == "__main__":
    main()

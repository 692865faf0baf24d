"""Swarm size against the surrogate value it finds, for ``optimizer=coadapt``.

Loads a co-optimisation checkpoint (DualSAC and its D_pop), then runs the co-adaptation search
(:class:`~cpgquad.search.coadapt.CoadaptSearcher`, exactly as the outer loop does) for each
swarm size and several seeds. Each search scores particles on its own ``--start-states``
states, drawn as in a run; the xi it chooses is then scored on one common, larger set of
``--reference-states`` states from D_pop, so that values are comparable across seeds and sizes.
For every size it prints that reference value (mean and range over seeds; higher is better),
how far the mean is below the best value any run found, the spread of the chosen bodies, and
the wall time of a search.

    python -m benchmarks.coadapt_tradeoff <run>/checkpoints/iter-NNNN \
        [--sizes 50x20 100x30 200x50 700x250] [--seeds 3]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from cpgquad.agents import DualSAC
from cpgquad.morphology import MorphologyBounds
from cpgquad.search.coadapt import CoadaptSearcher, QSurrogate, draw_start_states


def swarm_size(text: str) -> tuple[int, int]:
    """``"700x250"`` -> (700, 250)."""
    try:
        particles, generations = (int(part) for part in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"swarm size {text!r} must be PARTICLESxGENERATIONS, e.g. 700x250"
        ) from None
    return particles, generations


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("checkpoint", type=Path, help="a run's checkpoints/iter-NNNN folder")
    parser.add_argument(
        "--sizes", type=swarm_size, nargs="+", default=[(50, 20), (100, 30), (200, 50), (700, 250)]
    )
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--start-states", type=int, default=32)
    parser.add_argument("--reference-states", type=int, default=1024)
    args = parser.parse_args()
    if not (args.checkpoint / "model.zip").is_file():
        parser.error(f"{args.checkpoint} has no model.zip: pass a checkpoints/iter-NNNN folder")
    agent = DualSAC.load(args.checkpoint / "model.zip", device="cpu")
    agent.load_replay_buffers(args.checkpoint)
    reference = QSurrogate(
        agent.pop_policy,
        draw_start_states(
            agent.pop_replay_buffer, args.reference_states, np.random.default_rng(12345)
        ),
    )

    results = {}
    for particles, generations in args.sizes:
        values, bodies, seconds = [], [], []
        for seed in range(args.seeds):
            searcher = CoadaptSearcher(
                MorphologyBounds(),
                seed=seed,
                particles=particles,
                generations=generations,
                start_states=args.start_states,
            )
            start = time.perf_counter()
            searcher.begin(0, agent)
            seconds.append(time.perf_counter() - start)
            chosen = searcher.best().to_array()
            values.append(float(reference(chosen[None])[0]))
            bodies.append(chosen)
        results[(particles, generations)] = (np.array(values), np.array(bodies), seconds)

    best = max(v.max() for v, _, _ in results.values())
    print(f"checkpoint {args.checkpoint}; best surrogate value found by any run: {best:.3f}")
    print(
        "particles x generations | fitness mean (min..max) | below best | xi spread | s/search"
        " | mean chosen xi"
    )
    for (particles, generations), (values, bodies, seconds) in results.items():
        print(
            f"{particles:>9} x {generations:<11} | {values.mean():9.3f} "
            f"({values.min():.3f}..{values.max():.3f}) | {best - values.mean():10.3f} | "
            f"{bodies.std(axis=0).max():9.3f} | {np.mean(seconds):8.1f} | "
            + " ".join(f"{x:.2f}" for x in bodies.mean(axis=0))
        )


if __name__ == "__main__":
    main()

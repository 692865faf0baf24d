"""The run folder of a co-optimisation: tidy CSV tables and checkpoints, crash-safe.

Layout (one Hydra output folder per run)::

    .hydra/                 the composed config (Hydra)
    iterations.csv          one row per completed outer iteration (ITERATION_COLUMNS)
    candidates.csv          one row per evaluated candidate (CANDIDATE_COLUMNS)
    gait.json               the best morphology so far with its learned gait
    checkpoints/latest.json points at the last complete checkpoint
    checkpoints/iter-NNNN/  model.zip, replay buffers, state.json

Every file is replaced atomically, and the checkpoint pointer moves only after everything it
points to is on disk, so a run killed at any moment resumes from its last completed iteration.
"""

from __future__ import annotations

import csv
import json
import shutil
from collections.abc import Sequence
from pathlib import Path

from cpgquad.atomic import atomic_write, write_table
from cpgquad.errors import ConfigError
from cpgquad.gaits import PHASE_NAMES
from cpgquad.morphology import XI_COLUMNS

ITERATION_COLUMNS = [
    "iteration",  # 0-based outer iteration (Algorithm 1, line 2)
    "phase",  # "init" (hand-set morphology) or "search" (chosen by the optimizer)
    *XI_COLUMNS,  # the morphology trained on in this iteration
    "fitness",  # F(pi_pop, xi) after training, eq 30
    "episode_return",  # undiscounted return of that pi_pop rollout
    "distance",  # m covered in that rollout
    "energy",  # sum of |theta|^2 over its mini-steps
    "training_return",  # mean return of the training episodes finished in this iteration
    "training_episodes",  # how many finished
    *PHASE_NAMES,  # phase_fl ... phase_hr: the gait pi_ind settles on (rad)
    "candidates",  # how many candidates the search evaluated after this iteration
    "best_candidate_fitness",  # the fitness of xi_new among them (nan if none)
    "timesteps",  # total RL steps collected so far
    "wall_time",  # s since the run started (excluding time before a resume)
]
CANDIDATE_COLUMNS = [
    "iteration",  # the outer iteration whose search evaluated it
    "candidate",  # index within that search, in evaluation order
    "optimizer",  # the searcher's name
    *XI_COLUMNS,
    "fitness",
    "episode_return",
    "distance",
    "energy",
    "steps",
    "fell",
]

LATEST = "latest.json"


def _read(path: Path) -> list[dict]:
    if not path.exists():
        return []
    with path.open(newline="") as handle:
        return list(csv.DictReader(handle))


class RunFolder:
    """Read and write one run's results."""

    def __init__(self, root: str | Path) -> None:
        self.root = Path(root)
        self.checkpoints = self.root / "checkpoints"

    @property
    def iterations_csv(self) -> Path:
        return self.root / "iterations.csv"

    @property
    def candidates_csv(self) -> Path:
        return self.root / "candidates.csv"

    @property
    def gait_json(self) -> Path:
        return self.root / "gait.json"

    def write_tables(self, iterations: Sequence[dict], candidates: Sequence[dict]) -> None:
        """Replace both CSV tables (atomically) with these rows."""
        write_table(self.candidates_csv, CANDIDATE_COLUMNS, candidates)
        write_table(self.iterations_csv, ITERATION_COLUMNS, iterations)

    def read_tables(self, completed: int) -> tuple[list[dict], list[dict]]:
        """The rows of the first ``completed`` iterations (later rows of a crash are dropped)."""
        return tuple(  # type: ignore[return-value]
            [row for row in _read(path) if int(row["iteration"]) < completed]
            for path in (self.iterations_csv, self.candidates_csv)
        )

    def checkpoint_dir(self, iteration: int) -> Path:
        return self.checkpoints / f"iter-{iteration:04d}"

    def commit_checkpoint(self, iteration: int, state: dict) -> None:
        """Publish ``checkpoint_dir(iteration)`` (already filled) as the latest; drop older ones."""
        folder = self.checkpoint_dir(iteration)
        atomic_write(folder / "state.json", json.dumps(state, indent=2))
        atomic_write(self.checkpoints / LATEST, json.dumps({"folder": folder.name}))
        for old in self.checkpoints.glob("iter-*"):
            if old.name != folder.name:
                shutil.rmtree(old, ignore_errors=True)

    def latest_checkpoint(self) -> tuple[Path, dict] | None:
        """(folder, state) of the last complete checkpoint, or None for a fresh run."""
        pointer = self.checkpoints / LATEST
        if not pointer.exists():
            return None
        try:
            folder = self.checkpoints / json.loads(pointer.read_text())["folder"]
            state = json.loads((folder / "state.json").read_text())
        except (OSError, ValueError, KeyError) as err:
            raise ConfigError(f"checkpoint in {self.checkpoints} is unreadable: {err}") from None
        return folder, state

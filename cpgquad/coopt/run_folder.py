"""The run folder of a co-optimisation: tidy CSV tables and checkpoints, crash-safe.

Layout (one Hydra output folder per run)::

    .hydra/                 the composed config (Hydra)
    iterations.csv          one row per completed outer iteration (ITERATION_COLUMNS)
    candidates.csv          one row per evaluated candidate (CANDIDATE_COLUMNS)
    gait.json               the best morphology so far with its learned gait
    job.json                the run's configuration (written before any work), its SLURM
                            job id, and the overrides each resume applied
    .lock                   held (``flock``) by the one process running or resuming the run
    checkpoints/latest.json points at the last complete checkpoint
    checkpoints/iter-NNNN/  model.zip, replay buffers, state.json

Every file is replaced atomically, and the checkpoint pointer moves only after everything it
points to is on disk, so a run killed at any moment resumes from its last completed iteration.
"""

from __future__ import annotations

import contextlib
import csv
import fcntl
import io
import json
import os
import shutil
from collections.abc import Iterator, Sequence
from pathlib import Path

from cpgquad.atomic import atomic_write
from cpgquad.coopt.requeue import JOB_FILE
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
LOCK = ".lock"


def _table(columns: Sequence[str], rows: Sequence[dict]) -> str:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(columns), lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return buffer.getvalue()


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

    @property
    def job_json(self) -> Path:
        return self.root / JOB_FILE

    def holds_run(self) -> bool:
        """Whether a run was started here (its job record, a checkpoint or a table exists)."""
        return any(
            path.exists()
            for path in (self.job_json, self.checkpoints / LATEST, self.iterations_csv)
        )

    def read_job(self) -> dict | None:
        """The job record (``job.json``), or None if the run predates it or none started."""
        if not self.job_json.exists():
            return None
        try:
            job = json.loads(self.job_json.read_text())
        except (OSError, ValueError) as err:
            raise ConfigError(f"{str(self.job_json)!r} is unreadable ({err})") from None
        if not isinstance(job, dict) or not isinstance(job.get("config"), dict):
            raise ConfigError(f"{str(self.job_json)!r} holds no run configuration")
        return job

    def write_job(self, job: dict) -> None:
        atomic_write(self.job_json, json.dumps(job, indent=2))

    @contextlib.contextmanager
    def lock(self) -> Iterator[None]:
        """Hold the folder's exclusive lock; a second holder gets a :class:`ConfigError`.

        The lock is an ``flock`` on ``.lock``: the kernel releases it when the process ends,
        however it ends, so a killed run never leaves the folder locked.
        """
        self.root.mkdir(parents=True, exist_ok=True)
        fd = os.open(self.root / LOCK, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                holder = os.pread(fd, 32, 0).decode(errors="replace").strip() or "unknown"
                raise ConfigError(
                    f"run folder {str(self.root)!r} is in use by another process (pid "
                    f"{holder}); a run folder holds one run at a time: wait for it to end"
                ) from None
            os.ftruncate(fd, 0)
            os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
            yield
        finally:
            os.close(fd)

    def write_tables(self, iterations: Sequence[dict], candidates: Sequence[dict]) -> None:
        """Replace both CSV tables (atomically) with these rows."""
        atomic_write(self.candidates_csv, _table(CANDIDATE_COLUMNS, candidates))
        atomic_write(self.iterations_csv, _table(ITERATION_COLUMNS, iterations))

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

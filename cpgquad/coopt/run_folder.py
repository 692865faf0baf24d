"""The run folder of a co-optimisation: tidy CSV tables and checkpoints, crash-safe.

Layout (one Hydra output folder per run)::

    .hydra/                 the composed config (Hydra)
    iterations.csv          one row per completed outer iteration (ITERATION_COLUMNS)
    candidates.csv          one row per evaluated candidate (CANDIDATE_COLUMNS)
    probes.csv              one row per probe of a body's learned gait (PROBE_COLUMNS)
    gait.json               the best morphology so far with its learned gait
    job.json                the run's configuration (written before any work), its SLURM
                            job id, and the overrides each resume applied
    .lock                   held (``flock``) by the one process running or resuming the run
    checkpoints/latest.json points at the last complete checkpoint
    checkpoints/iteration-NNNN/  model.zip, replay_buffers.json (the buffers' manifest),
                            copies of the tables, gait.json and optuna.journal, and
                            state.json (with every other file's checksum)
    checkpoints/replay/     the replay buffers' append-only chunk log (pop/, ind/)

Iterations are numbered from 0 everywhere a user sees them: the ``iteration`` column, the
checkpoint folders ``iteration-NNNN`` (the iteration they complete), the Optuna studies
``iteration-NNNN`` and the progress line ``iteration N (k/total)``. Runs written before this
naming have ``iter-NNNN`` checkpoints (same numbers): they resume as they are, and their next
checkpoint is the first ``iteration-NNNN``.

Every file is replaced atomically, and the checkpoint pointer moves only after everything it
points to is on disk, so a run killed at any moment resumes from its last completed iteration.
The tables, ``gait.json`` and the journal in the run folder are copies of the checkpoint's:
on resume (:meth:`RunFolder.restore`) the checkpoint's files are checked against their
checksums, and a run-folder copy that differs from the checkpoint's is put back from it.
Replay-buffer chunks are only ever added; those the latest manifest no longer lists are
deleted once the pointer has moved past them.
"""

from __future__ import annotations

import contextlib
import csv
import hashlib
import json
import shutil
from collections.abc import Sequence
from pathlib import Path

from cpgquad.agents.buffers import prune_log, read_manifest
from cpgquad.agents.dual_sac import REPLAY_MANIFEST
from cpgquad.atomic import atomic_write, write_table
from cpgquad.coopt.requeue import JOB_FILE
from cpgquad.coopt.timing import TIME_COLUMNS
from cpgquad.errors import ConfigError
from cpgquad.folder_lock import folder_lock
from cpgquad.gaits import PHASE_NAMES
from cpgquad.morphology import XI_COLUMNS
from cpgquad.search.study import JOURNAL

ITERATION_COLUMNS = [
    "iteration",  # 0-based outer iteration (Algorithm 1, line 2)
    "phase",  # "init" (hand-set morphology) or "search" (chosen by the optimizer)
    *XI_COLUMNS,  # the morphology trained on in this iteration
    "fitness",  # F(pi_pop, xi) after training, eq 30
    "episode_return",  # undiscounted return of that pi_pop rollout
    "distance",  # m covered in that rollout
    "energy",  # sum of |theta|^2 over its mini-steps (the paper's term)
    "mechanical_energy",  # J; the motors' sum |tau qd| dt over its physics steps
    "cost_of_transport",  # mechanical_energy / (m g |distance|); inf if it did not move
    "training_return",  # mean return of the training episodes finished in this iteration
    "training_episodes",  # how many finished
    *PHASE_NAMES,  # phase_fl ... phase_hr: the body's learned gait, the probe it kept (rad)
    "gait_distance",  # m that gait covers in evaluation.gait_rollout_steps RL steps, mean over
    "gait_distance_sd",  # the 5 evaluation seeds, and its sample sd
    "gait_validation_distance",  # its mean over the validation seeds, which chose it
    "gait_rl_steps",  # RL steps into the body's training at which it was read off
    "candidates",  # how many candidates the search evaluated after this iteration
    "best_candidate_fitness",  # the fitness of xi_new among them (nan if none)
    "timesteps",  # total RL steps collected so far
    "wall_time",  # s since the run started (excluding time before a resume)
    *TIME_COLUMNS,  # time_<part>: s of this iteration spent in each part (coopt.timing)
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
    "mechanical_energy",
    "cost_of_transport",
]
PROBE_COLUMNS = [
    "iteration",  # the outer iteration whose training the probe ran in
    "rl_steps",  # RL steps into that body's training
    *PHASE_NAMES,  # the learned gait of pi_ind there
    "validation_distance",  # m, mean over the validation seeds (empty without them)
    "validation_distance_sd",
    "kept_rl_steps",  # the probe kept so far (the best by the validation seeds)
]

LATEST = "latest.json"
STATE = "state.json"
TABLES = ("iterations.csv", "candidates.csv", "probes.csv")
CHECKPOINT_PREFIXES = ("iteration-", "iter-")
"""Checkpoint folder names: ``iteration-NNNN``, and ``iter-NNNN`` of runs from before it."""
PUBLISHED = (*TABLES, "gait.json")
"""Files a checkpoint holds and the run folder shows a copy of."""


def digest(path: Path) -> str:
    """The SHA-256 of a file's bytes."""
    sha = hashlib.sha256()
    with path.open("rb") as handle:
        while chunk := handle.read(1 << 20):
            sha.update(chunk)
    return sha.hexdigest()


def _copy(source: Path, target: Path) -> None:
    atomic_write(target, lambda handle: handle.write(source.read_bytes()))


def _journal_is_whole(path: Path) -> bool:
    """Whether every line of an Optuna journal is a whole JSON record."""
    text = path.read_bytes()
    if text and not text.endswith(b"\n"):
        return False
    try:
        for line in text.splitlines():
            json.loads(line)
    except ValueError:
        return False
    return True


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

    def lock(self) -> contextlib.AbstractContextManager[None]:
        """Hold the folder's exclusive lock (:func:`~cpgquad.folder_lock.folder_lock`); a
        second holder gets a :class:`ConfigError`."""
        return folder_lock(self.root, "one run")

    def write_tables(
        self,
        folder: Path,
        iterations: Sequence[dict],
        candidates: Sequence[dict],
        probes: Sequence[dict],
    ) -> None:
        """Write the CSV tables (atomically) into the checkpoint ``folder``."""
        write_table(folder / TABLES[2], PROBE_COLUMNS, probes)
        write_table(folder / TABLES[1], CANDIDATE_COLUMNS, candidates)
        write_table(folder / TABLES[0], ITERATION_COLUMNS, iterations)

    def read_tables(self, folder: Path) -> tuple[list[dict], list[dict], list[dict]]:
        """The rows of the tables of the checkpoint ``folder`` (checked by :meth:`restore`):
        iterations, candidates and probes (none in a checkpoint from before ``probes.csv``)."""
        return _read(folder / TABLES[0]), _read(folder / TABLES[1]), _read(folder / TABLES[2])

    @property
    def replay_log(self) -> Path:
        """Where the replay buffers' chunks go (shared by the checkpoints, append-only)."""
        return self.checkpoints / "replay"

    def checkpoint_dir(self, iteration: int) -> Path:
        """Where the checkpoint completing 0-based ``iteration`` goes: ``iteration-NNNN``."""
        return self.checkpoints / f"{CHECKPOINT_PREFIXES[0]}{iteration:04d}"

    def _checkpoint_folders(self) -> list[Path]:
        """Every checkpoint folder, of either naming."""
        return [
            folder
            for prefix in CHECKPOINT_PREFIXES
            for folder in self.checkpoints.glob(f"{prefix}[0-9]*")
        ]

    def commit_checkpoint(self, iteration: int, state: dict) -> None:
        """Publish ``checkpoint_dir(iteration)`` (already filled) as the latest; drop older ones.

        The journal is copied in, every file's checksum recorded in ``state.json``, the
        pointer moved, and then the tables and ``gait.json`` copied out to the run folder.
        """
        folder = self.checkpoint_dir(iteration)
        journal = self.root / JOURNAL
        if journal.exists():
            _copy(journal, folder / JOURNAL)
        files = {
            str(path.relative_to(folder)): digest(path)
            for path in sorted(folder.rglob("*"))
            if path.is_file() and path.name != STATE and not path.name.endswith(".tmp")
        }
        atomic_write(folder / STATE, json.dumps({**state, "files": files}, indent=2))
        atomic_write(self.checkpoints / LATEST, json.dumps({"folder": folder.name}))
        for name in PUBLISHED:
            _copy(folder / name, self.root / name)
        for old in self._checkpoint_folders():
            if old.name != folder.name:
                shutil.rmtree(old, ignore_errors=True)
        if (folder / REPLAY_MANIFEST).exists():
            prune_log(self.replay_log, read_manifest(folder / REPLAY_MANIFEST))

    def latest_checkpoint(self) -> tuple[Path, dict] | None:
        """(folder, state) of the last complete checkpoint, or None for a fresh run."""
        pointer = self.checkpoints / LATEST
        if not pointer.exists():
            return None
        path = pointer
        try:
            folder = self.checkpoints / str(json.loads(pointer.read_text())["folder"])
            path = folder / STATE
            state = json.loads(path.read_text())
        except (OSError, ValueError, KeyError, TypeError) as err:
            message = " ".join(str(err).split())
            raise ConfigError(f"checkpoint file {str(path)!r} is unreadable ({message})") from None
        if not isinstance(state, dict):
            raise ConfigError(f"{str(path)!r} holds no checkpoint state")
        return folder, state

    def clean(self) -> None:
        """Remove what a killed process leaves: temporary files, Optuna's journal lock and
        unpublished checkpoints (call it holding :meth:`lock`)."""
        for tmp in (*self.root.glob(".*.tmp"), *self.checkpoints.rglob(".*.tmp")):
            tmp.unlink(missing_ok=True)
        # Optuna's journal lock (a symlink); the folder's lock says no one else writes there
        (self.root / f"{JOURNAL}.lock").unlink(missing_ok=True)
        pointer = self.checkpoints / LATEST
        try:
            latest = json.loads(pointer.read_text())["folder"] if pointer.exists() else None
        except (OSError, ValueError, KeyError, TypeError):
            return  # latest_checkpoint names the damage; nothing is removed on a guess
        for folder in self._checkpoint_folders():
            if folder.name != latest:
                shutil.rmtree(folder, ignore_errors=True)

    def restore(self, latest: tuple[Path, dict] | None) -> list[str]:
        """Check the checkpoint and make the run folder's copies match it; returns warnings.

        Without a checkpoint (a run stopped in its first iteration) the tables, ``gait.json``
        and the journal are removed: the run restarts at iteration 0. A checkpoint file that
        is missing or fails its checksum, or a state that does not fit the tables, cannot be
        repaired: :class:`ConfigError` names the file.
        """
        warnings: list[str] = []
        if latest is None:
            for name in (*PUBLISHED, JOURNAL):
                (self.root / name).unlink(missing_ok=True)
            return warnings
        folder, state = latest
        state_file = str(folder / STATE)
        completed = state.get("completed_iterations")
        total = state.get("total_iterations")
        if (
            not isinstance(completed, int)
            or not isinstance(total, int)
            or not 1 <= completed <= total
            or folder.name not in {f"{p}{completed - 1:04d}" for p in CHECKPOINT_PREFIXES}
        ):
            raise ConfigError(
                f"{state_file!r}: completed_iterations = {completed!r} does not fit "
                f"{folder.name} and total_iterations = {total!r}; the checkpoint is damaged"
            )
        for name, expected in (state.get("files") or {}).items():
            path = folder / name
            if not path.is_file() or digest(path) != expected:
                raise ConfigError(
                    f"{str(path)!r} is missing or does not match its checksum in {state_file!r};"
                    " the checkpoint cannot be used: restore the file or start a new run"
                )
        rows = len(_read(folder / TABLES[0]))
        if rows != completed:
            raise ConfigError(
                f"{str(folder / TABLES[0])!r} holds {rows} rows, {state_file!r} says "
                f"{completed} iterations finished; the checkpoint is damaged"
            )
        for name in PUBLISHED:
            copy, shown = folder / name, self.root / name
            if copy.is_file() and (not shown.is_file() or digest(shown) != digest(copy)):
                _copy(copy, shown)
                warnings.append(f"{shown} did not match checkpoint {folder.name}: restored")
        journal, saved = self.root / JOURNAL, folder / JOURNAL
        if saved.is_file():
            # what the journal holds past the checkpoint is the search being repeated
            whole = journal.is_file() and _journal_is_whole(journal)
            if not whole or not journal.read_bytes().startswith(saved.read_bytes()):
                warnings.append(f"{journal} was missing, torn or truncated: rebuilt from "
                                f"checkpoint {folder.name}")  # fmt: skip
            _copy(saved, journal)
        else:
            journal.unlink(missing_ok=True)
        return warnings

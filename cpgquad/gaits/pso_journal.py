"""The gait search's journal in its run folder, so a stopped search continues where it was.

A PSO search at the paper's size (30 particles x 100 generations, 3000 rollouts) takes about
80 CPU-minutes here. After every generation the journal rewrites ``pso_trials.csv`` (every
rollout so far, one row each, with all of its measures) atomically, and ``pso_search.json``
records what the search is (the body and the env, the rollout length and seed, the swarm's
size, seed and starting gaits). A search started again in the same folder
(``hydra.run.dir=<folder>``) reads both: the generations on disk are replayed without a
rollout (the swarm is a function of its seed and the values told, so it asks for the same
positions, which is checked), and the search continues from the first generation that is
missing. A folder that holds a search with other inputs is refused before any rollout;
``iterations`` may differ, so a finished search can be extended. A search holds the folder's
lock (:meth:`PSOJournal.lock`) while it runs, so a second one started there is refused.
"""

from __future__ import annotations

import contextlib
import csv
import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from cpgquad.atomic import atomic_write, write_table
from cpgquad.errors import ConfigError
from cpgquad.folder_lock import folder_lock
from cpgquad.gaits.classical import PHASE_NAMES
from cpgquad.gaits.search import PSOTrial
from cpgquad.json_data import plain
from cpgquad.rollouts.evaluation import TABLE_COLUMNS, Evaluation

TRIALS_FILE = "pso_trials.csv"
SEARCH_FILE = "pso_search.json"
TRIAL_COLUMNS = ("generation", "particle", *PHASE_NAMES, *TABLE_COLUMNS)
"""``pso_trials.csv``: a particle's position and every measure of its rollout."""


def _trial(row: Mapping[str, str]) -> PSOTrial:
    """A ``pso_trials.csv`` row read back (its floats are written exactly)."""
    phases = tuple(float(row[name]) for name in PHASE_NAMES)
    generation, particle = int(row["generation"]), int(row["particle"])
    return PSOTrial(generation, particle, phases, Evaluation.from_row(row))  # type: ignore[arg-type]


class PSOJournal:
    """``pso_trials.csv`` and ``pso_search.json`` in ``run_dir`` of the gait search of
    :func:`~cpgquad.gaits.search.pso_gait_search` on the env of ``env_kwargs`` (the body
    included), with ``steps``-step rollouts reset with ``rollout_seed``, ``particles``
    particles, swarm seed ``swarm_seed`` and the ``initial`` gaits (module doc)."""

    def __init__(
        self,
        run_dir: str | Path,
        *,
        env_kwargs: Mapping[str, Any],
        steps: int,
        rollout_seed: int,
        particles: int,
        swarm_seed: int,
        initial: Mapping[str, Sequence[float]] | None,
    ) -> None:
        self.run_dir = Path(run_dir)
        self.search = plain(
            {
                "env": env_kwargs,
                "steps": steps,
                "rollout_seed": rollout_seed,
                "particles": particles,
                "swarm_seed": swarm_seed,
                "initial": initial or {},
            }
        )
        self._rows: list[dict[str, Any]] = []

    def lock(self) -> contextlib.AbstractContextManager[None]:
        """Hold the folder's exclusive lock (:func:`~cpgquad.folder_lock.folder_lock`) from
        :meth:`read` to the last :meth:`append`; a second holder gets a :class:`ConfigError`."""
        return folder_lock(self.run_dir, "one PSO search")

    def read(self) -> list[PSOTrial]:
        """The trials of the generations a search in this folder finished (none for a new
        folder); a :class:`ConfigError` if they belong to another search."""
        described, trials = self.run_dir / SEARCH_FILE, self.run_dir / TRIALS_FILE
        if not described.is_file():
            if trials.is_file():
                raise ConfigError(
                    f"{trials} has no {SEARCH_FILE} beside it, so what search it belongs to is "
                    "unknown; run in another folder"
                )
            return []
        saved = json.loads(described.read_text())
        differ = sorted(k for k in {*saved, *self.search} if saved.get(k) != self.search.get(k))
        if differ:
            raise ConfigError(
                f"{self.run_dir} holds a PSO search with other {', '.join(differ)} than this "
                f"one ({SEARCH_FILE}); run in another folder, or with the same settings to "
                "continue it"
            )
        if not trials.is_file():  # stopped between writing the two files of generation 0
            return []
        with trials.open(newline="") as handle:
            self._rows = list(csv.DictReader(handle))
        return [_trial(row) for row in self._rows]

    def append(self, generation: Sequence[PSOTrial]) -> None:
        """Add one finished generation: both files are replaced atomically."""
        if not self._rows:
            atomic_write(self.run_dir / SEARCH_FILE, json.dumps(self.search, indent=1) + "\n")
        self._rows += [
            {
                "generation": t.generation,
                "particle": t.particle,
                **dict(zip(PHASE_NAMES, t.phases, strict=True)),
                **t.evaluation.to_row(TABLE_COLUMNS),
            }
            for t in generation
        ]
        write_table(self.run_dir / TRIALS_FILE, TRIAL_COLUMNS, self._rows)

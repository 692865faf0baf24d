"""Searchers that keep each outer iteration's search as an Optuna study.

A bound searcher (:meth:`~cpgquad.search.base.MorphologySearcher.bind`) writes to
``<run>/optuna.journal`` (``optuna.storages.JournalStorage`` with a ``JournalFileBackend``), one
study per outer iteration named ``iteration-NNNN`` (:func:`study_name`), so that
``optuna-dashboard <run>/optuna.journal`` lists the iterations side by side. An unbound searcher
keeps its studies in memory.

Resume: every iteration's sampler is seeded from (seed, iteration), so a study depends on
nothing but its iteration. A run killed during the search of iteration k resumes at iteration k
and repeats it; the partial study of k is then deleted and sampled again, identically.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import optuna
from optuna.distributions import FloatDistribution
from optuna.samplers import BaseSampler
from optuna.storages import BaseStorage, InMemoryStorage, JournalStorage
from optuna.storages.journal import JournalFileBackend
from optuna.trial import Trial, create_trial

from cpgquad.morphology import MORPHOLOGY_FIELDS, Morphology, MorphologyBounds
from cpgquad.rollouts import Evaluation
from cpgquad.search.base import MorphologySearcher

JOURNAL = "optuna.journal"


def study_name(iteration: int) -> str:
    """The name of outer iteration ``iteration``'s study, e.g. ``iteration-0005``."""
    return f"iteration-{iteration:04d}"


def search_space(bounds: MorphologyBounds) -> dict[str, FloatDistribution]:
    """The 6 scale factors as Optuna parameters (named as in ``MORPHOLOGY_FIELDS``)."""
    return {
        name: FloatDistribution(low, high)
        for name, low, high in zip(MORPHOLOGY_FIELDS, bounds.low, bounds.high, strict=True)
    }


class OptunaSearcher(MorphologySearcher):
    """A :class:`MorphologySearcher` whose iterations are Optuna studies (maximised fitness).

    Optuna's per-trial INFO messages are switched off (process-wide) when one is created: a
    surrogate search tells thousands of trials per iteration.
    """

    def __init__(self, bounds: MorphologyBounds, seed: int = 0, **options: Any) -> None:
        super().__init__(bounds, seed, **options)
        self.space = search_space(bounds)
        self._storage: BaseStorage | None = None
        optuna.logging.set_verbosity(optuna.logging.WARNING)

    @property
    def storage(self) -> BaseStorage:
        """The run's journal (created at first use) or, unbound, an in-memory storage."""
        if self._storage is None:
            if self.run_dir is None:
                self._storage = InMemoryStorage()
            else:
                self.run_dir.mkdir(parents=True, exist_ok=True)
                self._storage = JournalStorage(JournalFileBackend(str(self.run_dir / JOURNAL)))
        return self._storage

    def sampler_seed(self) -> int:
        """A seed for this iteration's sampler, drawn from the iteration's ``self.rng``."""
        return int(self.rng.integers(2**32))

    def create_study(
        self, sampler: BaseSampler | None = None, storage: BaseStorage | None = None
    ) -> optuna.Study:
        """This iteration's study in ``storage`` (default :attr:`storage`), replacing any
        earlier one of the same iteration (a repeated or resumed iteration). ``sampler`` may
        be left out for a study that only records trials."""
        storage = storage or self.storage
        name = study_name(self.iteration)
        if any(s.study_name == name for s in storage.get_all_studies()):
            optuna.delete_study(study_name=name, storage=storage)
        study = optuna.create_study(
            storage=storage, sampler=sampler, study_name=name, direction="maximize"
        )
        study.set_user_attr("optimizer", self.name)
        study.set_user_attr("seed", self.seed)
        study.set_user_attr("iteration", self.iteration)
        return study

    def morphology(self, trial: Trial) -> Morphology:
        """The body a trial's parameters describe."""
        return Morphology.from_dict(trial.params, bounds=self.bounds)

    @staticmethod
    def tell_rollouts(
        study: optuna.Study, trials: Sequence[Trial], evaluations: Sequence[Evaluation]
    ) -> None:
        """Finish trials with their rollout fitness; the other measures become user attrs."""
        for trial, evaluation in zip(trials, evaluations, strict=True):
            for key, value in _rollout_attrs(evaluation).items():
                trial.set_user_attr(key, value)
            study.tell(trial, evaluation.fitness)

    def add_rollouts(
        self,
        study: optuna.Study,
        candidates: Sequence[Morphology],
        evaluations: Sequence[Evaluation],
        **user_attrs: object,
    ) -> None:
        """Record rollouts proposed outside Optuna (e.g. by bayes_opt) as finished trials."""
        study.add_trials(
            [
                create_trial(
                    params=candidate.to_dict(),
                    distributions=self.space,
                    value=evaluation.fitness,
                    user_attrs={**_rollout_attrs(evaluation), **user_attrs},
                )
                for candidate, evaluation in zip(candidates, evaluations, strict=True)
            ]
        )


def _rollout_attrs(evaluation: Evaluation) -> dict[str, object]:
    """The measures of a rollout besides its fitness, as trial user attrs."""
    return evaluation.to_row(
        (
            "episode_return",
            "distance",
            "energy",
            "mechanical_energy",
            "cost_of_transport",
            "steps",
            "fell",
        )
    )

"""The evaluation protocol: how a reported distance or fitness is measured, defined once.

A reported number is the mean over ``len(seeds)`` rollouts (at least :data:`MIN_REPORT_SEEDS`)
whose seeds training never used, with its sample standard deviation. The rollout seed sets
the CPG's random start phases, and with them the start-up transient: the same gait's
100-step distance varies by about a metre between seeds, so one rollout cannot rank gaits.
A search's own candidate rollouts may use fewer seeds (they are not reported); the gait it
returns is then scored again under this protocol.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from cpgquad.errors import ConfigError, require_whole
from cpgquad.morphology import Morphology
from cpgquad.rollouts.evaluation import Evaluation
from cpgquad.rollouts.evaluator import CandidateEvaluator, Policy

MIN_REPORT_SEEDS = 5
"""Rollout seeds behind every reported mean (the seed-to-seed spread is about +-1 m)."""
EVALUATION_SEED_BASE = 10_000
"""First evaluation seed; training uses the run seed (small numbers) and 32-bit hashes of it."""
VALIDATION_SEED_BASE = 20_000
"""First validation seed: rollouts that choose among a training run's gaits (which one it
keeps), so that the evaluation seeds of the reported number never take part in the choice."""


def evaluation_seeds(count: int = MIN_REPORT_SEEDS, base: int = EVALUATION_SEED_BASE) -> tuple:
    """``count`` consecutive rollout seeds from ``base`` (the default evaluation seeds)."""
    require_whole("evaluation seeds", count)
    return tuple(range(base, base + count))


@dataclass(frozen=True)
class SeedSummary:
    """One body (or gait) rolled out under several seeds: the mean, sd and every rollout."""

    seeds: tuple[int, ...]
    rollouts: tuple[Evaluation, ...]

    def _values(self, name: str) -> np.ndarray:
        return np.array([e.to_row((name,))[name] for e in self.rollouts], dtype=float)

    def mean(self, name: str = "distance") -> float:
        """Mean of ``name`` (an :class:`Evaluation` field or table column, e.g. ``return``)
        over the seeds."""
        return float(self._values(name).mean())

    def sd(self, name: str = "distance") -> float:
        """Sample standard deviation (ddof 1) of ``name``; nan for a single seed."""
        values = self._values(name)
        return float(values.std(ddof=1)) if len(values) > 1 else math.nan

    def to_row(self, names: Iterable[str] = ("distance", "fitness", "energy")) -> dict:
        """``{name: mean, name_sd: sd}`` for each name, plus ``seeds`` (how many) and ``fell``
        (how many rollouts fell)."""
        row: dict[str, float | int] = {}
        for name in names:
            row[name], row[f"{name}_sd"] = self.mean(name), self.sd(name)
        row["seeds"] = len(self.seeds)
        row["fell"] = int(self._values("fell").sum())
        return row


@dataclass(frozen=True)
class EvaluationProtocol:
    """Rollout seeds of every reported number, and the check that training never used them.

    :param seeds: the evaluation rollout seeds, distinct, at least ``min_seeds`` of them
    :param training_seeds: the seeds the learner's envs were reset with; an overlap is refused
    :param min_seeds: :data:`MIN_REPORT_SEEDS` for a reported number; a search's own
        candidate rollouts may ask for fewer
    """

    seeds: tuple[int, ...] = evaluation_seeds()
    training_seeds: tuple[int, ...] = ()
    min_seeds: int = MIN_REPORT_SEEDS

    def __post_init__(self) -> None:
        require_whole("evaluation.min_seeds", self.min_seeds)
        seeds = tuple(int(s) for s in self.seeds)
        object.__setattr__(self, "seeds", seeds)
        object.__setattr__(self, "training_seeds", tuple(int(s) for s in self.training_seeds))
        if len(set(seeds)) != len(seeds) or len(seeds) < self.min_seeds:
            raise ConfigError(
                f"evaluation seeds = {list(seeds)}: need at least {self.min_seeds} distinct seeds"
            )
        self.refuse_training_seeds(self.training_seeds)

    def refuse_training_seeds(self, training_seeds: Iterable[int]) -> None:
        """Raise :class:`ConfigError` if an evaluation seed is one of ``training_seeds``."""
        used = sorted(set(self.seeds) & {int(s) for s in training_seeds})
        if used:
            raise ConfigError(
                f"evaluation seeds {used} were used in training; evaluate on seeds training "
                f"never used (e.g. {EVALUATION_SEED_BASE} and up)"
            )

    def with_training_seeds(self, training_seeds: Iterable[int]) -> EvaluationProtocol:
        """This protocol, also refusing ``training_seeds`` (checked now)."""
        seeds = (*self.training_seeds, *(int(s) for s in training_seeds))
        return EvaluationProtocol(self.seeds, seeds, self.min_seeds)

    def evaluate(
        self,
        evaluator: CandidateEvaluator,
        policy: Policy,
        morphology: Morphology,
        horizon: int | None = None,
    ) -> SeedSummary:
        """Roll ``policy`` out on ``morphology`` once per seed, side by side."""
        rollouts = evaluator.evaluate(
            policy, [morphology] * len(self.seeds), horizon=horizon, seeds=self.seeds
        )
        return SeedSummary(self.seeds, tuple(rollouts))


def validation_protocol(count: int, training_seeds: Iterable[int] = ()) -> EvaluationProtocol:
    """The protocol of ``count`` validation seeds (from :data:`VALIDATION_SEED_BASE`): as many
    as asked (they choose, they are not reported), refusing ``training_seeds``."""
    seeds = evaluation_seeds(count, VALIDATION_SEED_BASE)
    return EvaluationProtocol(seeds, tuple(training_seeds), min_seeds=count)


def summarise(summaries: Sequence[SeedSummary], name: str = "distance") -> tuple[float, float]:
    """Mean and sample sd over runs (e.g. training seeds) of each run's seed mean."""
    values = np.array([s.mean(name) for s in summaries], dtype=float)
    return float(values.mean()), float(values.std(ddof=1)) if len(values) > 1 else math.nan

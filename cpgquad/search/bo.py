"""Bayesian optimisation of the morphology with GP-UCB (eq 31), via ``bayes_opt``.

``bayes_opt`` proposes the points; every evaluated candidate is also recorded as a trial of the
iteration's Optuna study (user attr ``proposal`` = ``random`` or ``gp-ucb``), so a BO run has the
same ``optuna.journal`` as the other optimizers.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from threadpoolctl import threadpool_limits

from cpgquad.errors import ConfigError, require_whole
from cpgquad.morphology import MORPHOLOGY_FIELDS, Morphology
from cpgquad.rollouts import Evaluation
from cpgquad.search.base import derived_seed
from cpgquad.search.registry import register_searcher
from cpgquad.search.study import OptunaSearcher

if TYPE_CHECKING:
    from bayes_opt import BayesianOptimization


@dataclass
class BOConfig:
    """Options of ``optimizer=bo``: Table I's 30 random + 30 GP-UCB steps per outer iteration."""

    random_steps: int = 30  # uniform samples first
    bo_steps: int = 30  # then GP-UCB suggestions
    beta: float = 2.576**2  # eq 31's beta; kappa = beta^(1/2) = 2.576, bayes_opt's default
    batch_size: int = 2  # BO points proposed together, evaluated in parallel (constant liar)
    # How the acquisition's maximum is searched (bayes_opt's n_random / n_smart): the best of
    # ``acquisition_samples`` uniform points, then L-BFGS-B from the ``acquisition_restarts``
    # best of them. bayes_opt's defaults (10000, 10) spend most of a suggestion in the
    # restarts; two find maxima as good on a 6-D test function (benchmarks/gp_cost.py).
    acquisition_samples: int = 10_000
    acquisition_restarts: int = 2

    def __post_init__(self) -> None:
        for label, minimum in (
            ("random_steps", 1),
            ("bo_steps", 0),
            ("batch_size", 1),
            ("acquisition_samples", 0),
            ("acquisition_restarts", 0),
        ):
            require_whole(f"optimizer.{label}", getattr(self, label), minimum)
        if not math.isfinite(self.beta) or self.beta <= 0:
            raise ConfigError(f"optimizer.beta = {self.beta!r} must be a finite number > 0")
        if self.acquisition_samples == 0 and self.acquisition_restarts == 0:
            raise ConfigError(
                "optimizer.acquisition_samples = 0 and optimizer.acquisition_restarts = 0: "
                "at least one must be >= 1 (the acquisition's maximum needs some search)"
            )


@register_searcher("bo", BOConfig)
class BayesianSearcher(OptunaSearcher):
    """GP-UCB over xi: ``random_steps`` uniform samples, then ``bo_steps`` suggestions.

    Each outer iteration starts a fresh Gaussian process, because the fitness (the population
    policy's return) changed with the last round of training (Table I: 30 random + 30 BO steps).
    The acquisition is mu + beta^(1/2) sigma (eq 31).

    ``batch_size`` > 1 proposes several points per BO round so that they can be evaluated in
    parallel: after each suggestion the point is registered with a "constant liar" fitness (the
    worst seen so far), which pushes the next suggestion elsewhere; the real values replace the
    lies when the batch is told, since each round fits a new GP on the real data.
    """

    config: BOConfig

    def _begin(self, agent: Any) -> None:
        self._rounds = 0
        self.study = self.create_study()

    def _optimizer(self) -> BayesianOptimization:
        """A fresh GP on this iteration's data (deterministic: seeded by iteration and round)."""
        # imported here: bayes_opt pulls in scikit-learn (seconds), which every app would pay
        # for at start-up since the config layer imports all searchers to derive their schemas
        from bayes_opt import BayesianOptimization, acquisition

        random_state = derived_seed(self.seed, self.iteration, "gp", self._rounds)
        ucb = acquisition.UpperConfidenceBound(kappa=math.sqrt(self.config.beta))
        # BayesianOptimization.suggest passes no search settings on to the acquisition: bind them
        ucb.suggest = functools.partial(  # type: ignore[method-assign]
            ucb.suggest,
            n_random=self.config.acquisition_samples,
            n_smart=self.config.acquisition_restarts,
        )
        optimizer = BayesianOptimization(
            f=None,
            pbounds=self.bounds.as_dict(),
            # bayes_opt draws the acquisition's random numbers from the optimizer's random_state
            acquisition_function=ucb,
            random_state=random_state,
            verbose=0,
            allow_duplicate_points=True,
        )
        for candidate, evaluation in zip(self.candidates, self.evaluations, strict=True):
            optimizer.register(params=candidate.to_dict(), target=evaluation.fitness)
        return optimizer

    def ask(self) -> list[Morphology]:
        told, config = len(self.candidates), self.config
        self._proposal = "random" if told < config.random_steps else "gp-ucb"
        if told < config.random_steps:
            return [self.bounds.sample(self.rng) for _ in range(config.random_steps - told)]
        remaining = config.random_steps + config.bo_steps - told
        if remaining <= 0:
            return []
        # The GP's matrices are tiny (at most a few dozen points): threaded BLAS only adds
        # synchronisation, which on cores busy with rollouts or other jobs made each suggestion
        # ~10x slower (benchmarks/gp_cost.py); one thread proposes the same points.
        with threadpool_limits(limits=1):
            optimizer = self._optimizer()
            self._rounds += 1
            liar = min(e.fitness for e in self.evaluations)
            batch = []
            for _ in range(min(config.batch_size, remaining)):
                point = optimizer.suggest()
                values = np.clip(
                    [point[n] for n in MORPHOLOGY_FIELDS], self.bounds.low, self.bounds.high
                )
                candidate = Morphology.from_array(values, bounds=self.bounds)
                batch.append(candidate)
                optimizer.register(params=candidate.to_dict(), target=liar)
        return batch

    def tell(self, candidates: Sequence[Morphology], evaluations: Sequence[Evaluation]) -> None:
        super().tell(candidates, evaluations)
        self.add_rollouts(self.study, candidates, evaluations, proposal=self._proposal)

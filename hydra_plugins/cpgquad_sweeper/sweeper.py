"""The sweeper: Hydra sweep syntax -> Optuna distributions, ask a batch, launch it, tell."""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import optuna
from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.core.override_parser.types import ChoiceSweep, IntervalSweep, Override, RangeSweep
from hydra.core.plugins import Plugins
from hydra.plugins.sweeper import Sweeper
from hydra.types import HydraContext, TaskFunction
from omegaconf import DictConfig, OmegaConf
from optuna.distributions import (
    BaseDistribution,
    CategoricalDistribution,
    FloatDistribution,
    IntDistribution,
)

_LOGGER = logging.getLogger(__name__)
SAMPLERS = ("tpe", "random")
DIRECTIONS = ("maximize", "minimize")


def distribution(override: Override) -> BaseDistribution:
    """The Optuna distribution of one sweep override (``interval``, ``choice``, ``range``)."""
    sweep, key = override.value(), override.get_key_element()
    if isinstance(sweep, IntervalSweep):
        start, end, log = sweep.start, sweep.end, "log" in sweep.tags
        if "int" in sweep.tags:  # Hydra parses interval ends as floats
            return IntDistribution(int(start), int(end), log=log)
        return FloatDistribution(float(start), float(end), log=log)
    if isinstance(sweep, RangeSweep):
        values = list(override.sweep_iterator())
        if all(isinstance(v, int) for v in values) and len(values) > 1:
            return IntDistribution(values[0], values[-1], step=values[1] - values[0])
        return CategoricalDistribution(values)
    if isinstance(sweep, ChoiceSweep):
        return CategoricalDistribution(list(override.sweep_string_iterator()))
    raise ValueError(
        f"{key}: {override.input_line!r} is not a sweep this sweeper knows; "
        "use interval(a,b), choice(...) or range(...)"
    )


class CpgquadOptunaSweeper(Sweeper):
    """Ask Optuna for ``n_jobs`` trials at a time, launch them as jobs, tell their returns."""

    def __init__(
        self,
        direction: str,
        n_trials: int,
        n_jobs: int,
        sampler: str,
        seed: int | None,
        storage: str | None,
        study_name: str | None,
        params: dict[str, str],
    ) -> None:
        for key, value, allowed in (
            ("direction", direction, DIRECTIONS),
            ("sampler", sampler, SAMPLERS),
        ):
            if value not in allowed:
                raise ValueError(f"hydra.sweeper.{key} = {value!r}; choose one of {allowed}")
        for key, value in (("n_trials", n_trials), ("n_jobs", n_jobs)):
            if not isinstance(value, int) or value < 1:
                raise ValueError(f"hydra.sweeper.{key} = {value!r}; it must be a whole number >= 1")
        self.direction, self.n_trials, self.n_jobs = direction, n_trials, n_jobs
        self.sampler, self.seed = sampler, seed
        self.storage, self.study_name = storage, study_name
        self.params = dict(params or {})

    def setup(
        self, *, hydra_context: HydraContext, task_function: TaskFunction, config: DictConfig
    ) -> None:
        self.hydra_context, self.config = hydra_context, config
        self.launcher = Plugins.instance().instantiate_launcher(
            hydra_context=hydra_context, task_function=task_function, config=config
        )

    def _study(self) -> optuna.Study:
        sampler = (
            optuna.samplers.RandomSampler(seed=self.seed)
            if self.sampler == "random"
            else optuna.samplers.TPESampler(seed=self.seed)
        )
        storage = None
        if self.storage:
            backend = optuna.storages.journal.JournalFileBackend(self.storage)
            storage = optuna.storages.JournalStorage(backend)
        return optuna.create_study(
            storage=storage,
            sampler=sampler,
            study_name=self.study_name,
            direction=self.direction,
            load_if_exists=True,
        )

    def _space(self, arguments: Sequence[str]) -> tuple[dict[str, BaseDistribution], list[str]]:
        parser = OverridesParser.create()
        given = [f"{key}={value}" for key, value in self.params.items()]
        space, fixed = {}, []
        for override in parser.parse_overrides([*given, *arguments]):
            if override.is_sweep_override():
                space[override.get_key_element()] = distribution(override)
            else:
                fixed.append(override.input_line)
        if not space:
            raise ValueError(
                "hydra/sweeper=cpgquad_optuna found nothing to optimise; give a sweep such as "
                "'cpg.X=interval(-0.05,0.05)' on the command line or in hydra.sweeper.params"
            )
        return space, fixed

    def sweep(self, arguments: list[str]) -> list[dict[str, Any]]:
        """Run ``n_trials`` jobs; returns every trial (number, params, value) and writes them
        with the best one to ``<sweep dir>/optimization_results.yaml``."""
        assert self.config is not None and self.launcher is not None
        space, fixed = self._space(arguments)
        study = self._study()
        done: list[dict[str, Any]] = []
        while len(done) < self.n_trials:
            asked = [study.ask(space) for _ in range(min(self.n_jobs, self.n_trials - len(done)))]
            batch = [
                (*(f"{key}={value}" for key, value in trial.params.items()), *fixed)
                for trial in asked
            ]
            self.validate_batch_is_legal(batch)
            results = self.launcher.launch(batch, initial_job_idx=len(done))
            for trial, result in zip(asked, results, strict=True):
                value = _objective(result.return_value, trial.params)
                study.tell(trial, value)
                done.append({"number": trial.number, "params": trial.params, "value": value})
                _LOGGER.info(f"trial {trial.number}: {value} for {trial.params}")
        best = study.best_trial
        summary = {
            "name": "cpgquad_optuna",
            "direction": self.direction,
            "best_params": best.params,
            "best_value": best.value,
            "trials": done,
        }
        sweep_dir = Path(self.config.hydra.sweep.dir)
        sweep_dir.mkdir(parents=True, exist_ok=True)
        OmegaConf.save(OmegaConf.create(summary), sweep_dir / "optimization_results.yaml")
        _LOGGER.info(f"best: {best.value} for {best.params} ({sweep_dir})")
        return done


def _objective(value: Any, params: dict[str, Any]) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ValueError(
            f"the job for {params} returned {value!r}; an optimising sweep needs a number"
        ) from None
    if math.isnan(number):
        raise ValueError(f"the job for {params} returned NaN; an optimising sweep needs a number")
    return number

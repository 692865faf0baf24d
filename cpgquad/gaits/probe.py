"""Probes of the learned gait during training, and the gait a run keeps.

:class:`GaitScorer` reads the learned gait (:func:`~cpgquad.gaits.learned.learned_gait`) off a
model and scores it on one body under a protocol. :class:`LearnedGaitProbe`, an SB3 callback,
does that every ``every`` RL steps of training: ``cpgquad-train``, the learning curves and the
co-optimisation (once per body) all use it, so the gait a run keeps is chosen by one rule.

The learned gait of a policy swings from probe to probe (by metres per 100 RL steps), so a run
scored on its last probe is scored on a random point of that swing. With validation seeds
(:func:`~cpgquad.rollouts.protocol.validation_protocol`) the probe keeps the best gait so far
by them; the reported number comes from the evaluation seeds, which never take part in the
choice.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from stable_baselines3.common.callbacks import BaseCallback

from cpgquad.errors import ConfigError, require_whole
from cpgquad.gaits.classical import PHASE_NAMES
from cpgquad.gaits.learned import learned_gait
from cpgquad.gaits.search import score_gait
from cpgquad.morphology import Morphology
from cpgquad.rollouts import CandidateEvaluator, EvaluationProtocol, SeedSummary
from cpgquad.rollouts.protocol import validation_protocol

SCORE_COLUMNS = (
    "distance", "distance_sd", "fitness", "fitness_sd", "energy", "energy_sd", "seeds", "fell",
)  # fmt: skip
"""A gait's score under the evaluation protocol (:meth:`SeedSummary.to_row`)."""
PROBE_COLUMNS = ("rl_steps", "wall_time_s", *PHASE_NAMES, *SCORE_COLUMNS)
"""Columns of a :class:`LearnedGaitProbe`'s rows (and of ``cpgquad-train``'s ``evaluation.csv``)."""
KEPT_COLUMNS = ("kept_rl_steps", "kept_distance", "kept_distance_sd")
KEEP_COLUMNS = ("validation_distance", "validation_distance_sd", *KEPT_COLUMNS)
"""More columns of a probe row with validation seeds: the probed gait's mean and sd over them,
and the probe kept so far (the best by them): its RL steps and its evaluation distance."""


@dataclass
class GaitScorer:
    """Reads the learned gait off a model and scores it on one body under a protocol.

    :param evaluator: steps the rollouts (:meth:`on_body` makes one of its own)
    :param morphology: the body
    :param protocol: the rollout seeds (and the training seeds they must avoid)
    :param steps: RL steps of each scoring rollout
    :param gait_steps: RL steps of the policy whose circular mean is the gait
    :param network: DualSAC's ``individual`` or ``population`` network
    :param owns_evaluator: :meth:`close` closes the evaluator
    """

    evaluator: CandidateEvaluator
    morphology: Morphology
    protocol: EvaluationProtocol = field(default_factory=EvaluationProtocol)
    steps: int = 100
    gait_steps: int = 20
    network: str = "individual"
    owns_evaluator: bool = False

    @classmethod
    def on_body(
        cls,
        env_kwargs: Mapping[str, Any],
        protocol: EvaluationProtocol,
        steps: int = 100,
        gait_steps: int = 20,
        network: str = "individual",
    ) -> GaitScorer:
        """A scorer with its own in-process evaluator, on the CPG env of ``env_kwargs`` (the
        env's ``gym.make`` kwargs) and its ``morphology``."""
        kwargs = {k: v for k, v in env_kwargs.items() if k != "morphology"}
        evaluator = CandidateEvaluator(kwargs, steps, 1.0, workers=0)
        body = Morphology.coerce(env_kwargs.get("morphology"))
        return cls(evaluator, body, protocol, steps, gait_steps, network, owns_evaluator=True)

    def gait(self, model: Any) -> tuple[float, ...]:
        """The learned gait of ``model`` on the body."""
        gait = learned_gait(
            model, self.evaluator, self.morphology, self.protocol, self.network, self.gait_steps
        )
        return tuple(gait.tolist())

    def score(self, gait: Any) -> SeedSummary:
        """The constant ``gait``'s rollouts under the protocol."""
        return score_gait(self.evaluator, self.morphology, gait, self.protocol, self.steps)

    def close(self) -> None:
        if self.owns_evaluator:
            self.evaluator.close()


class LearnedGaitProbe(BaseCallback):
    """Every ``every`` RL steps of training, read off the learned gait and score it.

    ``rows`` collects one row per probe: ``rl_steps`` counted from the start of this
    ``learn()`` call, the training wall time (probing pauses the clock), the phases and, with
    ``score_each``, the :data:`SCORE_COLUMNS` under ``scorer``'s protocol (a learning curve).
    With ``stop_at``, training stops once the mean distance reaches it; ``on_row`` receives
    each row as soon as it is measured (e.g. to write it to a file).

    With ``validation`` (a scorer on the validation seeds), each probed gait is also scored
    there and the probe keeps the best one so far by that score, ``kept`` (its row; ties keep
    the earlier); rows then carry :data:`KEEP_COLUMNS` too, and ``on_keep`` receives the model
    whenever a new gait is kept (e.g. to save it). Without ``score_each`` (it needs
    ``validation``) a probe costs only its validation rollouts, and :meth:`kept_row` scores
    the kept gait once at the end. ``final`` probes once more at the end of training unless
    the last probe was there; ``every`` 0 probes only then. Use one probe per ``learn()``
    call: its rows, kept gait and clock belong to that call.
    """

    def __init__(
        self,
        scorer: GaitScorer,
        every: int,
        decision_steps: int = 1,
        stop_at: float | None = None,
        on_row: Callable[[dict[str, Any]], None] | None = None,
        validation: GaitScorer | None = None,
        on_keep: Callable[[Any], None] | None = None,
        final: bool = False,
        score_each: bool = True,
    ) -> None:
        super().__init__()
        require_whole("probe every", every, 0)
        if not score_each and validation is None:
            raise ConfigError("a probe that does not score each gait needs validation seeds")
        self.scorer, self.every, self.decision_steps = scorer, every, decision_steps
        self.stop_at, self.on_row = stop_at, on_row
        self.validation, self.on_keep, self.final = validation, on_keep, final
        self.score_each = score_each
        self.rows: list[dict[str, Any]] = []
        self.kept: dict[str, Any] | None = None
        self._paused = 0.0

    @classmethod
    def for_body(
        cls,
        env_kwargs: Mapping[str, Any],
        training_seed: int,
        every: int,
        decision_steps: int = 1,
        *,
        steps: int = 100,
        gait_steps: int = 20,
        validation_seeds: int = 0,
        stop_at: float | None = None,
        on_row: Callable[[dict[str, Any]], None] | None = None,
        on_keep: Callable[[Any], None] | None = None,
        final: bool = False,
    ) -> LearnedGaitProbe:
        """The probe of a run trained with ``training_seed`` on the CPG env of ``env_kwargs``
        (with its body), on scorers of its own: the evaluation protocol and, with
        ``validation_seeds``, that many validation seeds, all of them avoiding the training
        seed; ``steps`` and ``gait_steps`` are :class:`GaitScorer`'s."""
        training_seeds = (training_seed,)
        evaluation = EvaluationProtocol(training_seeds=training_seeds)
        scorer = GaitScorer.on_body(env_kwargs, evaluation, steps, gait_steps)
        validation = (
            GaitScorer.on_body(
                env_kwargs, validation_protocol(validation_seeds, training_seeds), steps, gait_steps
            )
            if validation_seeds
            else None
        )
        return cls(scorer, every, decision_steps, stop_at, on_row, validation, on_keep, final)

    @property
    def columns(self) -> tuple[str, ...]:
        """The columns of this probe's rows."""
        return PROBE_COLUMNS + (KEEP_COLUMNS if self.validation is not None else ())

    @property
    def probing_s(self) -> float:
        """Wall time (s) the probes have taken so far."""
        return self._paused

    def _on_training_start(self) -> None:
        self._started = time.monotonic()
        self._first_step = self.num_timesteps
        self._next = self.every or math.inf

    def _rl_steps(self) -> int:
        return (self.num_timesteps - self._first_step) * self.decision_steps

    def _on_step(self) -> bool:
        if self._rl_steps() < self._next:
            return True
        self._next += self.every
        row = self._probe()
        return self.stop_at is None or not self.score_each or row["distance"] < self.stop_at

    def _on_training_end(self) -> None:
        if self.final and (not self.rows or self.rows[-1]["rl_steps"] != self._rl_steps()):
            self._probe()

    def _probe(self) -> dict[str, Any]:
        paused = time.monotonic()
        gait = self.scorer.gait(self.model)
        row: dict[str, Any] = {
            "rl_steps": self._rl_steps(),
            "wall_time_s": paused - self._started - self._paused,
            **dict(zip(PHASE_NAMES, gait, strict=True)),
        }
        if self.score_each:
            row.update(self.scorer.score(gait).to_row())
        if self.validation is not None:
            self._keep(row)
        self.rows.append(row)
        if self.on_row is not None:
            self.on_row(row)
        self._paused += time.monotonic() - paused
        return row

    def _keep(self, row: dict[str, Any]) -> None:
        """Score ``row``'s gait on the validation seeds and fill in its :data:`KEEP_COLUMNS`;
        the row becomes ``kept`` if its validation distance is the best so far."""
        summary = self.validation.score([row[name] for name in PHASE_NAMES])  # type: ignore[union-attr]
        row.update(validation_distance=summary.mean(), validation_distance_sd=summary.sd())
        if self.kept is None or row["validation_distance"] > self.kept["validation_distance"]:
            row.update(
                kept_rl_steps=row["rl_steps"],
                kept_distance=row.get("distance", math.nan),
                kept_distance_sd=row.get("distance_sd", math.nan),
            )
            self.kept = row
            if self.on_keep is not None:
                self.on_keep(self.model)
        else:
            row.update({name: self.kept[name] for name in KEPT_COLUMNS})

    def kept_row(self) -> dict[str, Any]:
        """The row of the gait the run keeps (the last probe's without validation seeds), with
        its :data:`SCORE_COLUMNS` under the scorer's protocol (scored now if ``score_each`` was
        off). Call it after training."""
        if not self.rows:
            raise RuntimeError("no probe ran: train with final=True or past the first probe")
        row = self.kept if self.kept is not None else self.rows[-1]
        if "distance" not in row:
            row.update(self.scorer.score([row[name] for name in PHASE_NAMES]).to_row())
            row.update(kept_distance=row["distance"], kept_distance_sd=row["distance_sd"])
        return row

    def close(self) -> None:
        """Close the scorers' own rollout envs."""
        self.scorer.close()
        if self.validation is not None:
            self.validation.close()

"""Gaits on one body: evaluate constant phase vectors and search them with PSO (§V-C2).

Rollouts go through :class:`~cpgquad.rollouts.CandidateEvaluator` (parallel worker
processes): the body is repeated once per gait and the "policy" returns each candidate's own
constant phases every step. The PSO is :class:`~cpgquad.optim.PSOSampler` over the 4 phases in
[-pi, pi], maximising the distance covered; the first particles of generation 0 can be placed
on given gaits (the classical ones), so the search is elitist with respect to them: the best
gait found is never worse than the best of those starting gaits under the same rollout.

Ranked on one rollout seed, the search's best of thousands of candidates is partly the one that
seed happened to favour; :func:`keep_by_validation` re-ranks its top candidates on validation
seeds, as the learner keeps its gait (:mod:`cpgquad.gaits.probe`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import optuna
from optuna.distributions import FloatDistribution

from cpgquad.agents.phases import wrap_phases
from cpgquad.errors import ConfigError, require_whole
from cpgquad.gaits.classical import PHASE_NAMES
from cpgquad.morphology import Morphology
from cpgquad.optim import PSOSampler
from cpgquad.rollouts import CandidateEvaluator, Evaluation
from cpgquad.rollouts.protocol import EvaluationProtocol, SeedSummary


class ConstantPhases:
    """A batch "policy" that sends candidate i the same 4 phases every step (one phase
    vector: the same to every candidate)."""

    def __init__(self, phases: np.ndarray) -> None:
        self.phases = np.asarray(phases, dtype=np.float32).reshape(-1, 4)

    def __call__(self, observations: np.ndarray) -> np.ndarray:
        if len(self.phases) == 1:
            return np.repeat(self.phases, len(observations), axis=0)
        return self.phases


def evaluate_gaits(
    evaluator: CandidateEvaluator,
    morphology: Morphology,
    phases: Sequence[Sequence[float]] | np.ndarray,
    steps: int,
) -> list[Evaluation]:
    """One deterministic ``steps``-step rollout of each phase vector on ``morphology``."""
    batch = np.asarray(phases, dtype=float).reshape(-1, 4)
    return evaluator.evaluate(ConstantPhases(batch), [morphology] * len(batch), horizon=steps)


def score_gait(
    evaluator: CandidateEvaluator,
    morphology: Morphology,
    phases: Sequence[float] | np.ndarray,
    protocol: EvaluationProtocol,
    steps: int,
) -> SeedSummary:
    """A constant gait on ``morphology`` under the evaluation protocol: one rollout per seed."""
    return protocol.evaluate(evaluator, ConstantPhases(np.asarray(phases)), morphology, steps)


@dataclass(frozen=True)
class PSOTrial:
    """One particle's rollout: where it was and what it did."""

    generation: int
    particle: int
    phases: tuple[float, float, float, float]
    evaluation: Evaluation


def _best(trials: Sequence[PSOTrial]) -> PSOTrial:
    return max(trials, key=lambda t: t.evaluation.distance)


@dataclass(frozen=True)
class PSOGaitResult:
    """The best gait of a search and every rollout it ran."""

    phases: tuple[float, float, float, float]
    evaluation: Evaluation
    trials: tuple[PSOTrial, ...]


def pso_gait_search(
    evaluator: CandidateEvaluator,
    morphology: Morphology,
    steps: int,
    particles: int = 30,
    iterations: int = 100,
    seed: int = 0,
    initial: Mapping[str, Sequence[float]] | None = None,
    log: Callable[[str], None] | None = None,
    after_generation: Callable[[PSOTrial], bool] | None = None,
    done: Sequence[PSOTrial] = (),
    on_generation: Callable[[Sequence[PSOTrial]], None] | None = None,
) -> PSOGaitResult:
    """PSO over the 4 phases, maximising the distance of a ``steps``-step rollout.

    Every rollout is reset with the evaluator's seed: one seed per candidate, the search's own
    rollouts, not a reported number; score the gait it returns with :func:`score_gait`.

    ``iterations`` generations of ``particles`` rollouts each, one generation in parallel at a
    time. ``initial`` gaits take the first particles of generation 0 (the rest are uniform).
    ``log`` receives one line per generation (its best and the best so far).
    ``after_generation`` gets the best trial so far after each generation; returning False
    stops the search there.

    ``done`` are the trials of generations an earlier run of the same search finished (e.g.
    :class:`~cpgquad.gaits.pso_journal.PSOJournal`'s): they are told again without a rollout,
    after checking that the swarm puts each particle where the trial was. ``on_generation``
    gets the trials of each generation this call rolled out (not the replayed ones).
    """
    for key, value in (("particles", particles), ("iterations", iterations), ("steps", steps)):
        require_whole(f"pso.{key}", value)
    if len(done) % particles:
        raise ConfigError(
            f"{len(done)} finished trials are not whole generations of {particles} particles"
        )
    starts = np.array(list((initial or {}).values()), dtype=float).reshape(-1, 4)
    if len(starts) > particles:
        raise ConfigError(f"{len(starts)} initial gaits do not fit in pso.particles = {particles}")
    space = {name: FloatDistribution(-math.pi, math.pi) for name in PHASE_NAMES}
    sampler = PSOSampler(space, n_particles=particles, seed=seed)
    if len(starts):
        state = sampler.state_dict()
        positions = np.array(state["positions"])
        positions[: len(starts)] = np.clip(starts, -math.pi, math.pi)
        state["positions"] = state["personal_best_positions"] = positions.tolist()
        sampler.load_state_dict(state)
    study = optuna.create_study(sampler=sampler, direction="maximize")
    trials: list[PSOTrial] = []
    for generation in range(iterations):
        asked = [study.ask(space) for _ in range(particles)]
        phases = np.array([[t.params[n] for n in PHASE_NAMES] for t in asked])
        replayed = done[generation * particles : (generation + 1) * particles]
        if replayed:
            evaluations = [t.evaluation for t in replayed]
            if not np.allclose(phases, [t.phases for t in replayed], rtol=0.0, atol=1e-12):
                raise ConfigError(
                    f"the finished trials of generation {generation} were not at the positions "
                    "this swarm gives them: they belong to another search"
                )
        else:
            evaluations = evaluate_gaits(evaluator, morphology, phases, steps)
        for particle, (trial, evaluation) in enumerate(zip(asked, evaluations, strict=True)):
            study.tell(trial, evaluation.distance)
            trials.append(
                PSOTrial(generation, particle, tuple(phases[particle].tolist()), evaluation)
            )
        if not replayed and on_generation is not None:
            on_generation(trials[-particles:])
        if log is not None:
            here, best = _best(trials[-particles:]), _best(trials)
            log(
                f"generation {generation + 1}/{iterations}: best {here.evaluation.distance:+.3f} m"
                f", best so far {best.evaluation.distance:+.3f} m at phases "
                f"({' '.join(f'{p:+.2f}' for p in best.phases)})"
            )
        if after_generation is not None and not after_generation(_best(trials)):
            break
    best = _best(trials)
    return PSOGaitResult(best.phases, best.evaluation, tuple(trials))


def _phase_gap(a: Sequence[float], b: Sequence[float]) -> float:
    """The largest leg-by-leg angle between two phase vectors, in [0, pi] rad."""
    return float(np.abs(wrap_phases(np.subtract(a, b))).max())


@dataclass(frozen=True)
class ValidatedGait:
    """The gait :func:`keep_by_validation` keeps: its trial in the search, its rollouts on the
    validation seeds and how many of the search's gaits were rolled out there."""

    trial: PSOTrial
    validation: SeedSummary
    candidates: int


def keep_by_validation(
    evaluator: CandidateEvaluator,
    morphology: Morphology,
    trials: Sequence[PSOTrial],
    top: int,
    validation: EvaluationProtocol,
    steps: int,
    separation: float = 0.0,
) -> ValidatedGait:
    """Of the ``top`` best gaits of a search's ``trials`` (by their own rollout) that lie more
    than ``separation`` rad apart on some leg, the one with the largest mean distance over
    ``validation``'s seeds.

    A search that ranks each candidate on one rollout seed returns the best of many noisy
    draws, which can be a gait that seed favours and others do not; choosing among its best on
    seeds the search never used, and that the reported number (the evaluation seeds) does not
    use either, keeps a gait the way the learner keeps its probes. A converged swarm's best
    trials are one gait a few hundredths of a rad wide, so ``separation`` (e.g. 0.3 rad) makes
    the candidates different gaits; 0 only drops repeats. It costs ``top *
    len(validation.seeds)`` rollouts at most.
    """
    require_whole("top", top)
    if not trials:
        raise ConfigError("keep_by_validation needs the trials of a search; got none")
    if not 0.0 <= separation < math.pi:
        raise ConfigError(f"separation = {separation} rad: must be in [0, pi)")
    candidates: list[PSOTrial] = []  # best first, each apart from those before it
    for trial in sorted(trials, key=lambda t: t.evaluation.distance, reverse=True):
        if all(_phase_gap(trial.phases, c.phases) > separation for c in candidates):
            candidates.append(trial)
            if len(candidates) == top:
                break
    scored = [
        (t, score_gait(evaluator, morphology, t.phases, validation, steps)) for t in candidates
    ]
    trial, summary = max(scored, key=lambda pair: pair[1].mean())
    return ValidatedGait(trial, summary, len(candidates))

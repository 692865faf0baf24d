"""The learned gait: what a trained policy's gait is, defined once for every app.

A CPG policy outputs phases every RL step. The learned gait is the constant phase vector it
settles on: the circular mean, leg by leg, of the phases its deterministic actions stand for
(:func:`~cpgquad.agents.phases.phases_from_actions`) over ``steps`` RL steps of a rollout
on the body, reset with an evaluation seed. It is a gait like walk, trot, pace or a PSO
result: it is exported as one, written to ``gait.json`` as one, and scored as one, under the
evaluation protocol (:class:`~cpgquad.rollouts.protocol.EvaluationProtocol`). The
co-optimisation, ``cpgquad-gaits mode=policy`` and ``cpgquad-train`` all call
:func:`learned_gait`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from cpgquad.agents.phases import phases_from_actions, wrap_phases
from cpgquad.morphology import Morphology
from cpgquad.rollouts import CandidateEvaluator, Policy
from cpgquad.rollouts.protocol import EvaluationProtocol

NETWORKS = ("individual", "population")


def policy_phases(model: Any, network: str = "individual", record: list | None = None) -> Policy:
    """A batch policy obs -> phases from a trained model (DualSAC: ``network``, else SAC),
    deterministic; with ``record``, each step's phases (n, 4) are appended to it."""
    if network not in NETWORKS:
        raise ValueError(f"network={network!r}; allowed: {', '.join(NETWORKS)}")
    kwargs = {"network": network} if hasattr(model, "pop_policy") else {}

    def act(obs: np.ndarray) -> np.ndarray:
        phases = phases_from_actions(model.predict(obs, deterministic=True, **kwargs)[0])
        if record is not None:
            record.append(phases)
        return phases

    return act


def circular_mean(phases: np.ndarray) -> np.ndarray:
    """Leg-by-leg circular mean of phases (steps, 4), in [-pi, pi)."""
    phases = np.asarray(phases, dtype=float)
    mean = np.arctan2(np.sin(phases).mean(axis=0), np.cos(phases).mean(axis=0))
    return wrap_phases(mean)


def learned_gait(
    model: Any,
    evaluator: CandidateEvaluator,
    morphology: Morphology,
    protocol: EvaluationProtocol,
    network: str = "individual",
    steps: int = 20,
) -> np.ndarray:
    """The learned gait (module doc) of ``model`` on ``morphology``: 4 phases in [-pi, pi).

    The rollout is reset with the protocol's first seed, one training never used.
    """
    record: list[np.ndarray] = []
    rollout = evaluator.evaluate(
        policy_phases(model, network, record), [morphology], steps, seeds=protocol.seeds[:1]
    )[0]
    return circular_mean(np.concatenate(record[: max(rollout.steps, 1)]))

"""Rollouts: many bodies (or gaits) stepped side by side with one policy, and their outcomes.

Used by the co-optimisation (fitness of eq 30), the morphology searchers' candidates and the
gait experiments; knows the env, not the learner (a policy is any batch function obs -> action;
an ``ActorPolicy``, a frozen copy of an SB3 policy, runs inside the worker processes).
:mod:`cpgquad.rollouts.protocol` is the evaluation protocol every reported number follows.
"""

from cpgquad.rollouts.evaluation import Evaluation
from cpgquad.rollouts.evaluator import CandidateEvaluator, Policy
from cpgquad.rollouts.policy import ActorPolicy
from cpgquad.rollouts.protocol import (
    MIN_REPORT_SEEDS,
    EvaluationProtocol,
    SeedSummary,
    evaluation_seeds,
    summarise,
    validation_protocol,
)

__all__ = [
    "MIN_REPORT_SEEDS",
    "ActorPolicy",
    "CandidateEvaluator",
    "Evaluation",
    "EvaluationProtocol",
    "Policy",
    "SeedSummary",
    "evaluation_seeds",
    "summarise",
    "validation_protocol",
]

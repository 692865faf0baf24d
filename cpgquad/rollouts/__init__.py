"""Rollouts: many bodies (or gaits) stepped side by side with one policy, and their outcomes.

Used by the co-optimisation (fitness of eq 30), the morphology searchers' candidates and the
gait experiments; knows the env, not the learner (a policy is any batch function obs -> action;
an ``ActorPolicy``, a frozen copy of an SB3 policy, runs inside the worker processes).
"""

from cpgquad.rollouts.evaluation import Evaluation
from cpgquad.rollouts.evaluator import CandidateEvaluator, Policy
from cpgquad.rollouts.policy import ActorPolicy

__all__ = ["ActorPolicy", "CandidateEvaluator", "Evaluation", "Policy"]

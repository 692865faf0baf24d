"""How the learner's actions become the CPG's phases (the action parametrisation).

The CPG env takes 4 phases in [-pi, pi]. A SAC actor squashes with tanh, so a phase at the
box's edge (trot and pace put legs at +-pi) sits where tanh saturates and its gradient
vanishes. Two remedies, both circular, both optional:

- ``phase_range`` > 1: the actor's box is [-phase_range pi, phase_range pi] and each action
  is wrapped onto the circle, so +-pi lies inside the box; the replay buffer keeps the actor's
  own (unwrapped) action, so the critic learns on what the actor produced;
- ``relative_phases``: 3 actions, the phases of FR, HL and HR relative to FL (only
  differences matter, eq 15), FL's phase being 0.

:func:`phases_from_actions` maps any learner's actions to the env's phases; it needs no
settings (a 3-wide action is relative, and wrapping leaves in-range phases unchanged), so it
also reads models loaded from disk.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np

from cpgquad.envs.cpg_wrapper import CPGActionWrapper
from cpgquad.errors import ConfigError
from cpgquad.observation import NUM_LEGS


def wrap_phases(phases: np.ndarray) -> np.ndarray:
    """Angles onto the circle's interval [-pi, pi)."""
    return (np.asarray(phases, dtype=np.float64) + math.pi) % (2 * math.pi) - math.pi


def phases_from_actions(actions: np.ndarray) -> np.ndarray:
    """The 4 CPG phases (..., 4) in [-pi, pi) that learner actions (..., 4 or 3) stand for."""
    actions = np.asarray(actions, dtype=np.float64)
    if actions.shape[-1] == NUM_LEGS - 1:
        actions = np.concatenate([np.zeros((*actions.shape[:-1], 1)), actions], axis=-1)
    elif actions.shape[-1] != NUM_LEGS:
        raise ConfigError(
            f"learner actions of width {actions.shape[-1]}: expected {NUM_LEGS} phases "
            f"or {NUM_LEGS - 1} phases relative to FL"
        )
    return wrap_phases(actions).astype(np.float32)


def is_cpg_env(env: gym.Env) -> bool:
    """Whether ``env`` (any wrapper chain) takes phases through a :class:`CPGActionWrapper`."""
    while isinstance(env, gym.Wrapper):
        if isinstance(env, CPGActionWrapper):
            return True
        env = env.env
    return False


class PhaseActions(gym.ActionWrapper):
    """The learner's side of the CPG env: a wider box and/or relative phases (module doc)."""

    def __init__(self, env: gym.Env, phase_range: float = 1.0, relative: bool = False) -> None:
        if not phase_range >= 1.0:
            raise ConfigError(
                f"agent.phase_range = {phase_range} must be >= 1 (multiples of pi; 1: the "
                "env's box [-pi, pi])"
            )
        super().__init__(env)
        width = NUM_LEGS - 1 if relative else NUM_LEGS
        bound = phase_range * math.pi
        self.action_space = gym.spaces.Box(-bound, bound, shape=(width,), dtype=np.float32)

    def action(self, action: Any) -> np.ndarray:
        return phases_from_actions(action)

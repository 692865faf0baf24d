"""Held decisions: one learner action kept for k RL steps (a semi-Markov step).

After a gait change the reward takes a few RL steps to settle (the CPG and the body need
them), so a critic that sees one step per decision mostly learns the transient. With
``decision_steps = k`` one learner step is k RL steps of the same action: its reward is
the discounted sum sum_i gamma**i r_i of the k rewards and the learner discounts by gamma**k
(the learner's ``gamma`` is set to that), so returns mean what they meant at k = 1.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np

from cpgquad.errors import require_whole


def learner_steps(rl_steps: int, decision_steps: int) -> int:
    """Learner steps that cover ``rl_steps`` RL steps when each holds ``decision_steps``."""
    return math.ceil(rl_steps / decision_steps)


class HeldDecisions(gym.Wrapper):
    """Repeat each action for ``decision_steps`` RL steps; return the last observation and
    info, the discounted reward sum, and stop early when the episode ends."""

    def __init__(self, env: gym.Env, decision_steps: int, gamma: float) -> None:
        require_whole("agent.decision_steps", decision_steps)
        super().__init__(env)
        self.decision_steps = decision_steps
        self.gamma = gamma

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        total, weight = 0.0, 1.0
        for _ in range(self.decision_steps):
            obs, reward, terminated, truncated, info = self.env.step(action)
            total += weight * float(reward)
            weight *= self.gamma
            if terminated or truncated:
                break
        return obs, total, terminated, truncated, info

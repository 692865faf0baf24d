"""A warm-up of held random gaits instead of SB3's fresh uniform action every step.

Before ``learning_starts`` SB3 draws a new uniform action each step. On the CPG env an action
is a gait, and a gait changed every cycle never settles: the buffer then holds transients
only, none of which says what a gait is worth once it runs. Holding each random gait for
``warmup_hold`` steps fills the buffer with settled gaits too.
"""

from __future__ import annotations

import numpy as np
from stable_baselines3.common.noise import ActionNoise


class HeldWarmup:
    """Mixin for an SB3 off-policy algorithm: random warm-up actions held ``warmup_hold``
    steps (1: SB3's behaviour). Put it before the algorithm class in the bases."""

    warmup_hold: int = 1

    def _sample_action(
        self,
        learning_starts: int,
        action_noise: ActionNoise | None = None,
        n_envs: int = 1,
    ) -> tuple[np.ndarray, np.ndarray]:
        hold = self.warmup_hold
        if hold <= 1 or self.num_timesteps >= learning_starts:  # type: ignore[attr-defined]
            return super()._sample_action(learning_starts, action_noise, n_envs)  # type: ignore[misc]
        held = getattr(self, "_held_action", None)
        if held is None or self.num_timesteps % hold == 0:  # type: ignore[attr-defined]
            space = self.action_space  # type: ignore[attr-defined]
            held = np.array([space.sample() for _ in range(n_envs)])
            self._held_action = held
        buffer_action = self.policy.scale_action(held)  # type: ignore[attr-defined]
        return held.copy(), buffer_action

    def _excluded_save_params(self) -> list[str]:
        # the held action is warm-up state, and an array would be pickled into the zip
        return [*super()._excluded_save_params(), "_held_action"]  # type: ignore[misc]

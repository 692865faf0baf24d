"""A warm-up of held gaits instead of SB3's fresh uniform action every step.

Before ``learning_starts`` SB3 draws a new uniform action each step. On the CPG env an action
is a gait, and a gait changed every cycle never settles: the buffer then holds transients
only, none of which says what a gait is worth once it runs. Holding each random gait for
``warmup_hold`` steps fills the buffer with settled gaits too. ``warmup_actions`` (e.g. the
classical gaits, as PSO's swarm starts from them) are played first, each held the same way,
before the random ones.
"""

from __future__ import annotations

import numpy as np
from stable_baselines3.common.noise import ActionNoise


class HeldWarmup:
    """Mixin for an SB3 off-policy algorithm: the warm-up plays ``warmup_actions`` and then
    random actions, each held ``warmup_hold`` steps (1 and no actions: SB3's behaviour). Put
    it before the algorithm class in the bases."""

    warmup_hold: int = 1
    warmup_actions: list[list[float]] = []  # noqa: RUF012 (never mutated; a plain list saves as JSON)

    def _sample_action(
        self,
        learning_starts: int,
        action_noise: ActionNoise | None = None,
        n_envs: int = 1,
    ) -> tuple[np.ndarray, np.ndarray]:
        hold, step = max(self.warmup_hold, 1), self.num_timesteps  # type: ignore[attr-defined]
        planned = self.warmup_actions
        if step >= learning_starts or (hold == 1 and not planned):
            return super()._sample_action(learning_starts, action_noise, n_envs)  # type: ignore[misc]
        space = self.action_space  # type: ignore[attr-defined]
        if step // hold < len(planned):
            held = np.tile(np.asarray(planned[step // hold], dtype=space.dtype), (n_envs, 1))
            self._held_action = held
        elif getattr(self, "_held_action", None) is None or step % hold == 0:
            self._held_action = np.array([space.sample() for _ in range(n_envs)])
        held = self._held_action
        buffer_action = self.policy.scale_action(held)  # type: ignore[attr-defined]
        return held.copy(), buffer_action

    def _excluded_save_params(self) -> list[str]:
        # the held action is warm-up state, and an array would be pickled into the zip
        return [*super()._excluded_save_params(), "_held_action"]  # type: ignore[misc]

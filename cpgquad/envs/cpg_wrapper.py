"""CPG action wrapper: one RL step = one CPG cycle of N physics mini-steps (paper eq 24).

The wrapper drives the robot one physics mini-step at a time through ``advance(targets)``, the
mini-step API of :class:`~cpgquad.envs.QuadrupedEnv`. It calls only ``self.env``: a wrapper put
between the two must take part in every mini-step, which a :class:`MiniStepWrapper` does by
passing ``advance`` on (override it to change the mini-steps, e.g. to model the servos). A
plain ``gymnasium.Wrapper`` there would never see a mini-step, so it is refused.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium.core import ActType, ObsType

from cpgquad.cpg import CPG, CPGParams
from cpgquad.envs.quadruped import STEP_TERMS, MiniStep, check_action
from cpgquad.errors import ConfigError
from cpgquad.observation import NUM_LEGS, PREVIOUS_ACTION

_SUMMED_TERMS = ("energy", "mechanical_energy")
"""Terms summed over the cycle; the reward terms are averaged like the reward (eq 24)."""


class MiniStepWrapper(gym.Wrapper[ObsType, ActType, ObsType, ActType]):
    """A wrapper that may sit between :class:`CPGActionWrapper` and the env it drives.

    ``advance(targets)`` passes each physics mini-step on to the wrapped env unchanged;
    subclasses override it to change the targets sent or the values returned (the
    :data:`~cpgquad.envs.quadruped.MiniStep` of :meth:`QuadrupedEnv.advance`).
    """

    def advance(self, targets: list[float]) -> MiniStep:
        """One physics mini-step towards ``targets``, through the wrapped env."""
        return self.env.advance(targets)  # type: ignore[attr-defined]


class CPGActionWrapper(
    gym.Wrapper[np.ndarray, np.ndarray, np.ndarray, np.ndarray], gym.utils.RecordConstructorArgs
):
    """Turn 4 oscillator phases into one cycle of joint targets for a :class:`QuadrupedEnv`.

    ``step(phases)`` runs the N = 1/(f T) mini-steps of one CPG cycle (eq 23). Each mini-step
    updates the CPG once (eq 22) and sends its output to the servos. The step returns the mean
    of the N post-mini-step observations and the mean of the N rewards (eq 24); the previous-
    action entries of the observation hold the previous phases. The CPG state carries over
    from step to step and restarts with the episode.

    ``info`` holds ``joint_targets`` (shape (n, 4): the targets of the n mini-steps run, n = N
    unless the robot fell mid-cycle), ``mini_steps`` (n), ``x_position`` and ``distance`` after
    the last mini-step, ``energy`` and ``mechanical_energy`` summed over the cycle,
    ``cost_of_transport`` since the reset, and the reward terms averaged like the reward.

    ``env`` is a :class:`QuadrupedEnv`, possibly inside :class:`MiniStepWrapper` s.
    :attr:`mini_step_hook`, if set, is called after every mini-step (e.g. to read the foot
    contacts or render a frame mid-cycle).
    """

    def __init__(self, env: gym.Env[np.ndarray, np.ndarray], cpg: CPGParams | None = None) -> None:
        gym.utils.RecordConstructorArgs.__init__(self, cpg=cpg)
        gym.Wrapper.__init__(self, env)
        if not callable(getattr(env, "advance", None)):
            raise TypeError(
                f"CPGActionWrapper steps its env one physics mini-step at a time with advance(), "
                f"which {env} does not have: between it and the QuadrupedEnv, put only "
                "cpgquad.envs.MiniStepWrapper subclasses (a plain wrapper would be skipped)"
            )
        dt = env.get_wrapper_attr("sim").dt
        params = cpg or CPGParams(dt=dt)
        if not math.isclose(params.dt, dt, rel_tol=1e-9):
            raise ConfigError(
                f"CPG dt = {params.dt} differs from the simulation step {dt}; "
                "the CPG is updated once per mini-step of the simulation, so they must be equal"
            )
        self.cpg = CPG.from_params(params)
        self.action_space = gym.spaces.Box(-math.pi, math.pi, shape=(NUM_LEGS,), dtype=np.float32)
        self.metadata = {**env.metadata, "render_fps": params.f}
        self.mini_step_hook: Callable[[], None] | None = None
        self._clip_targets: Callable[[np.ndarray], np.ndarray] = env.get_wrapper_attr(
            "clip_targets"
        )

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        obs, info = self.env.reset(seed=seed, options=options)
        self.cpg.reset(seed=int(self.np_random.integers(2**31)))
        return obs, info

    def step(
        self, action: np.ndarray
    ) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        phases = check_action(action, "QuadrupedCPG-v0")
        targets = self._clip_targets(self.cpg.cycle(phases))
        advance = self.env.advance  # type: ignore[attr-defined]
        hook = self.mini_step_hook
        rows, term_rows = [], []
        fallen = False
        for target in targets.tolist():
            values, terms, fallen = advance(target)
            rows.append(values)
            term_rows.append(terms)
            if hook is not None:
                hook()
            if fallen:
                break
        n = len(rows)
        # column sums of small tuples: plain Python beats building a (24, 46) array here
        obs = np.array([sum(column) for column in zip(*rows, strict=True)], dtype=np.float64)
        obs = (obs / n).astype(np.float32)
        sums = [sum(column) for column in zip(*term_rows, strict=True)]
        obs[PREVIOUS_ACTION] = phases
        info: dict[str, Any] = {key: total / n for key, total in zip(STEP_TERMS, sums, strict=True)}
        for key in _SUMMED_TERMS:
            info[key] *= n
        info.update(
            x_position=self.env.get_wrapper_attr("x_position"),
            distance=self.env.get_wrapper_attr("distance"),
            cost_of_transport=self.env.get_wrapper_attr("cost_of_transport"),
            joint_targets=targets[:n],
            mini_steps=n,
        )
        reward = info["reward_forward"] + info["reward_energy"] + info["reward_alive"]
        return obs, reward, fallen, False, info

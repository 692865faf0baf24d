"""CPG action wrapper: one RL step = one CPG cycle of N physics mini-steps (paper eq 24)."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np

from cpgquad.cpg import CPG, CPGParams
from cpgquad.envs.quadruped import PREVIOUS_ACTION_SLICE, STEP_TERMS, QuadrupedEnv, check_action

_SUMMED_TERMS = ("energy", "mechanical_energy")
"""Terms summed over the cycle; the reward terms are averaged like the reward (eq 24)."""


class CPGActionWrapper(gym.Wrapper):
    """Turn 4 oscillator phases into one cycle of joint targets for a :class:`QuadrupedEnv`.

    ``step(phases)`` runs the N = 1/(f T) mini-steps of one CPG cycle (eq 23). Each mini-step
    updates the CPG once (eq 22) and sends its output to the servos. The step returns the mean
    of the N post-mini-step observations and the mean of the N rewards (eq 24); the previous-
    action entries of the observation hold the previous phases. The CPG state carries over
    from step to step and restarts with the episode.

    ``info`` holds ``joint_targets`` (shape (n, 4): the targets of the n mini-steps run, n = N
    unless the robot fell mid-cycle), ``mini_steps`` (n), ``x_position`` and ``distance`` after
    the last mini-step, ``energy`` and ``mechanical_energy`` summed over the cycle, and the
    reward terms averaged like the reward.
    """

    def __init__(self, env: QuadrupedEnv, cpg: CPGParams | None = None) -> None:
        super().__init__(env)
        params = cpg or CPGParams(dt=env.unwrapped.sim.dt)
        if not math.isclose(params.dt, env.unwrapped.sim.dt, rel_tol=1e-9):
            raise ValueError(
                f"CPG dt = {params.dt} differs from the simulation step {env.unwrapped.sim.dt}; "
                "the CPG is updated once per physics step, so they must be equal"
            )
        self.cpg = CPG.from_params(params)
        self.action_space = gym.spaces.Box(-math.pi, math.pi, shape=(4,), dtype=np.float32)
        self.metadata = {**env.metadata, "render_fps": params.f}

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        obs, info = self.env.reset(seed=seed, options=options)
        phase_seed = int(self.env.unwrapped.np_random.integers(2**31))
        self.cpg.reset(seed=phase_seed)
        obs[PREVIOUS_ACTION_SLICE] = 0.0
        return obs, info

    def step(self, action):
        phases = check_action(action, "QuadrupedCPG-v0")
        env: QuadrupedEnv = self.env.unwrapped
        targets = env.clip_targets(self.cpg.cycle(phases))
        rows, term_rows = [], []
        fallen = False
        for target in targets.tolist():
            values, terms, fallen = env.advance(target)
            rows.append(values)
            term_rows.append(terms)
            if fallen:
                break
        n = len(rows)
        # column sums of small tuples: plain Python beats building a (24, 46) array here
        obs = np.array([sum(column) for column in zip(*rows, strict=True)], dtype=np.float64)
        obs = (obs / n).astype(np.float32)
        sums = [sum(column) for column in zip(*term_rows, strict=True)]
        obs[PREVIOUS_ACTION_SLICE] = phases
        info = {key: total / n for key, total in zip(STEP_TERMS, sums, strict=True)}
        for key in _SUMMED_TERMS:
            info[key] *= n
        info.update(
            x_position=env.x_position,
            distance=env.distance,
            joint_targets=targets[:n],
            mini_steps=n,
        )
        reward = info["reward_forward"] + info["reward_energy"] + info["reward_alive"]
        return obs, reward, fallen, False, info

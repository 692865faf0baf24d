"""A frozen copy of a learned policy that evaluation workers can hold and run themselves."""

from __future__ import annotations

import uuid
from collections.abc import Callable

import numpy as np
from stable_baselines3.common.policies import BasePolicy

MIN_ROWS = 16
"""Every forward pass has at least this many rows (zero rows pad a smaller batch).

CPU BLAS libraries pick other kernels for a handful of rows, whose rounding differs in the last
bit from the kernel of larger batches; one differing bit grows over a long rollout. From 16
rows up a row's result does not depend on the other rows (``tests/test_rollouts.py`` checks
it), so a candidate's actions are the same whichever worker, and beside which others, it runs.
"""


class ActorPolicy:
    """Deterministic actions of a snapshot of an SB3 policy (``predict(deterministic=True)``).

    The snapshot is a CPU copy made from the policy's constructor parameters and state dict:
    training the original afterwards does not change it, and it pickles small (no view of
    anybody else's tensors), so :class:`~cpgquad.rollouts.CandidateEvaluator` sends it to each
    worker once and the workers step their candidates without a round trip per RL step.
    ``token`` names the snapshot: workers that hold it are not sent it again. ``to_env`` maps
    the policy's actions to the env's (e.g. learner actions to CPG phases); it must pickle,
    i.e. be a module-level function.
    """

    def __init__(
        self,
        policy: BasePolicy,
        to_env: Callable[[np.ndarray], np.ndarray] | None = None,
    ) -> None:
        snapshot = type(policy)(**policy._get_constructor_parameters())
        snapshot.load_state_dict(policy.state_dict())
        snapshot.set_training_mode(False)
        self.policy = snapshot.to("cpu")
        self.to_env = to_env
        self.token = uuid.uuid4().hex

    def __call__(self, observations: np.ndarray) -> np.ndarray:
        """Actions (n, action_dim) for observations (n, obs_dim)."""
        n = len(observations)
        if n < MIN_ROWS:
            padding = np.zeros((MIN_ROWS - n, *observations.shape[1:]), observations.dtype)
            observations = np.concatenate([observations, padding])
        actions = self.policy.predict(observations, deterministic=True)[0][:n]
        return actions if self.to_env is None else self.to_env(actions)

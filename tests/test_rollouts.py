"""Worker-side rollouts: each worker holds a copy of pi_pop and runs its candidates itself."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch as th

from cpgquad import CPG_ENV_ID, Morphology, MorphologyBounds
from cpgquad.agents import DualSAC, MorphologyPolicy
from cpgquad.rollouts import ActorPolicy, CandidateEvaluator


@pytest.fixture(scope="module")
def agent() -> DualSAC:
    """A DualSAC trained a little, so that pi_pop is not its initial near-constant policy."""
    threads = th.get_num_threads()
    th.set_num_threads(1)
    model = DualSAC(
        MorphologyPolicy,
        gym.make(CPG_ENV_ID, max_episode_steps=10),
        buffer_size=200,
        pop_buffer_size=400,
        batch_size=16,
        learning_starts=10,
        policy_kwargs={"net_arch": [64, 64]},
        device="cpu",
        seed=0,
    )
    model.learn(60)
    yield model
    th.set_num_threads(threads)


def bodies(n: int) -> list[Morphology]:
    rng = np.random.default_rng(7)
    return [MorphologyBounds().sample(rng) for _ in range(n)]


def test_a_row_of_the_snapshot_does_not_depend_on_the_other_rows(agent) -> None:
    pi_pop = ActorPolicy(agent.pop_policy)
    obs = agent.pop_replay_buffer.observations[:40, 0]
    full = pi_pop(obs)
    for start, size in [(0, 1), (3, 2), (5, 7), (1, 15), (2, 16), (9, 31)]:
        np.testing.assert_array_equal(pi_pop(obs[start : start + size]), full[start : start + size])
    # and it is pi_pop: the same actions as DualSAC.predict, up to float rounding
    expected = agent.predict(obs, deterministic=True, network="population")[0]
    np.testing.assert_allclose(full, expected, rtol=0, atol=1e-5)


def test_the_snapshot_is_frozen_when_training_goes_on(agent) -> None:
    obs = agent.pop_replay_buffer.observations[:20, 0]
    pi_pop = ActorPolicy(agent.pop_policy)
    before = pi_pop(obs)
    agent.learn(10, reset_num_timesteps=False)
    np.testing.assert_array_equal(pi_pop(obs), before)
    assert not np.array_equal(ActorPolicy(agent.pop_policy)(obs), before)


def test_worker_side_rollouts_equal_the_per_step_evaluator(agent) -> None:
    pi_pop = ActorPolicy(agent.pop_policy)
    candidates = bodies(5)

    def in_main_process(obs: np.ndarray) -> np.ndarray:  # not an ActorPolicy: per-step trips
        return pi_pop(obs)

    with CandidateEvaluator(horizon=25, discount=0.95, workers=2, seed=3) as evaluator:
        worker_side = evaluator.evaluate(pi_pop, candidates)
        per_step = evaluator.evaluate(in_main_process, candidates)
        # a pair (the BO batch size) and a single body use other splits over the workers
        pair = evaluator.evaluate(pi_pop, candidates[1:3])
        single = evaluator.evaluate(pi_pop, candidates[4:])
    with CandidateEvaluator(horizon=25, discount=0.95, workers=0, seed=3) as evaluator:
        local = evaluator.evaluate(pi_pop, candidates)
    assert worker_side == per_step == local
    assert pair == worker_side[1:3] and single == worker_side[4:]
    assert len({r.fitness for r in worker_side}) == 5  # five different rollouts
    assert any(r.distance != 0 for r in worker_side)


def test_a_new_snapshot_replaces_the_one_the_workers_hold(agent) -> None:
    candidates = bodies(2)
    first = ActorPolicy(agent.pop_policy)
    agent.learn(10, reset_num_timesteps=False)
    second = ActorPolicy(agent.pop_policy)
    with CandidateEvaluator(horizon=10, workers=2) as evaluator:
        with_first = evaluator.evaluate(first, candidates)
        with_second = evaluator.evaluate(second, candidates)
    with CandidateEvaluator(horizon=10, workers=0) as evaluator:
        assert evaluator.evaluate(second, candidates) == with_second
        assert evaluator.evaluate(first, candidates) == with_first

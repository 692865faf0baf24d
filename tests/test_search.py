"""Searcher interface, GP-UCB searcher and the parallel candidate evaluator."""

import gymnasium as gym
import numpy as np
import pytest

import cpgquad
from cpgquad.config import make_searcher
from cpgquad.gaits import CLASSICAL_GAITS
from cpgquad.morphology import Morphology, MorphologyBounds
from cpgquad.rollouts import CandidateEvaluator, Evaluation
from cpgquad.search import derived_seed
from cpgquad.search.bo import BayesianSearcher

OPTIMUM = np.array([0.9, 1.1, 0.85, 1.0, 1.15, 0.95])


def score(m: Morphology) -> Evaluation:
    fitness = -float(((m.to_array() - OPTIMUM) ** 2).sum())
    return Evaluation(fitness, fitness, 0.0, 0.0, 1, False)


def run_search(searcher, iteration=0):
    searcher.begin(iteration)
    batches = []
    while candidates := searcher.ask():
        batches.append(len(candidates))
        searcher.tell(candidates, [score(m) for m in candidates])
    return batches


def test_bo_budget_and_improvement_over_its_random_phase():
    searcher = BayesianSearcher(
        MorphologyBounds(), seed=0, random_steps=12, bo_steps=8, batch_size=2
    )
    batches = run_search(searcher)
    assert batches == [12, 2, 2, 2, 2]  # the random phase at once, then BO rounds of 2
    fitness = [e.fitness for e in searcher.evaluations]
    assert max(fitness[12:]) > max(fitness[:12])  # the GP's picks beat uniform sampling
    assert searcher.best() == searcher.candidates[int(np.argmax(fitness))]


def test_bo_is_deterministic_and_fresh_each_iteration():
    def trace(iteration):
        searcher = BayesianSearcher(MorphologyBounds(), seed=3, random_steps=5, bo_steps=3)
        run_search(searcher, iteration)
        return [m.to_array() for m in searcher.candidates]

    np.testing.assert_array_equal(trace(1), trace(1))
    assert not np.array_equal(trace(1)[0], trace(2)[0])
    searcher = BayesianSearcher(MorphologyBounds(), seed=3, random_steps=5, bo_steps=3)
    run_search(searcher, 1)
    run_search(searcher, 1)  # a second begin forgets the first search
    assert len(searcher.candidates) == 8


def test_bo_suggests_on_one_blas_thread(monkeypatch):
    from bayes_opt import BayesianOptimization
    from threadpoolctl import threadpool_info, threadpool_limits

    threads = []
    suggest = BayesianOptimization.suggest

    def recording(self):
        threads.append(max(i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"))
        return suggest(self)

    monkeypatch.setattr(BayesianOptimization, "suggest", recording)
    searcher = BayesianSearcher(MorphologyBounds(), seed=0, random_steps=4, bo_steps=2)
    with threadpool_limits(limits=2):  # as on a 2-core machine
        run_search(searcher)
    assert threads == [1, 1]


def test_bo_acquisition_settings_reach_bayes_opt_and_proposals_stay_seeded(monkeypatch):
    from bayes_opt import acquisition

    settings = []
    suggest = acquisition.UpperConfidenceBound.suggest

    def recording(self, *args, **kwargs):
        settings.append((kwargs["n_random"], kwargs["n_smart"]))
        return suggest(self, *args, **kwargs)

    monkeypatch.setattr(acquisition.UpperConfidenceBound, "suggest", recording)

    def trace(samples, restarts):
        searcher = BayesianSearcher(
            MorphologyBounds(),
            seed=5,
            random_steps=6,
            bo_steps=5,
            acquisition_samples=samples,
            acquisition_restarts=restarts,
        )
        batches = run_search(searcher)
        return batches, np.array([m.to_array() for m in searcher.candidates])

    batches, points = trace(500, 1)
    assert settings == [(500, 1)] * 5  # one suggestion per GP-UCB step, with these settings
    again_batches, again = trace(500, 1)
    assert batches == again_batches == [6, 2, 2, 1]
    np.testing.assert_array_equal(points, again)  # same seed, same points, bit for bit
    _, without_restarts = trace(500, 0)
    np.testing.assert_array_equal(points[:6], without_restarts[:6])  # the random phase
    assert not np.array_equal(points[6:], without_restarts[6:])  # L-BFGS-B moved the picks


def test_derived_seed_depends_on_every_part():
    assert derived_seed(0, 1, "bo") == derived_seed(0, 1, "bo")
    assert len({derived_seed(0, 1, "bo"), derived_seed(1, 0, "bo"), derived_seed(0, 1, "x")}) == 3


@pytest.mark.parametrize(
    ("options", "fragment"),
    [
        ({"name": "annealing"}, "optimizer 'annealing' is not known; allowed: bo"),
        (
            {"name": "bo", "random_steps": 0},
            "optimizer.random_steps = 0 must be a whole number >= 1",
        ),
        ({"name": "bo", "bo_steps": -1}, "optimizer.bo_steps = -1 must be a whole number >= 0"),
        ({"name": "bo", "beta": 0.0}, "optimizer.beta = 0.0 must be a finite number > 0"),
        (
            {"name": "bo", "acquisition_restarts": -1},
            "optimizer.acquisition_restarts = -1 must be a whole number >= 0",
        ),
        (
            {"name": "bo", "acquisition_samples": 0, "acquisition_restarts": 0},
            "optimizer.acquisition_samples = 0 and optimizer.acquisition_restarts = 0",
        ),
    ],
)
def test_bad_searcher_options(options, fragment):
    with pytest.raises(ValueError) as err:
        make_searcher(options, MorphologyBounds(), 0)
    assert fragment in str(err.value)


def trot(obs):
    return np.tile(CLASSICAL_GAITS["trot"], (len(obs), 1)).astype(np.float32)


def by_hand(morphology, horizon, discount):
    """Eq 30 for one body, with a plain gymnasium loop."""
    env = gym.make(cpgquad.CPG_ENV_ID, morphology=morphology)
    env.reset(seed=0)
    fitness, total, weight = 0.0, 0.0, 1.0
    for _ in range(horizon):
        _, reward, terminated, _, info = env.step(CLASSICAL_GAITS["trot"].astype(np.float32))
        fitness += weight * reward
        total += reward
        weight *= discount
        if terminated:
            break
    env.close()
    return fitness, total, info["distance"]


@pytest.mark.parametrize("workers", [0, 2])
def test_evaluator_matches_a_hand_written_rollout(workers):
    bodies = [
        Morphology.nominal(),
        Morphology(1.1, 0.9, 1.2, 1.0, 0.8, 1.0),
        Morphology(0.8, 1.2, 0.8, 1.2, 1.2, 0.8),
    ]
    with CandidateEvaluator(horizon=6, discount=0.9, workers=workers) as evaluator:
        results = evaluator.evaluate(trot, bodies)
        again = evaluator.evaluate(trot, bodies[::-1])
    for body, result in zip(bodies, results, strict=True):
        fitness, total, distance = by_hand(body, 6, 0.9)
        assert result.fitness == pytest.approx(fitness, rel=1e-9)
        assert result.episode_return == pytest.approx(total, rel=1e-9)
        assert result.distance == pytest.approx(distance, rel=1e-9)
        assert result.steps == 6 and not result.fell
    assert [r.fitness for r in again] == [r.fitness for r in results[::-1]]


def test_evaluator_calls_the_policy_once_per_step_for_all_candidates():
    calls = []

    def policy(obs):
        calls.append(obs.shape)
        return trot(obs)

    bodies = [MorphologyBounds().sample(np.random.default_rng(i)) for i in range(5)]
    with CandidateEvaluator(horizon=4, workers=0) as evaluator:
        evaluator.evaluate(policy, bodies)
    assert calls == [(5, 46)] * 4


def test_evaluator_bad_settings():
    with pytest.raises(ValueError, match=r"evaluation\.horizon = 0 must be a whole number >= 1"):
        CandidateEvaluator(horizon=0)
    with pytest.raises(ValueError, match=r"evaluation.discount = 1.5 must be in \(0, 1\]"):
        CandidateEvaluator(discount=1.5)
    with pytest.raises(ValueError, match=r"evaluation\.workers = -1"):
        CandidateEvaluator(workers=-1)

"""Morphology baselines: uniform, PSO on rollouts, co-adaptation's PSO on Q_pop (issue 5)."""

import json
import wsgiref.util
from pathlib import Path

import numpy as np
import optuna
import pytest
import torch as th
from hydra import compose, initialize_config_module
from optuna.storages import JournalStorage
from optuna.storages.journal import JournalFileBackend
from optuna_dashboard import wsgi

from cpgquad.agents.buffers import stored_size
from cpgquad.config import make_coopt, make_searcher, register_all
from cpgquad.coopt import CoOptimization, NullTracker
from cpgquad.morphology import MORPHOLOGY_FIELDS, Morphology, MorphologyBounds
from cpgquad.observation import OBS_ENV_DIM
from cpgquad.rollouts import ActorPolicy, Evaluation
from cpgquad.search import searchers
from cpgquad.search.coadapt import CoadaptSearcher
from cpgquad.search.pso import PSOSearcher
from cpgquad.search.uniform import UniformSearcher

register_all()
OPTIMIZERS = list(searchers())  # every registered searcher, so a new one is tested here
BASELINES = [name for name in OPTIMIZERS if name != "bo"]  # bo's resume: test_coopt's kill -9
SEARCHED = ["iteration-0001", "iteration-0002"]  # smoke: 2 hand-set bodies, 2 searched ones
XI = [f"xi{k}" for k in range(1, 7)]


class Interrupted(Exception):
    """Stands for the process dying at that point."""


class StopAfter(NullTracker):
    """Interrupts the run right after iteration ``iteration`` was checkpointed."""

    def __init__(self, iteration: int) -> None:
        super().__init__()
        self.iteration = iteration

    def log_iteration(self, row, xi_new):
        super().log_iteration(row, xi_new)
        if int(row["iteration"]) == self.iteration:
            raise Interrupted


def config(optimizer: str, *extra: str):
    with initialize_config_module(config_module="cpgquad.conf", version_base="1.3"):
        return compose(
            config_name="coopt", overrides=["experiment=smoke", f"optimizer={optimizer}", *extra]
        )


def co_optimization(
    optimizer: str, folder: Path, tracker: NullTracker | None = None, resume: bool = False
) -> CoOptimization:
    return make_coopt(
        config(optimizer),
        folder,
        log=lambda _: None,
        tracker=tracker or NullTracker(),
        resume=resume,
    )


def tables(folder: Path) -> tuple[list[str], str, str, str]:
    iterations = (folder / "iterations.csv").read_text().splitlines()
    header = iterations[0].split(",")
    # the columns that measure time differ from run to run
    timed = {k for k, name in enumerate(header) if name == "wall_time" or name.startswith("time_")}
    rows = [",".join(v for k, v in enumerate(r.split(",")) if k not in timed) for r in iterations]
    candidates, probes, gait = (
        (folder / name).read_text() for name in ("candidates.csv", "probes.csv", "gait.json")
    )
    return rows, candidates, probes, gait


def csv_rows(path: Path) -> list[dict[str, str]]:
    """A run table's rows, as text by column name."""
    lines = path.read_text().splitlines()
    header = lines[0].split(",")
    return [dict(zip(header, line.split(","), strict=True)) for line in lines[1:]]


def studies(folder: Path) -> dict[str, list[tuple]]:
    storage = JournalStorage(JournalFileBackend(str(folder / "optuna.journal")))
    return {
        s.study_name: [
            (t.state, t.params, t.values, t.user_attrs)
            for t in optuna.load_study(study_name=s.study_name, storage=storage).trials
        ]
        for s in storage.get_all_studies()
    }


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    """Each optimizer's smoke co-optimisation, run through; (folder, trained agent)."""
    runs = {}
    for optimizer in OPTIMIZERS:
        folder = tmp_path_factory.mktemp(optimizer) / "run"
        run = co_optimization(optimizer, folder)
        run.run()
        runs[optimizer] = folder, run.agent
    return runs


@pytest.mark.parametrize("optimizer", BASELINES)
def test_interrupted_then_resumed_ends_like_an_uninterrupted_run(
    uninterrupted, tmp_path, optimizer
):
    reference = uninterrupted[optimizer][0]
    folder = tmp_path / "run"
    with pytest.raises(Interrupted):
        co_optimization(optimizer, folder, tracker=StopAfter(1)).run()
    assert len((folder / "iterations.csv").read_text().splitlines()) == 1 + 2
    co_optimization(optimizer, folder, resume=True).run()
    assert tables(folder) == tables(reference)
    assert studies(folder) == studies(reference)
    assert sorted(studies(reference)) == SEARCHED  # one study per search, in the run folder


def test_pso_killed_in_mid_search_repeats_that_search_identically(uninterrupted, tmp_path):
    reference = uninterrupted["pso"][0]
    folder = tmp_path / "run"
    run = co_optimization("pso", folder)
    evaluate, calls = run.evaluator.evaluate, []

    def dies_in_the_second_generation_of_iteration_2(policy, candidates, horizon=None, **kw):
        if isinstance(policy, ActorPolicy):  # pi_pop's rollouts; the gait probes' are not
            calls.append(len(candidates))
        # pi_pop in iteration 0: xi (1 call); 1: xi, 2 generations; 2: xi, 1st generation
        if len(calls) == 1 + 3 + 2 + 1:
            raise Interrupted
        return evaluate(policy, candidates, horizon, **kw)

    run.evaluator.evaluate = dies_in_the_second_generation_of_iteration_2
    with pytest.raises(Interrupted):
        run.run()
    partial = studies(folder)["iteration-0002"]
    assert [state for state, *_ in partial] == [optuna.trial.TrialState.COMPLETE] * 3 + [
        optuna.trial.TrialState.RUNNING] * 3  # fmt: skip
    co_optimization("pso", folder, resume=True).run()
    assert tables(folder) == tables(reference)
    assert studies(folder) == studies(reference)


def dashboard_get(folder: Path, path: str) -> dict:
    """What optuna-dashboard's API answers for ``path`` on the run's journal."""
    app = wsgi(JournalStorage(JournalFileBackend(str(folder / "optuna.journal"))))
    environ: dict = {}
    wsgiref.util.setup_testing_defaults(environ)
    environ["PATH_INFO"] = path
    status = []
    body = b"".join(app(environ, lambda code, headers, exc_info=None: status.append(code)))
    assert status == ["200 OK"], body[:500]
    return json.loads(body)


@pytest.mark.parametrize("optimizer", OPTIMIZERS)
def test_optuna_dashboard_opens_every_optimizers_journal(uninterrupted, optimizer):
    folder = uninterrupted[optimizer][0]
    summaries = dashboard_get(folder, "/api/studies")["study_summaries"]
    assert [s["study_name"] for s in summaries] == SEARCHED
    recorded = studies(folder)
    for summary in summaries:
        study = dashboard_get(folder, f"/api/studies/{summary['study_id']}")
        assert len(study["trials"]) == len(recorded[summary["study_name"]]) > 0
        assert {"key": "optimizer", "value": optimizer} in study["user_attrs"]


def test_bo_journal_holds_every_evaluated_candidate(uninterrupted):
    folder = uninterrupted["bo"][0]
    recorded = studies(folder)
    candidates = csv_rows(folder / "candidates.csv")
    for name in SEARCHED:
        rows = [c for c in candidates if int(c["iteration"]) == int(name.split("-")[1])]
        trials = recorded[name]
        assert len(trials) == len(rows) == 5  # smoke: 3 random + 2 GP-UCB
        assert [t[3]["proposal"] for t in trials] == ["random"] * 3 + ["gp-ucb"] * 2
        for (state, params, values, attrs), row in zip(trials, rows, strict=True):
            assert state == optuna.trial.TrialState.COMPLETE
            assert [params[n] for n in MORPHOLOGY_FIELDS] == [float(row[x]) for x in XI]
            assert values == [float(row["fitness"])]
            assert attrs["distance"] == float(row["distance"])


def test_pso_run_evaluates_whole_generations_and_moves_to_the_best(uninterrupted):
    folder = uninterrupted["pso"][0]
    recorded = studies(folder)
    rows = csv_rows(folder / "iterations.csv")
    assert [r["candidates"] for r in rows] == ["0", "6", "6", "0"]  # 3 particles x 2 generations
    for name, row in zip(SEARCHED, rows[2:], strict=True):
        trials = recorded[name]
        assert len(trials) == 6
        best = max(trials, key=lambda t: t[2][0])
        assert [float(row[x]) for x in XI] == [best[1][n] for n in MORPHOLOGY_FIELDS]


def test_uniform_run_trains_on_its_draws_without_candidates(uninterrupted):
    folder = uninterrupted["uniform"][0]
    recorded = studies(folder)
    rows = csv_rows(folder / "iterations.csv")
    assert [r["candidates"] for r in rows] == ["0"] * 4
    assert (folder / "candidates.csv").read_text().count("\n") == 1  # the header only
    for name, row in zip(SEARCHED, rows[2:], strict=True):
        ((state, params, _, attrs),) = recorded[name]
        assert state == optuna.trial.TrialState.PRUNED and attrs == {"chosen": True}
        assert [float(row[x]) for x in XI] == [params[n] for n in MORPHOLOGY_FIELDS]


def test_uniform_draws_are_seeded_within_bounds_and_cover_them():
    bounds = MorphologyBounds.from_mapping(
        {n: (0.9, 1.1) if n == "body_width" else (0.8, 1.2) for n in MORPHOLOGY_FIELDS}
    )

    def draws(seed, iterations=range(200)):
        searcher = UniformSearcher(bounds, seed=seed)
        out = []
        for i in iterations:
            searcher.begin(i)
            assert searcher.ask() == []
            out.append(searcher.best().to_array())
        return np.array(out)

    xs = draws(0)
    assert ((xs >= bounds.low) & (xs <= bounds.high)).all()
    width = np.array(bounds.high) - np.array(bounds.low)
    assert (xs.max(0) - xs.min(0) > 0.9 * width).all()  # 200 uniform draws span the box
    assert abs(xs[:, 0].mean() - 1.0) < 0.015  # mean of U(0.9, 1.1): 1.0, sd of mean 0.0041
    np.testing.assert_array_equal(draws(0, [5, 7]), xs[[5, 7]])  # seeded by (seed, iteration)
    assert not np.array_equal(draws(1, [5]), xs[[5]])


def test_pso_searcher_finds_a_shifted_sphere_optimum():
    optimum = np.array([0.9, 1.1, 0.85, 1.0, 1.15, 0.95])
    searcher = PSOSearcher(MorphologyBounds(), seed=0, particles=12, generations=30)
    searcher.begin(0)
    batches = []
    while candidates := searcher.ask():
        batches.append(len(candidates))
        values = [-float(((m.to_array() - optimum) ** 2).sum()) for m in candidates]
        searcher.tell(candidates, [Evaluation(v, v, 0.0, 0.0, 1, False) for v in values])
    assert batches == [12] * 30
    np.testing.assert_allclose(searcher.best().to_array(), optimum, atol=0.01)


def direct_fitness(agent, states: np.ndarray, xi: np.ndarray) -> float:
    """Q_pop(s_xi, mu_pop(s_xi)), min of the twin critics, one state at a time."""
    policy, values = agent.pop_policy, []
    with th.no_grad():
        for state in states:
            obs = np.concatenate([state[:OBS_ENV_DIM], xi]).astype(np.float32)[None]
            obs = th.as_tensor(obs)
            action = policy.actor(obs, deterministic=True)
            q1, q2 = policy.critic(obs, action)
            values.append(min(float(q1), float(q2)))
    return float(np.mean(values))


def test_coadapt_scores_a_generation_in_one_forward_and_its_fitness_is_q(uninterrupted):
    agent = uninterrupted["coadapt"][1]
    forwards = {"actor": 0, "critic": 0}
    hooks = [
        getattr(agent.pop_policy, name).register_forward_hook(
            lambda *_, name=name: forwards.__setitem__(name, forwards[name] + 1)
        )
        for name in forwards
    ]
    searcher = CoadaptSearcher(
        MorphologyBounds(), seed=0, particles=7, generations=3, start_states=5
    )
    try:
        searcher.begin(4, agent)
    finally:
        for hook in hooks:
            hook.remove()
    assert forwards == {"actor": 3, "critic": 3}
    assert searcher.ask() == []
    trials = searcher.swarm_study.trials
    assert len(trials) == 21
    states = searcher.surrogate.states.numpy()
    stored = agent.pop_replay_buffer.observations[: stored_size(agent.pop_replay_buffer), 0]
    assert all((stored == s).all(axis=1).any() for s in states)  # start states come from D_pop
    best = max(trials, key=lambda t: t.value)
    xi = np.array([best.params[n] for n in MORPHOLOGY_FIELDS])
    np.testing.assert_allclose(best.value, direct_fitness(agent, states, xi), rtol=1e-5)
    np.testing.assert_array_equal(searcher.best().to_array(), xi)
    nominal = Morphology.nominal().to_array()
    np.testing.assert_allclose(
        searcher.surrogate(nominal[None])[0], direct_fitness(agent, states, nominal), rtol=1e-5
    )
    again = CoadaptSearcher(MorphologyBounds(), seed=0, particles=7, generations=3, start_states=5)
    again.begin(4, agent)
    np.testing.assert_array_equal(again.surrogate.states.numpy(), states)  # seeded
    again.begin(5, agent)
    assert not np.array_equal(again.surrogate.states.numpy(), states)


def test_coadapt_journal_holds_each_generations_best(uninterrupted):
    folder = uninterrupted["coadapt"][0]
    recorded = studies(folder)
    for trials in recorded.values():
        assert [attrs["generation"] for *_, attrs in trials] == [0, 1, 2, 3]  # smoke: 4
    assert (folder / "candidates.csv").read_text().count("\n") == 1


@pytest.mark.parametrize(
    ("options", "fragment"),
    [
        ({"name": "pso", "particles": 0}, "optimizer.particles = 0 must be a whole number >= 1"),
        ({"name": "pso", "generations": 1.5}, "optimizer.generations = 1.5 must be a whole"),
        ({"name": "pso", "w": -0.1}, "optimizer.w = -0.1 must be a finite number >= 0"),
        ({"name": "coadapt", "velocity_clamp": 0.0}, "optimizer.velocity_clamp = 0.0 must be"),
        ({"name": "coadapt", "start_states": 0}, "optimizer.start_states = 0 must be a whole"),
        ({"name": "uniform", "particles": 3}, "optimizer 'uniform' has no option particles"),
        ({"name": "pso", "bo_steps": 3}, "optimizer 'pso' has no option bo_steps; allowed: "),
    ],
)
def test_bad_optimizer_options_are_refused(options, fragment):
    with pytest.raises(ValueError) as err:
        make_searcher(options, MorphologyBounds(), seed=0)
    assert fragment in str(err.value)


def test_bad_optimizer_overrides_are_refused_before_work_starts(tmp_path):
    with pytest.raises(ValueError, match=r"optimizer\.particles = -3 must be"):
        make_coopt(config("pso", "optimizer.particles=-3"), tmp_path)
    assert not any(tmp_path.iterdir())
    with pytest.raises(ValueError, match="coadapt needs the DualSAC agent"):
        CoadaptSearcher(MorphologyBounds()).begin(0)


def test_smoke_sizes_are_per_optimizer_and_defaults_are_fair():
    assert config("pso").optimizer.particles == 3
    assert config("bo").optimizer.random_steps == 3
    with initialize_config_module(config_module="cpgquad.conf", version_base="1.3"):
        bo = compose(config_name="coopt", overrides=["optimizer=bo"]).optimizer
        pso = compose(config_name="coopt", overrides=["optimizer=pso"]).optimizer
    assert pso.particles * pso.generations == bo.random_steps + bo.bo_steps  # same rollouts

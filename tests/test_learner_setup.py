"""The learner's set-up on the CPG env, the evaluation protocol and the one learned gait.

Defaults are checked against the YAML files read as plain YAML (not through the dataclasses
they feed); the protocol against rollouts added up by hand; the learned gait by reading it off
the very models the co-optimisation, ``cpgquad-gaits`` and ``cpgquad-train`` wrote.
"""

from __future__ import annotations

import csv
import dataclasses
import math
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch as th
import yaml
from hydra import compose, initialize_config_module
from stable_baselines3.common.callbacks import BaseCallback

import cpgquad
from cpgquad.agents import DualSAC, DualSACConfig, SACConfig
from cpgquad.agents.decisions import HeldDecisions
from cpgquad.agents.phases import PhaseActions, phases_from_actions
from cpgquad.config import make_coopt, make_gait_experiment, make_training, register_all
from cpgquad.errors import ConfigError
from cpgquad.gaits import CLASSICAL_GAITS, PHASE_NAMES, GaitRecord
from cpgquad.gaits.learned import circular_mean, learned_gait
from cpgquad.gaits.probe import GaitScorer, LearnedGaitProbe
from cpgquad.gaits.search import ConstantPhases
from cpgquad.morphology import XI_COLUMNS, Morphology
from cpgquad.rollouts import (
    CandidateEvaluator,
    EvaluationProtocol,
    evaluation_seeds,
    validation_protocol,
)
from cpgquad.training import KEPT_MODEL, learning_curve

register_all()

CONF = Path(cpgquad.__file__).parent / "conf" / "agent"
TINY = {"net_arch": [8, 8], "buffer_size": 200, "batch_size": 4, "learning_starts": 6}


def yaml_of(name: str) -> dict:
    return yaml.safe_load((CONF / f"{name}.yaml").read_text())


def compose_agent(name: str):
    with initialize_config_module("cpgquad.conf", version_base="1.3"):
        return compose("train", overrides=[f"agent={name}"]).agent


def cpg_env(steps: int = 50) -> gym.Env:
    return gym.make(cpgquad.CPG_ENV_ID, max_episode_steps=steps)


# ---------------------------------------------------------------------- defaults
@pytest.mark.parametrize("name", ["dual_sac", "sac", "dual_sac_paper", "sac_paper"])
def test_built_learner_has_the_set_up_its_yaml_says(name: str) -> None:
    from omegaconf import OmegaConf

    raw = yaml_of(name)
    config = OmegaConf.to_object(compose_agent(name))
    model = config.build(cpg_env(), seed=0)
    bound = raw["phase_range"] * math.pi
    assert model.action_space.high == pytest.approx([bound] * 4)
    assert model.warmup_hold == raw["warmup_hold"]
    assert model.gamma == pytest.approx(raw["gamma"] ** raw["decision_steps"])
    masked = model.actor.features_extractor.masked
    assert masked == ((0, 1) if raw["mask_position"] else ())
    if raw["ent_coef"] == "auto":  # SB3's learned coefficient, starting at 1
        assert model.log_ent_coef is not None
        assert th.exp(model.log_ent_coef).detach().numpy() == pytest.approx(1.0)
    else:
        assert float(model.ent_coef_tensor) == pytest.approx(float(raw["ent_coef"]))
        assert model.ent_coef_optimizer is None


@pytest.mark.parametrize(("name", "cls"), [("dual_sac", DualSACConfig), ("sac", SACConfig)])
def test_plain_python_defaults_are_the_yaml_defaults(name: str, cls: type) -> None:
    raw = {k: v for k, v in yaml_of(name).items() if k != "defaults"}
    assert raw == dataclasses.asdict(cls())


def test_paper_agents_differ_from_the_defaults_only_in_the_set_up() -> None:
    set_up = {"name", "ent_coef", "mask_position", "warmup_hold", "phase_range"}
    set_up |= {"relative_phases", "decision_steps"}
    for name in ("dual_sac", "sac"):
        new, paper = yaml_of(name), yaml_of(f"{name}_paper")
        assert {k for k in new if new[k] != paper.get(k)} <= set_up
        assert paper["ent_coef"] == "auto" and paper["phase_range"] == 1.0
        assert not paper["mask_position"] and paper["warmup_hold"] == 1


def test_masked_position_does_not_reach_the_networks() -> None:
    model = DualSACConfig(**TINY, mask_position=True).build(cpg_env(), seed=0)
    obs, _ = model.env.envs[0].reset(seed=1)
    moved = obs.copy()
    moved[:2] += [5.0, -3.0]  # x, y far away; z and everything else unchanged
    with th.no_grad():
        a, b = (model.actor(th.as_tensor(o)[None], deterministic=True) for o in (obs, moved))
    assert th.equal(a, b)
    moved[2] += 0.01  # z is seen
    with th.no_grad():
        c = model.actor(th.as_tensor(moved)[None], deterministic=True)
    assert not th.equal(a, c)


# ---------------------------------------------------------------------- warm-up, phases, decisions
class Actions(BaseCallback):
    def __init__(self) -> None:
        super().__init__()
        self.actions: list[np.ndarray] = []

    def _on_step(self) -> bool:
        self.actions.append(np.array(self.locals["actions"][0]))
        return True


def test_warm_up_holds_each_random_gait_for_warmup_hold_steps() -> None:
    config = DualSACConfig(**{**TINY, "learning_starts": 12}, warmup_hold=4)
    model = config.build(cpg_env(), seed=3)
    seen = Actions()
    model.learn(12, callback=seen)
    blocks = np.array(seen.actions).reshape(3, 4, 4)
    assert all(np.array_equal(block[0], row) for block in blocks for row in block)
    assert not np.array_equal(blocks[0, 0], blocks[1, 0])
    assert not np.array_equal(blocks[1, 0], blocks[2, 0])


def test_wide_box_wraps_onto_the_circle_and_relative_phases_fix_fl() -> None:
    pi = math.pi
    wrapped = phases_from_actions(np.array([1.5 * pi, -1.25 * pi, 0.5, pi]))
    assert wrapped == pytest.approx([-0.5 * pi, 0.75 * pi, 0.5, -pi], abs=1e-6)
    assert phases_from_actions(np.array([0.1, -0.2, 1.2 * pi])) == pytest.approx(
        [0.0, 0.1, -0.2, -0.8 * pi], abs=1e-6
    )
    env = PhaseActions(cpg_env(), phase_range=1.5, relative=True)
    assert env.action_space.shape == (3,) and env.action_space.high[0] == pytest.approx(1.5 * pi)
    with pytest.raises(ConfigError, match="phase_range"):
        SACConfig(phase_range=0.5)


def test_buffer_keeps_the_actors_own_action_beyond_pi() -> None:
    model = DualSACConfig(**TINY, phase_range=1.5).build(cpg_env(), seed=0)
    model.learn(6)  # warm-up only: uniform over the wide box
    stored = model.replay_buffer.actions[:6, 0] * 1.5 * math.pi  # SB3 stores [-1, 1]
    assert np.abs(stored).max() > math.pi  # outside the env's box, i.e. not wrapped


def test_held_decision_reward_is_the_discounted_sum_of_the_rl_steps() -> None:
    gamma, action = 0.9, CLASSICAL_GAITS["trot"].astype(np.float32)
    reference = cpg_env()
    reference.reset(seed=5)
    rewards = [reference.step(action)[1] for _ in range(6)]
    held = HeldDecisions(cpg_env(), 3, gamma)
    held.reset(seed=5)
    first, second = (held.step(action)[1] for _ in range(2))
    assert first == pytest.approx(rewards[0] + gamma * rewards[1] + gamma**2 * rewards[2])
    assert second == pytest.approx(rewards[3] + gamma * rewards[4] + gamma**2 * rewards[5])
    assert SACConfig(decision_steps=3).learner_steps(1000) == 334


# ---------------------------------------------------------------------- the protocol
def test_k_seed_evaluation_is_the_mean_of_k_single_seed_rollouts() -> None:
    body, steps = Morphology(), 4
    protocol = EvaluationProtocol()
    gait = ConstantPhases(CLASSICAL_GAITS["pace"])
    with CandidateEvaluator(horizon=steps, discount=1.0) as evaluator:
        summary = protocol.evaluate(evaluator, gait, body, steps)
        singles = [
            evaluator.evaluate(gait, [body], steps, seeds=[s])[0].distance for s in protocol.seeds
        ]
    assert len(set(singles)) > 1  # the seed matters, or this test would prove nothing
    mean = sum(singles) / len(singles)
    sd = math.sqrt(sum((d - mean) ** 2 for d in singles) / (len(singles) - 1))
    assert summary.mean() == pytest.approx(mean, rel=1e-12)
    assert summary.sd() == pytest.approx(sd, rel=1e-9)
    assert summary.to_row()["seeds"] == len(singles) == 5


def test_a_training_seed_is_refused_for_evaluation() -> None:
    seeds = evaluation_seeds()
    with pytest.raises(
        ConfigError, match=rf"evaluation seeds \[{seeds[2]}\] were used in training"
    ):
        EvaluationProtocol(training_seeds=(0, seeds[2]))
    with pytest.raises(ConfigError, match="were used in training"):
        EvaluationProtocol().with_training_seeds([seeds[0]])
    with pytest.raises(ConfigError, match="at least 5 distinct seeds"):
        EvaluationProtocol(seeds=(1, 2, 3, 4))
    with initialize_config_module("cpgquad.conf", version_base="1.3"):
        cfg = compose("coopt", overrides=["experiment=smoke", f"seed={seeds[0]}"])
    with pytest.raises(ConfigError, match="were used in training"):
        make_coopt(cfg, "unused")


# ---------------------------------------------------------------------- the learned gait
def test_circular_mean_of_phases_across_pi() -> None:
    phases = np.array([[math.pi - 0.1, 0.2, -0.5, 1.0], [-math.pi + 0.1, 0.4, -0.7, 1.0]])
    assert np.abs(circular_mean(phases)) == pytest.approx([math.pi, 0.3, 0.6, 1.0], abs=1e-6)


def _reread(model_path: Path, body: Morphology, env_kwargs: dict, steps: int) -> np.ndarray:
    model = DualSAC.load(model_path, device="cpu")
    kwargs = {k: v for k, v in env_kwargs.items() if k != "morphology"}
    with CandidateEvaluator(kwargs, steps, 1.0) as evaluator:
        return learned_gait(model, evaluator, body, EvaluationProtocol(), "individual", steps)


def test_coopt_gaits_and_train_report_the_same_learned_gait(tmp_path: Path) -> None:
    """Each app's phases are learned_gait of the model it saved (hence one definition); the
    co-optimisation probes only at the end of each body here, so its kept gait is the final
    model's (the keep rule itself: test_coopt and the kept-gait tests below)."""
    tiny = ["agent.net_arch=[8,8]", "agent.batch_size=4", "agent.learning_starts=4"]
    with initialize_config_module("cpgquad.conf", version_base="1.3"):
        coopt_cfg = compose(
            "coopt",
            overrides=["experiment=smoke", "iterations=1", "initial_morphologies=[[1,1,1,1,1,1]]",
                       "evaluation.gait_steps=3", "evaluation.probe_every=0",
                       "training.steps_per_morphology=8",
                       "training.initial_steps_per_morphology=12", *tiny],
        )  # fmt: skip
        train_cfg = compose(
            "train",
            overrides=["total_timesteps=8", "env.max_episode_steps=8", "gait_steps=3",
                       "evaluation_steps=2", "agent.buffer_size=100", "probe_every=4",
                       "validation_seeds=2", "agent.pop_buffer_size=100", *tiny],
        )  # fmt: skip
    run = make_coopt(coopt_cfg, tmp_path / "coopt")
    rows = run.run()
    assert [row["timesteps"] for row in rows] == [12, 12 + 8]  # hand-set body, then searched
    env_kwargs = {**run.env_kwargs}
    searched = Morphology.from_array([rows[-1][c] for c in XI_COLUMNS])  # the last body trained
    coopt_model = run.folder.checkpoint_dir(len(rows) - 1) / "model.zip"
    expected = _reread(coopt_model, searched, env_kwargs, 3)
    assert [rows[-1][n] for n in PHASE_NAMES] == pytest.approx(expected.tolist(), abs=1e-6)

    with initialize_config_module("cpgquad.conf", version_base="1.3"):
        gaits_cfg = compose(
            "gaits",
            overrides=["mode=policy", f"policy.path={coopt_model}", "policy.gait_steps=3",
                       "steps=2", "workers=0", "contact_cycles=1", "contact_warmup=0",
                       "sim=pybullet_fast",  # the physics of the run (experiment=smoke)
                       *(f"morphology.{f}={v}" for f, v in searched.to_dict().items())],
        )  # fmt: skip
    (tmp_path / "gaits").mkdir()
    row = make_gait_experiment(gaits_cfg).run(tmp_path / "gaits")[0]
    assert [row[n] for n in PHASE_NAMES] == pytest.approx(expected.tolist(), abs=1e-6)

    training = make_training(train_cfg)
    (tmp_path / "train").mkdir()
    training.run(tmp_path / "train")
    record = GaitRecord.load(tmp_path / "train" / "gait.json")
    trained = _reread(
        tmp_path / "train" / KEPT_MODEL, Morphology(), dict(training.gait_env_kwargs), 3
    )
    assert list(record.phases) == pytest.approx(trained.tolist(), abs=1e-6)
    with (tmp_path / "train" / "evaluation.csv").open() as handle:
        evaluation = next(csv.DictReader(handle))
    assert int(evaluation["seeds"]) == 5 and float(evaluation["distance_sd"]) >= 0
    with (tmp_path / "train" / "probes.csv").open() as handle:
        probes = list(csv.DictReader(handle))
    assert [int(p["rl_steps"]) for p in probes] == [4, 8]  # every probe_every, and the end
    kept = max(probes, key=lambda p: float(p["validation_distance"]))
    assert evaluation == {**probes[-1], **{k: kept[k] for k in kept if "kept" not in k}}


# ---------------------------------------------------------------------- the kept gait
def test_validation_seeds_are_neither_training_nor_evaluation_seeds() -> None:
    protocol = validation_protocol(3, training_seeds=(0,))
    assert protocol.seeds == (20_000, 20_001, 20_002)
    assert not set(protocol.seeds) & set(evaluation_seeds())
    with pytest.raises(ConfigError, match=r"seeds \[20001\] were used in training"):
        validation_protocol(3, training_seeds=(20_001,))


def test_a_probe_that_does_not_score_each_gait_needs_validation_seeds() -> None:
    scorer = GaitScorer.on_body({"morphology": Morphology()}, EvaluationProtocol())
    with pytest.raises(ConfigError, match="does not score each gait needs validation seeds"):
        LearnedGaitProbe(scorer, 10, score_each=False)
    with pytest.raises(ConfigError, match="probe every = -1 must be a whole number >= 0"):
        LearnedGaitProbe(scorer, -1)
    scorer.close()


def test_kept_gait_is_the_best_probe_by_the_validation_seeds() -> None:
    """Each probe's validation score is the mean of single-seed rollouts on 20000 and 20001
    added up by hand, and the kept probe is the best so far by it, whatever its evaluation."""
    th.set_num_threads(1)
    body, steps = Morphology(), 2
    agent = DualSACConfig(**TINY, pop_buffer_size=200)
    rows = learning_curve(
        agent, {"morphology": body}, 0, 12, 3, episode_steps=12, evaluation_steps=steps,
        validation=2,
    )  # fmt: skip
    assert [r["rl_steps"] for r in rows] == [3, 6, 9, 12]
    gaits = [tuple(r[n] for n in PHASE_NAMES) for r in rows]
    assert len(set(gaits)) > 1  # training moved the gait, so there is a choice to make
    with CandidateEvaluator(horizon=steps, discount=1.0) as evaluator:
        for row, gait in zip(rows, gaits, strict=True):
            singles = [
                evaluator.evaluate(ConstantPhases(np.array(gait)), [body], steps, seeds=[s])[0]
                for s in (20_000, 20_001)
            ]
            assert row["validation_distance"] == pytest.approx(
                np.mean([e.distance for e in singles]), rel=1e-9
            )
    for i, row in enumerate(rows):
        best = max(rows[: i + 1], key=lambda r: r["validation_distance"])
        assert (row["kept_rl_steps"], row["kept_distance"]) == (best["rl_steps"], best["distance"])

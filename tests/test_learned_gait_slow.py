"""Slow (deselected by default; ``python -m pytest -m slow tests/test_learned_gait_slow.py``):
the default DualSAC, trained on the nominal body for the chosen budget, delivers a gait at least
as far as the best classical gait, both scored under the evaluation protocol.

Set-up of the main job (``cpg=mg90s``, the default physics), episodes of 200 RL steps as the
learning curves; the budget is ``experiment=quick``'s ``training.steps_per_morphology`` for the
first hand-set body. The delivered gait is the one a run keeps: the learned gait probed every
200 RL steps, the best by 3 validation seeds (``LearnedGaitProbe``), scored on the evaluation
seeds. About 4 minutes of one core.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
import torch as th
import yaml
from hydra import compose, initialize_config_module
from omegaconf import OmegaConf

import cpgquad
from cpgquad.config import env_kwargs_from_config, register_all
from cpgquad.gaits import CLASSICAL_GAITS
from cpgquad.gaits.search import score_gait
from cpgquad.rollouts import CandidateEvaluator, EvaluationProtocol
from cpgquad.training import learning_curve

QUICK = Path(cpgquad.__file__).parent / "conf" / "experiment" / "quick.yaml"
PROBE_EVERY = 200  # RL steps between probes of the learned gait, as the learning curves


def test_default_pytest_run_deselects_slow_tests() -> None:
    result = subprocess.run(
        [sys.executable, "-m", "pytest", "--collect-only", "-q", __file__],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert result.returncode == 0, result.stdout + result.stderr
    assert "1 deselected" in result.stdout
    assert "test_learned_gait_beats_the_best_classical_gait" not in result.stdout


@pytest.mark.slow
def test_learned_gait_beats_the_best_classical_gait() -> None:
    register_all()
    with initialize_config_module("cpgquad.conf", version_base="1.3"):
        cfg = compose("train", overrides=["agent=dual_sac", "cpg=mg90s"])
    agent, env_kwargs = OmegaConf.to_object(cfg.agent), env_kwargs_from_config(cfg)[1]
    budget = yaml.safe_load(QUICK.read_text())["training"]["steps_per_morphology"]
    th.set_num_threads(1)
    protocol = EvaluationProtocol(training_seeds=(0,))
    rollout_kwargs = {k: v for k, v in env_kwargs.items() if k != "morphology"}
    with CandidateEvaluator(rollout_kwargs, 100, 1.0) as evaluator:
        classical = {
            name: score_gait(evaluator, env_kwargs["morphology"], phases, protocol, 100).mean()
            for name, phases in CLASSICAL_GAITS.items()
        }
    learned = learning_curve(
        agent, env_kwargs, 0, budget, PROBE_EVERY, episode_steps=200, validation=3
    )[-1]
    assert learned["rl_steps"] == budget
    assert learned["kept_distance"] >= max(classical.values()), (learned, classical)

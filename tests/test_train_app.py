"""The cpgquad-train Hydra app: composition, Table I defaults, run folder, bad overrides."""

from __future__ import annotations

import csv
import subprocess
import sys

import pytest
import torch as th
from hydra import compose, initialize_config_module
from stable_baselines3 import SAC

from cpgquad.agents import DualSAC
from cpgquad.config import register_all

register_all()

HORIZON = 10
TINY = [
    f"env.max_episode_steps={HORIZON}",
    f"total_timesteps={3 * HORIZON}",
    "agent.learning_starts=5",
    "agent.batch_size=8",
    "agent.net_arch=[16,16]",
    "agent.buffer_size=500",
]


def run_app(*overrides: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "cpgquad.apps.train", *overrides],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip


def test_defaults_are_table_one() -> None:
    with initialize_config_module("cpgquad.conf", version_base="1.3"):
        cfg = compose("train")
    agent = cfg.agent
    assert agent.name == "dual_sac" and cfg.env.kind == "cpg"
    assert (agent.gamma, agent.tau, agent.learning_rate, agent.batch_size) == (
        0.99,
        5e-3,
        3e-4,
        256,
    )
    assert (agent.buffer_size, agent.pop_buffer_size) == (1_000_000, 10_000_000)
    assert (agent.train_freq, agent.target_update_interval) == (1, 1)
    assert list(agent.net_arch) == [256, 256]
    with initialize_config_module("cpgquad.conf", version_base="1.3"):
        sac = compose("train", overrides=["agent=sac", "env=vanilla"]).agent
    assert sac.name == "sac" and list(sac.net_arch) == [256, 256] and "pop_buffer_size" not in sac


@pytest.mark.parametrize(
    ("agent", "env", "cls"), [("dual_sac", "cpg", DualSAC), ("sac", "vanilla", SAC)]
)
def test_run_folder_holds_model_episodes_and_tensorboard(tmp_path, agent, env, cls) -> None:
    extra = ["agent.pop_buffer_size=500"] if agent == "dual_sac" else []
    result = run_app(
        f"agent={agent}",
        f"env={env}",
        "morphology.hind_leg_length=1.2",
        f"hydra.run.dir={tmp_path}",
        *TINY,
        *extra,
    )
    assert result.returncode == 0, result.stderr
    device = "cuda" if th.cuda.is_available() else "cpu"  # agent.device=auto
    assert f"cpgquad-train: run folder {tmp_path}, device {device}" in result.stdout
    model = cls.load(tmp_path / "model.zip", device="cpu")
    assert model.num_timesteps == 3 * HORIZON
    with (tmp_path / "episodes.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    assert list(rows[0]) == [
        "episode",
        "total_timesteps",
        "return",
        "length",
        "distance",
        "wall_time_s",
        "agent",
        "env",
        "seed",
    ]
    assert [int(r["episode"]) for r in rows] == [1, 2, 3]
    assert [int(r["total_timesteps"]) for r in rows] == [10, 20, 30]
    assert all(
        int(r["length"]) == HORIZON and r["agent"] == agent and r["env"] == env for r in rows
    )
    assert not (tmp_path / "episodes.csv.part").exists()
    assert list((tmp_path / "tensorboard").glob("*/events.out.tfevents.*"))
    assert "hind_leg_length: 1.2" in (tmp_path / ".hydra" / "config.yaml").read_text()


@pytest.mark.parametrize(
    ("override", "expected"),
    [
        ("agent.batch_size=-1", "agent.batch_size = -1 must be > 0"),
        ("agent=td3", "Could not find 'agent/td3'"),
        ("agent.gamma=abc", "could not be converted"),
        ("morphology.body_width=1.5", "body_width = 1.5 is outside its bounds"),
        ("agent.device=gpu", "agent.device = 'gpu' is not allowed; choose auto, cpu, cuda"),
    ],
)
def test_bad_override_is_a_short_error_and_nonzero_exit(tmp_path, override, expected) -> None:
    result = run_app(f"hydra.run.dir={tmp_path}", *TINY, override)
    assert result.returncode != 0
    assert expected in result.stderr
    assert "Traceback" not in result.stderr
    assert not (tmp_path / "model.zip").exists()

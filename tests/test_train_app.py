"""The cpgquad-train Hydra app: composition, Table I defaults, run folder, bad overrides."""

from __future__ import annotations

import csv
import json
import os
import subprocess
import sys

import numpy as np
import pytest
import torch as th
from hydra import compose, initialize_config_module
from stable_baselines3 import SAC
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator
from wandb_offline import wandb_artifact_files, wandb_history, wandb_records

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
    "evaluation_steps=2",  # env=cpg scores the learned gait at the end: 5 rollouts of 2 steps
    "gait_steps=2",
]


def run_app(*overrides: str) -> subprocess.CompletedProcess:
    environment = {**os.environ, "WANDB_MODE": "offline", "WANDB_SILENT": "true"}
    return subprocess.run(
        [sys.executable, "-m", "cpgquad.apps.train", *overrides],
        capture_output=True, text=True, timeout=180, env=environment,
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
        "eval_freq=15",
        "eval_episodes=1",
        "save_freq=15",
    )
    assert result.returncode == 0, result.stderr
    device = "cuda" if th.cuda.is_available() else "cpu"  # agent.device=auto
    assert f"cpgquad-train: run folder {tmp_path}, device {device}" in result.stdout
    assert "Eval num_timesteps=15" in result.stdout  # progress rows by default (verbose=1)
    evaluations = np.load(tmp_path / "eval" / "evaluations.npz")
    assert evaluations["timesteps"].tolist() == [15, 30]
    assert evaluations["results"].shape == (2, 1)
    assert (tmp_path / "eval" / "best_model.zip").is_file()
    saved = sorted(p.name for p in (tmp_path / "checkpoints").iterdir())
    assert saved == [f"{agent}_15_steps.zip", f"{agent}_30_steps.zip"]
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
    mean_return = np.mean([float(r["return"]) for r in rows])  # the app's objective
    assert f"mean return of the last episodes {mean_return:.3f}" in result.stdout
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


def test_wandb_run_holds_each_sb3_point_once_with_the_model_and_gait(tmp_path) -> None:
    overrides = [*TINY, "agent.pop_buffer_size=500", "eval_freq=15", "eval_episodes=1"]
    result = run_app(f"hydra.run.dir={tmp_path}", "logger=wandb", *overrides)
    assert result.returncode == 0, result.stderr[-3000:]
    records = wandb_records(tmp_path)
    (run,) = [r.run for r in records if r.HasField("run")]
    assert run.display_name == ",".join(sorted([*overrides, "logger=wandb"]))  # override_dirname
    assert run.job_type == "train"
    config = {item.key: json.loads(item.value_json) for item in run.config.update}  # resolved
    assert config["total_timesteps"] == 3 * HORIZON and config["agent"]["name"] == "dual_sac"
    assert wandb_artifact_files(records) == [{"model.zip", "gait.json"}]
    history = wandb_history(records)
    (events,) = tmp_path.glob("tensorboard/*/events.out.tfevents.*")  # one writer for the run
    written = EventAccumulator(str(events)).Reload()
    tags = written.Tags()["scalars"]
    assert "eval/mean_reward" in tags and any(t.startswith("train/") for t in tags)
    for tag in tags:
        synced = [h[tag] for h in history if tag in h]
        assert synced == pytest.approx([e.value for e in written.Scalars(tag)]), tag

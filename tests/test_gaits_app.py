"""cpgquad-gaits: classical gaits in the simulated foot contacts, PSO gait search, video, errors."""

from __future__ import annotations

import csv
import logging
import os
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import imageio.v2 as imageio
import numpy as np
import pytest
from hydra import compose, initialize_config_module
from PIL import Image
from wandb_offline import wandb_artifact_files, wandb_history, wandb_records

from cpgquad.config import make_gait_experiment, register_all
from cpgquad.gaits import classical_gait
from cpgquad.gaits.contacts import cycle_lag, stance_timing, trace_gait

register_all()
FL, FR, HL, HR = range(4)
TOLERANCE = 0.1
"""Cycles (2.4 of the 24 mini-steps) a measured stance timing may be off the named one."""
FRONT_HEAVY = [1.0, 1.0, 1.2, 1.0, 0.8, 1.0]
"""Front legs 1.2, hind legs 0.8: on this body every leg has one stance and one swing per cycle
in all three gaits. (On the nominal body the hind legs of the trot touch down twice a cycle, so
they have no single stance timing; see REPRODUCTION.md, Fig. 8.)"""


def run_app(tmp_path: Path, *overrides: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "cpgquad.apps.gaits", f"hydra.run.dir={tmp_path}", *overrides],
        capture_output=True, text=True, timeout=120,
        env={**os.environ, "WANDB_MODE": "offline", "WANDB_SILENT": "true"},
    )  # fmt: skip


def read_rows(path: Path) -> list[dict]:
    with path.open() as handle:
        return list(csv.DictReader(handle))


@pytest.fixture(scope="module")
def env():
    environment = gym.make("cpgquad/QuadrupedCPG-v0", morphology=FRONT_HEAVY)
    yield environment
    environment.close()


def measured_timing(env, gait: str, seed: int) -> np.ndarray:
    trace = trace_gait(env, classical_gait(gait), cycles=20, warmup_cycles=10, seed=seed)
    assert not trace.fell
    stance = trace.contacts.mean(axis=0)
    assert np.all((stance > 0.2) & (stance < 0.8)), f"{gait}: stance fractions {stance}"
    timing = stance_timing(trace)
    assert not np.isnan(timing).any(), f"{gait}: a leg has no single stance per cycle"
    return timing


@pytest.mark.parametrize("seed", [0, 1])
def test_trot_moves_diagonal_pairs_together_half_a_cycle_apart(env, seed: int) -> None:
    timing = measured_timing(env, "trot", seed)
    assert abs(cycle_lag(timing, FL, HR)) < TOLERANCE
    assert abs(cycle_lag(timing, FR, HL)) < TOLERANCE
    assert abs(abs(cycle_lag(timing, FL, FR)) - 0.5) < TOLERANCE


@pytest.mark.parametrize("seed", [0, 1])
def test_pace_moves_same_side_pairs_together_half_a_cycle_apart(env, seed: int) -> None:
    timing = measured_timing(env, "pace", seed)
    assert abs(cycle_lag(timing, FL, HL)) < TOLERANCE
    assert abs(cycle_lag(timing, FR, HR)) < TOLERANCE
    assert abs(abs(cycle_lag(timing, FL, FR)) - 0.5) < TOLERANCE


@pytest.mark.parametrize("seed", [0, 1])
def test_walk_steps_in_lateral_sequence_a_quarter_cycle_apart(env, seed: int) -> None:
    timing = measured_timing(env, "walk", seed)
    for leader, follower in ((FL, HR), (HR, FR), (FR, HL), (HL, FL)):
        assert abs(cycle_lag(timing, leader, follower) - 0.25) < TOLERANCE


def run_in_process(run_dir: Path, *overrides: str) -> list[dict]:
    """The app's work without a new interpreter (the console script is tested below)."""
    run_dir.mkdir(parents=True)
    make_gait_experiment(compose_gaits(*overrides)).run(run_dir)
    return read_rows(run_dir / "gaits.csv")


def test_pso_gait_is_at_least_as_good_as_every_classical_gait(tmp_path: Path, caplog) -> None:
    """The swarm starts on walk, trot and pace and keeps its best, so on the same rollout
    (body, steps, seed) its gait is at least as far as the best of them; the gait it reports
    must also reproduce its distance when played back from gait.json."""
    small = ["steps=15", "workers=0", "morphology.hind_leg_length=1.1"]
    classical = run_in_process(tmp_path / "classical", "mode=classical", *small)
    assert sorted(r["gait"] for r in classical) == ["pace", "trot", "walk"]
    best_classical = max(float(r["distance"]) for r in classical)
    pso = "mode=pso", "pso.particles=6", "pso.iterations=3"
    with caplog.at_level(logging.INFO, logger="cpgquad.gaits"):
        (row,) = run_in_process(tmp_path / "pso", *pso, *small)
    lines = [r.getMessage() for r in caplog.records if r.name == "cpgquad.gaits"]
    assert [line.split(":")[0] for line in lines] == [f"generation {k}/3" for k in (1, 2, 3)]
    assert f"best so far {float(row['distance']):+.3f} m" in lines[-1]
    assert row["mode"] == "pso" and int(row["evaluations"]) == 18
    assert len(read_rows(tmp_path / "pso/pso_trials.csv")) == 18
    assert float(row["distance"]) >= best_classical
    gait_json = tmp_path / "pso/gait.json"
    (played,) = run_in_process(
        tmp_path / "replay", "mode=policy", f"policy.path={gait_json}", *small
    )
    assert float(played["distance"]) == pytest.approx(float(row["distance"]), abs=1e-9)


def test_record_writes_a_gif_with_one_frame_per_record_every_mini_steps(tmp_path: Path) -> None:
    (row,) = run_in_process(
        tmp_path / "run", "gait=trot", "steps=3", "workers=0", "record=true", "record_steps=4",
        "record_every=8", "contact_cycles=2",
    )  # fmt: skip
    frames = imageio.mimread(tmp_path / "run/trot.gif")
    assert len(frames) == 4 * 24 // 8
    frame_ms = 1000 * 8 * compose_gaits().sim.dt  # 8 mini-steps of dt per frame: real time
    with Image.open(tmp_path / "run/trot.gif") as gif:
        assert gif.info["loop"] == 0  # plays forever
        for k in range(gif.n_frames):
            gif.seek(k)
            assert abs(gif.info["duration"] - frame_ms) <= 5  # GIF delays are in 10 ms steps
    assert frames[0].shape[:2] == (240, 320) and np.ptp(np.asarray(frames[0])) > 0
    assert (row["mode"], row["gait"], int(row["steps"])) == ("classical", "trot", 3)
    contacts = read_rows(tmp_path / "run/contacts.csv")
    assert len(contacts) == 2 * 24 and {c["gait"] for c in contacts} == {"trot"}


def compose_gaits(*overrides: str):
    with initialize_config_module("cpgquad.conf", version_base="1.3"):
        return compose("gaits", overrides=list(overrides))


@pytest.mark.parametrize(
    ("overrides", "named"),
    [
        (["gait=gallop"], "gait"),
        (["morphology.hind_leg_length=2.0"], "hind_leg_length"),
        (["mode=policy"], "policy.path"),
        (["mode=policy", "policy.path=/nonexistent/model.zip"], "policy.path"),
        (["steps=0"], "steps"),
        (["env=vanilla"], "env"),
    ],
)
def test_bad_values_are_a_clear_error(tmp_path: Path, overrides: list[str], named: str) -> None:
    with pytest.raises(ValueError, match=named.replace(".", r"\.")):
        make_gait_experiment(compose_gaits(*overrides)).run(tmp_path)
    assert not list(tmp_path.iterdir())


def test_bad_mode_ends_the_program_with_status_2_and_no_results(tmp_path: Path) -> None:
    result = run_app(tmp_path, "mode=gallop")
    assert result.returncode == 2
    assert "cpgquad-gaits: error:" in result.stderr and "mode" in result.stderr
    assert "Traceback" not in result.stderr
    assert not (tmp_path / "gaits.csv").exists()


def test_a_run_with_rollout_workers_prints_no_pybullet_banner(tmp_path: Path) -> None:
    """PyBullet's C module prints its build time on import, once per process: here the app and
    its rollout worker would print it twice. cpgquad imports it without."""
    result = run_app(tmp_path, "gait=trot", "steps=3", "workers=2", "contact_cycles=1")
    assert result.returncode == 0, result.stderr[-3000:]
    assert (tmp_path / "gaits.csv").is_file()
    assert (result.stdout + result.stderr).count("pybullet build time") == 0


def test_wandb_run_uploads_the_results_and_the_recorded_gif(tmp_path: Path) -> None:
    result = run_app(
        tmp_path, "gait=trot", "steps=3", "workers=0", "record=true", "record_steps=2",
        "contact_cycles=1", "logger=wandb",
    )  # fmt: skip
    assert result.returncode == 0, result.stderr[-3000:]
    records = wandb_records(tmp_path)
    (run,) = [r.run for r in records if r.HasField("run")]
    assert run.job_type == "gaits"
    files = {"gait.json", "gaits.csv", "contacts.csv", "trot.gif"}
    assert files <= {p.name for p in tmp_path.iterdir()}
    assert wandb_artifact_files(records) == [files]
    (video,) = [
        {key.rsplit("/", 1)[1]: value for key, value in h.items() if key.startswith("video/trot/")}
        for h in wandb_history(records)
        if "video/trot/_type" in h
    ]  # the GIF in the run's media panel, byte for byte
    assert video["_type"] == "video-file" and video["path"].endswith(".gif")
    (run_files,) = tmp_path.glob("wandb/offline-run-*/files")
    assert (run_files / video["path"]).read_bytes() == (tmp_path / "trot.gif").read_bytes()

"""cpgquad-gaits: classical gaits in the simulated foot contacts, the evaluation protocol of
gaits.csv, PSO gait search, video, errors."""

from __future__ import annotations

import csv
import json
import logging
import os
import statistics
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
from cpgquad.errors import ConfigError
from cpgquad.folder_lock import folder_lock
from cpgquad.gaits import classical_gait
from cpgquad.gaits.classical import PHASE_NAMES
from cpgquad.gaits.contacts import cycle_lag, stance_timing, trace_gait
from cpgquad.gaits.search import ConstantPhases
from cpgquad.rollouts import CandidateEvaluator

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


def single_seed_rollouts(experiment, phases, steps: int, seeds) -> list:
    """One rollout of a constant gait per seed, each in its own evaluate call."""
    kwargs = {k: v for k, v in experiment.env_kwargs.items() if k != "morphology"}
    body = experiment.env_kwargs["morphology"]
    with CandidateEvaluator(kwargs, steps, 1.0, workers=0) as evaluator:
        return [
            evaluator.evaluate(ConstantPhases(phases), [body], steps, seeds=[s])[0] for s in seeds
        ]


def test_a_row_is_the_mean_and_sample_sd_over_the_evaluation_seeds(tmp_path: Path) -> None:
    """gaits.csv's distance, energy and return: the means of one rollout per evaluation seed
    (10000 on; evaluation_seeds of them), each computed on its own, with their sample sd;
    gait.json's metrics are the same means."""
    overrides = ["gait=trot", "steps=4", "workers=0", "evaluation_seeds=6", "contact_cycles=1"]
    (row,) = run_in_process(tmp_path / "run", *overrides)
    singles = single_seed_rollouts(
        make_gait_experiment(compose_gaits(*overrides)), classical_gait("trot"), 4,
        range(10_000, 10_006),
    )  # fmt: skip
    distances = [e.distance for e in singles]
    assert len(set(distances)) > 1  # the seed matters, or this test would prove nothing
    for name, values in (
        ("distance", distances),
        ("energy", [e.energy for e in singles]),
        ("return", [e.episode_return for e in singles]),
    ):
        assert float(row[name]) == pytest.approx(statistics.fmean(values), rel=1e-12), name
        assert float(row[f"{name}_sd"]) == pytest.approx(statistics.stdev(values), rel=1e-9), name
    assert (int(row["seeds"]), int(row["fell"]), int(row["steps"])) == (6, 0, 4)
    metrics = json.loads((tmp_path / "run/gait.json").read_text())["metrics"]
    assert metrics["distance"] == pytest.approx(statistics.fmean(distances), rel=1e-12)
    assert metrics["seeds"] == 6


def test_pso_search_is_elitist_on_its_own_rollouts_and_its_gait_is_scored_apart(
    tmp_path: Path, caplog
) -> None:
    """The swarm starts on walk, trot and pace and keeps its best, so in its own rollouts (body,
    steps, reset seed ``seed``) its best gait is at least as far as the best of them. gaits.csv
    scores that gait again under the evaluation protocol, and playing it back from gait.json
    reproduces that score."""
    small = ["steps=15", "workers=0", "morphology.hind_leg_length=1.1"]
    pso = "mode=pso", "pso.particles=6", "pso.iterations=3"
    with caplog.at_level(logging.INFO, logger="cpgquad.gaits"):
        (row,) = run_in_process(tmp_path / "pso", *pso, *small)
    lines = [r.getMessage() for r in caplog.records if r.name == "cpgquad.gaits"]
    assert [line.split(":")[0] for line in lines[:3]] == [f"generation {k}/3" for k in (1, 2, 3)]
    trials = read_rows(tmp_path / "pso/pso_trials.csv")
    assert row["mode"] == "pso" and int(row["evaluations"]) == len(trials) == 18
    best_trial = max(float(t["distance"]) for t in trials)
    assert f"best so far {best_trial:+.3f} m" in lines[2]
    experiment = make_gait_experiment(compose_gaits(*pso, *small))
    classical = [
        single_seed_rollouts(experiment, classical_gait(g), 15, [0])[0].distance
        for g in ("walk", "trot", "pace")
    ]
    assert best_trial >= max(classical)
    best = max(trials, key=lambda t: float(t["distance"]))
    assert [float(row[n]) for n in PHASE_NAMES] == [float(best[n]) for n in PHASE_NAMES]
    assert int(row["seeds"]) == 5 and int(row["seed"]) == 0
    assert f"{float(row['distance']):+.3f} +- {float(row['distance_sd']):.3f} m" in lines[-1]
    gait_json = tmp_path / "pso/gait.json"
    (played,) = run_in_process(
        tmp_path / "replay", "mode=policy", f"policy.path={gait_json}", *small
    )
    assert float(played["distance"]) == pytest.approx(float(row["distance"]), abs=1e-9)


def test_pso_validated_keeps_the_top_gait_best_on_the_validation_seeds(tmp_path: Path) -> None:
    """With pso.validation_seeds = 2, pso.validation_top = 5 and pso.validation_separation =
    1.5, the pso_validated row is the gait, among the 5 best of pso_trials.csv that are more
    than 1.5 rad apart on some leg, with the best mean distance over one rollout per seed 20000
    and 20001 computed by hand; it is scored on the evaluation seeds like the pso row, and its
    evaluations count the validation rollouts too."""
    small = ["steps=15", "workers=0", "morphology.hind_leg_length=1.1"]
    pso = "mode=pso", "pso.particles=6", "pso.iterations=2"
    validated = "pso.validation_seeds=2", "pso.validation_top=5", "pso.validation_separation=1.5"
    rows = run_in_process(tmp_path / "pso", *pso, *validated, *small)
    assert [r["gait"] for r in rows] == ["pso", "pso_validated"]
    ranked = sorted(read_rows(tmp_path / "pso/pso_trials.csv"), key=lambda t: -float(t["distance"]))
    ranked_phases = [np.array([float(t[n]) for n in PHASE_NAMES]) for t in ranked]
    apart: list[np.ndarray] = []  # best first, each more than 1.5 rad from those before
    for phases in ranked_phases:
        gaps = [np.abs((phases - other + np.pi) % (2 * np.pi) - np.pi).max() for other in apart]
        if all(gap > 1.5 for gap in gaps):
            apart.append(phases)
    top = [tuple(p.tolist()) for p in apart[:5]]
    assert top != [tuple(p.tolist()) for p in ranked_phases[:5]]  # the separation counts here
    experiment = make_gait_experiment(compose_gaits(*pso, *small))

    def mean_distance(phases, seeds) -> float:
        rollouts = single_seed_rollouts(experiment, phases, 15, seeds)
        return statistics.fmean(e.distance for e in rollouts)

    by_validation = [mean_distance(p, [20_000, 20_001]) for p in top]
    kept = top[int(np.argmax(by_validation))]
    assert kept != top[0]  # validation overrules the search's own ranking here
    row = rows[1]
    assert tuple(float(row[n]) for n in PHASE_NAMES) == kept
    assert float(row["distance"]) == pytest.approx(mean_distance(kept, range(10_000, 10_005)))
    assert int(row["evaluations"]) == 12 + 5 * 2 and int(rows[0]["evaluations"]) == 12


def test_a_stopped_pso_search_continues_in_its_folder_as_if_it_had_never_stopped(
    tmp_path: Path, caplog
) -> None:
    """A search stopped after 2 of 3 generations and run again in its folder ends with the
    files of an uninterrupted search; the generations on disk are replayed, not rolled out
    again (a value edited on disk is what the swarm is told); other inputs are refused, and so
    is a second search while one runs there."""
    small = ["steps=15", "workers=0", "pso.particles=5", "morphology.hind_leg_length=1.1"]

    def search(folder: str, *overrides: str) -> list[dict]:
        (tmp_path / folder).mkdir(exist_ok=True)
        experiment = make_gait_experiment(compose_gaits("mode=pso", *small, *overrides))
        experiment.run(tmp_path / folder)
        return read_rows(tmp_path / folder / "gaits.csv")

    (whole,) = search("whole", "pso.iterations=3")
    search("stopped", "pso.iterations=2")
    assert len(read_rows(tmp_path / "stopped/pso_trials.csv")) == 10
    with caplog.at_level(logging.INFO, logger="cpgquad.gaits"):
        (resumed,) = search("stopped", "pso.iterations=3")
    assert any("2 generations found" in r.getMessage() for r in caplog.records)
    for name in ("pso_trials.csv", "pso_search.json"):
        assert (tmp_path / "stopped" / name).read_text() == (tmp_path / "whole" / name).read_text()
    assert resumed == {**whole, "wall_time_s": resumed["wall_time_s"]}

    trials = tmp_path / "stopped/pso_trials.csv"
    rows = read_rows(trials)
    rows[12]["distance"] = "99.0"  # generation 2 (the last), particle 2
    with trials.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    (told,) = search("stopped", "pso.iterations=3")
    assert [float(told[n]) for n in PHASE_NAMES] == [float(rows[12][n]) for n in PHASE_NAMES]

    with pytest.raises(ConfigError, match=r"holds a PSO search with other env, steps than"):
        search("stopped", "pso.iterations=3", "steps=16", "morphology.body_width=0.9")

    before = trials.read_text()
    holder = rf"in use by another process \(pid {os.getpid()}\)"
    with (
        folder_lock(tmp_path / "stopped", "another search"),  # a second search running there
        pytest.raises(ConfigError, match=holder),
    ):
        search("stopped", "pso.iterations=4")
    assert trials.read_text() == before  # refused before its first generation


def test_a_pso_seed_among_the_evaluation_seeds_is_refused_in_one_line(tmp_path: Path) -> None:
    result = run_app(tmp_path, "mode=pso", "seed=10003", "workers=0")
    assert result.returncode == 2
    (line,) = result.stderr.strip().splitlines()
    assert line.startswith("cpgquad-gaits: error: seed = 10003")
    assert "evaluation seeds 10000..10004" in line
    assert not (tmp_path / "gaits.csv").exists()


def test_a_model_trained_with_an_evaluation_seed_is_refused(tmp_path: Path) -> None:
    from stable_baselines3 import SAC

    model = tmp_path / "model.zip"
    env = gym.make("cpgquad/QuadrupedCPG-v0")
    SAC("MlpPolicy", env, seed=10002, buffer_size=10, device="cpu").save(model)
    env.close()
    experiment = make_gait_experiment(
        compose_gaits("mode=policy", f"policy.path={model}", "steps=2", "workers=0")
    )
    with pytest.raises(ValueError, match="the model's training seed 10002 is one of") as err:
        experiment.run(tmp_path / "run")
    assert "\n" not in str(err.value)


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
        (["evaluation_seeds=4"], "evaluation_seeds = 4 must be a whole number >= 5"),
        (["mode=pso", "seed=10000"], "seed = 10000"),
        (["mode=pso", "pso.validation_top=0"], "pso.validation_top = 0"),
        (["mode=pso", "pso.validation_seeds=-1"], "pso.validation_seeds = -1"),
        (["mode=pso", "pso.validation_separation=4.0"], "pso.validation_separation = 4.0"),
        (["mode=pso", "seed=20001", "pso.validation_seeds=2"], "of the pso.validation_seeds"),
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

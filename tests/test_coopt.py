"""cpgquad-coopt end to end: run folder, kill -9 and resume, multiruns, W&B, bad input."""

import csv
import itertools
import json
import os
import shutil
import signal
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest
from hydra import compose, initialize_config_module
from wandb_offline import wandb_artifact_files, wandb_history, wandb_records

from cpgquad.config import make_coopt, register_all
from cpgquad.gaits import PHASE_NAMES, GaitRecord
from cpgquad.gaits.search import ConstantPhases
from cpgquad.morphology import MORPHOLOGY_FIELDS, XI_COLUMNS, Morphology
from cpgquad.rollouts import CandidateEvaluator, evaluation_seeds
from cpgquad.search import searchers

SMOKE = ["experiment=smoke", "iterations=4"]  # 2 hand-set + 4 searched bodies
DOCUMENTED_ITERATION_COLUMNS = [
    "iteration", "phase", "xi1", "xi2", "xi3", "xi4", "xi5", "xi6", "fitness",
    "episode_return", "distance", "energy", "mechanical_energy", "cost_of_transport",
    "training_return", "training_episodes",
    "phase_fl", "phase_fr", "phase_hl", "phase_hr", "gait_distance", "gait_distance_sd",
    "gait_validation_distance", "gait_rl_steps", "candidates", "best_candidate_fitness",
    "timesteps", "wall_time", "time_training", "time_gait_probes", "time_evaluation",
    "time_search_rollouts", "time_search_proposals", "time_checkpoint", "time_tracking",
    "time_iteration",
]  # fmt: skip
TIME_PARTS = [c for c in DOCUMENTED_ITERATION_COLUMNS if c.startswith("time_")][:-1]
DOCUMENTED_PROBE_COLUMNS = [
    "iteration", "rl_steps", "phase_fl", "phase_fr", "phase_hl", "phase_hr",
    "validation_distance", "validation_distance_sd", "kept_rl_steps",
]  # fmt: skip
DOCUMENTED_CANDIDATE_COLUMNS = [
    "iteration", "candidate", "optimizer", "xi1", "xi2", "xi3", "xi4", "xi5", "xi6",
    "fitness", "episode_return", "distance", "energy", "steps", "fell", "mechanical_energy",
    "cost_of_transport",
]  # fmt: skip


def coopt(*args, cwd, wait=True, env=None):
    script = shutil.which("cpgquad-coopt")
    assert script, "the console script cpgquad-coopt is not installed"
    command = [script, *args]
    environment = {**os.environ, "WANDB_MODE": "offline", "WANDB_SILENT": "true", **(env or {})}
    if not wait:
        return subprocess.Popen(
            command,
            cwd=cwd,
            env=environment,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            start_new_session=True,
        )
    return subprocess.run(
        command, cwd=cwd, env=environment, capture_output=True, text=True, timeout=600
    )


def table(path: Path) -> list[dict]:
    with path.open(newline="") as handle:
        return list(csv.DictReader(handle))


def without_wall_time(rows):
    """The rows without the columns that measure time (they differ from run to run)."""
    return [
        {k: v for k, v in row.items() if k != "wall_time" and not k.startswith("time_")}
        for row in rows
    ]


@pytest.fixture(scope="module")
def smoke_run(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("coopt") / "run"
    result = coopt(*SMOKE, f"hydra.run.dir={folder}", cwd=folder.parent)
    assert result.returncode == 0, result.stderr[-3000:]
    return folder


def test_smoke_run_writes_the_documented_files(smoke_run):
    iterations = table(smoke_run / "iterations.csv")
    candidates = table(smoke_run / "candidates.csv")
    assert list(iterations[0]) == DOCUMENTED_ITERATION_COLUMNS
    assert list(candidates[0]) == DOCUMENTED_CANDIDATE_COLUMNS
    assert [r["phase"] for r in iterations] == ["init"] * 2 + ["search"] * 4
    # search after the last hand-set body and after every searched one but the last
    assert [int(r["candidates"]) for r in iterations] == [0, 5, 5, 5, 5, 0]
    assert len(candidates) == 20 and {r["optimizer"] for r in candidates} == {"bo"}
    for previous, row in itertools.pairwise(iterations[1:]):
        # xi_new of iteration i is the best candidate its search found (Alg. 1, line 27)
        searched = [c for c in candidates if c["iteration"] == previous["iteration"]]
        best = max(searched, key=lambda c: float(c["fitness"]))
        assert [row[f"xi{k}"] for k in range(1, 7)] == [best[f"xi{k}"] for k in range(1, 7)]
    record = GaitRecord.load(smoke_run / "gait.json")
    best_row = max(iterations, key=lambda r: float(r["fitness"]))
    assert record.morphology.to_array().tolist() == [float(best_row[f"xi{k}"]) for k in range(1, 7)]
    assert len(record.joint_targets) == 24
    assert (smoke_run / ".hydra" / "config.yaml").is_file()
    pointer = json.loads((smoke_run / "checkpoints" / "latest.json").read_text())
    assert pointer == {"folder": "iteration-0005"}
    assert sorted(p.name for p in (smoke_run / "checkpoints").iterdir()) == [
        "iteration-0005", "latest.json", "replay"]  # fmt: skip
    # the replay log holds exactly the chunks the last manifest lists
    last = smoke_run / "checkpoints" / "iteration-0005"
    manifest = json.loads((last / "replay_buffers.json").read_text())
    listed = {
        (last / c["file"]).resolve()
        for state in manifest["buffers"].values()
        for c in state["chunks"]
    }
    assert set((smoke_run / "checkpoints" / "replay").rglob("*.npz")) == listed
    pop = manifest["buffers"]["pop"]
    # D_pop keeps every transition: one chunk per checkpoint, 24 new rows each, in order
    assert pop["added"] == 6 * 24 and [c["rows"] for c in pop["chunks"]] == [24] * 6
    assert [c["first"] for c in pop["chunks"]] == [24 * k for k in range(6)]
    # D_ind is emptied for every body: only the last body's rows are listed
    assert [c["rows"] for c in manifest["buffers"]["ind"]["chunks"]] == [24]


def test_each_body_keeps_its_best_probe_by_the_validation_seeds(smoke_run, tmp_path):
    """probes.csv holds pi_ind's gait every probe_every (12) RL steps of each body's 24; the
    body's gait is the first best probe by validation distance, and its gait_distance is the
    mean of 5 single-seed rollouts on the evaluation seeds, added up here by hand."""
    iterations = table(smoke_run / "iterations.csv")
    probes = table(smoke_run / "probes.csv")
    assert list(probes[0]) == DOCUMENTED_PROBE_COLUMNS
    assert [(p["iteration"], p["rl_steps"]) for p in probes] == [
        (str(i), str(k)) for i in range(6) for k in (12, 24)]  # fmt: skip
    for row in iterations:
        own = [p for p in probes if p["iteration"] == row["iteration"]]
        kept = max(own, key=lambda p: float(p["validation_distance"]))  # max: the first best
        assert [row[n] for n in PHASE_NAMES] == [kept[n] for n in PHASE_NAMES]
        assert row["gait_rl_steps"] == kept["rl_steps"] == own[-1]["kept_rl_steps"]
        assert row["gait_validation_distance"] == kept["validation_distance"]
    assert any(r["gait_rl_steps"] == "12" for r in iterations)  # a body kept an earlier probe
    row = iterations[-1]
    body = Morphology.from_array([float(row[c]) for c in XI_COLUMNS])
    gait = ConstantPhases(np.array([float(row[n]) for n in PHASE_NAMES]))
    register_all()
    with initialize_config_module(config_module="cpgquad.conf", version_base="1.3"):
        env_kwargs = make_coopt(compose("coopt", overrides=SMOKE), tmp_path).evaluator.env_kwargs
    singles = []
    with CandidateEvaluator(env_kwargs, horizon=4, discount=1.0) as evaluator:
        for seed in evaluation_seeds():
            singles.append(evaluator.evaluate(gait, [body], 4, seeds=[seed])[0].distance)
    assert float(row["gait_distance"]) == pytest.approx(np.mean(singles), rel=1e-6)
    assert float(row["gait_distance_sd"]) == pytest.approx(np.std(singles, ddof=1), rel=1e-6)
    record = GaitRecord.load(smoke_run / "gait.json")
    best = max(iterations, key=lambda r: float(r["fitness"]))
    assert record.metrics["gait_distance"] == pytest.approx(float(best["gait_distance"]))


def test_probing_the_gait_leaves_training_and_search_as_they_were(smoke_run, tmp_path):
    """Without validation seeds the body's gait is its final policy's, read once; the probes
    draw no randomness training uses, so fitness, returns and the search are the same."""
    folder = tmp_path / "final_gait_only"
    result = coopt(*SMOKE, "evaluation.validation_seeds=0", f"hydra.run.dir={folder}",
                   cwd=tmp_path)  # fmt: skip
    assert result.returncode == 0, result.stderr[-3000:]
    probed, final_only = table(smoke_run / "iterations.csv"), table(folder / "iterations.csv")
    same = ["fitness", "training_return", "timesteps", *(f"xi{k}" for k in range(1, 7))]
    assert [[r[c] for c in same] for r in final_only] == [[r[c] for c in same] for r in probed]
    assert table(folder / "candidates.csv") == table(smoke_run / "candidates.csv")
    probes = table(folder / "probes.csv")
    assert [p["rl_steps"] for p in probes] == ["24"] * 6 and not probes[0]["validation_distance"]
    assert [r["gait_rl_steps"] for r in final_only] == ["24"] * 6
    for row, probe in zip(final_only, probes, strict=True):
        assert [row[n] for n in PHASE_NAMES] == [probe[n] for n in PHASE_NAMES]


def test_the_cost_breakdown_adds_up_to_each_iterations_wall_time(smoke_run):
    rows = table(smoke_run / "iterations.csv")
    for row in rows:
        parts = [float(row[c]) for c in TIME_PARTS]
        total = float(row["time_iteration"])
        assert min(parts) >= 0 and abs(sum(parts) - total) <= 0.05 * total, row
        assert float(row["time_training"]) > 0 and float(row["time_checkpoint"]) > 0
        assert float(row["time_gait_probes"]) > 0
        assert (float(row["time_search_rollouts"]) > 0) == (int(row["candidates"]) > 0)
    assert float(rows[0]["time_tracking"]) == 0  # the first row has no earlier row to write
    assert all(float(r["time_tracking"]) > 0 for r in rows[1:])
    # the laps tile the run: their sum is the wall time of the whole run
    wall = [float(r["wall_time"]) for r in rows]
    assert sum(float(r["time_iteration"]) for r in rows) == pytest.approx(wall[-1], rel=0.05)


def _summary(run_dir: Path) -> list[str]:
    """The lines after "done:" in the run's log (Hydra's ``coopt.log``), without the prefix."""
    lines = [line.split(" - ", 1)[-1] for line in (run_dir / "coopt.log").read_text().splitlines()]
    return lines[next(i for i, line in enumerate(lines) if line.startswith("done: ")) :]


def _command(summary: list[str], label: str) -> list[str]:
    (line,) = [line for line in summary if line.strip().startswith(label)]
    return line.split(":", 1)[1].split()


def test_the_run_ends_with_the_best_body_and_next_commands_that_work(smoke_run):
    summary = _summary(smoke_run)
    rows = table(smoke_run / "iterations.csv")
    best = max(rows, key=lambda r: float(r["fitness"]))
    assert summary[0].startswith(f"done: {len(rows)} iterations in ")
    assert f"best body: iteration {best['iteration']}," in summary[1]
    assert f"fitness {float(best['fitness']):.2f}," in summary[1]
    assert summary[2].startswith(f"run folder: {smoke_run} ")
    gaits = _command(summary, "gait study")
    assert gaits[:3] == ["cpgquad-gaits", "mode=pso", "cpg=paper"]
    register_all()
    with initialize_config_module(config_module="cpgquad.conf", version_base="1.3"):
        body = compose(config_name="gaits", overrides=gaits[1:]).morphology
    xi = [body[name] for name in MORPHOLOGY_FIELDS]
    assert xi == pytest.approx([float(best[f"xi{k}"]) for k in range(1, 7)], abs=5e-4)
    export = _command(summary, "Arduino sketch")
    assert export[:2] == ["cpgquad-export", f"source={smoke_run}"]
    assert "(refused unless the run used cpg=mg90s)" in " ".join(export)  # smoke: the paper's CPG
    notebook = _command(summary, "analysis notebook")
    assert notebook[0] == "papermill" and notebook[-2:] == ["RUN_FOLDER", str(smoke_run)]
    assert _command(summary, "searched bodies") == [
        "optuna-dashboard", str(smoke_run / "optuna.journal")]  # fmt: skip


def test_main_job_uses_the_servo_cpg_and_its_gait_goes_to_the_export(tmp_path):
    register_all()
    with initialize_config_module(config_module="cpgquad.conf", version_base="1.3"):
        quick = compose(config_name="coopt", overrides=["experiment=quick"])
        mg90s = compose(config_name="coopt", overrides=["cpg=mg90s"])
        default = compose(config_name="coopt")
    assert quick.cpg == mg90s.cpg and quick.cpg.f == 4.0
    assert default.cpg.f == 10.0  # the library's default stays the paper's
    folder = tmp_path / "run"
    run = coopt(*SMOKE, "iterations=1", "cpg=mg90s", f"hydra.run.dir={folder}", cwd=tmp_path)
    assert run.returncode == 0, run.stderr[-3000:]
    export = _command(_summary(folder), "Arduino sketch")
    assert export == ["cpgquad-export", f"source={folder}", "out=arduino"]
    script = shutil.which("cpgquad-export")
    sketch = subprocess.run(
        [script, *export[1:]], cwd=tmp_path, capture_output=True, text=True, timeout=300
    )
    assert sketch.returncode == 0, sketch.stderr[-2000:]
    (ino,) = (tmp_path / "arduino").glob("*/*.ino")
    assert sketch.stdout.strip().endswith(str(ino.name))


def test_kill_9_then_resume_ends_like_an_uninterrupted_run(smoke_run, tmp_path):
    folder = tmp_path / "killed"
    process = coopt(*SMOKE, f"hydra.run.dir={folder}", cwd=tmp_path, wait=False)
    pointer = folder / "checkpoints" / "latest.json"
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and process.poll() is None:
        if pointer.exists() and "iteration-0001" in pointer.read_text():
            break
        time.sleep(0.01)
    os.killpg(process.pid, signal.SIGKILL)
    process.wait()
    assert len(table(folder / "iterations.csv")) < 6, "the run ended before it was killed"
    result = coopt(f"resume={folder}", cwd=tmp_path)
    assert result.returncode == 0, result.stderr[-3000:]
    assert "resuming" in result.stdout + result.stderr
    assert without_wall_time(table(folder / "iterations.csv")) == without_wall_time(
        table(smoke_run / "iterations.csv"))  # fmt: skip
    assert table(folder / "candidates.csv") == table(smoke_run / "candidates.csv")
    assert table(folder / "probes.csv") == table(smoke_run / "probes.csv")
    assert (folder / "gait.json").read_text() == (smoke_run / "gait.json").read_text()


def test_joblib_multirun_with_wandb_gives_one_wandb_run_per_job(tmp_path):
    result = coopt(
        "-m",
        "experiment=smoke",
        "seed=0,1",
        "evaluation.workers=1",  # evaluation processes started from inside joblib's workers
        "logger=wandb",
        "hydra/launcher=joblib",
        f"hydra.sweep.dir={tmp_path}/sweep",
        cwd=tmp_path,
    )
    assert result.returncode == 0, result.stderr[-3000:]
    runs = []
    for job in ("0", "1"):
        job_dir = tmp_path / "sweep" / job
        assert len(table(job_dir / "iterations.csv")) == 4
        offline = list((job_dir / "wandb").glob("offline-run-*"))
        assert len(offline) == 1, offline
        runs.append(offline[0].name.rsplit("-", 1)[-1])
    assert runs[0] != runs[1]


def test_submitit_local_multirun_completes(tmp_path):
    result = coopt(
        "-m",
        "experiment=smoke",
        "iterations=1",
        "seed=3",
        "hydra/launcher=submitit_local",
        f"hydra.sweep.dir={tmp_path}/sweep",
        cwd=tmp_path,
    )
    assert result.returncode == 0, result.stderr[-3000:]
    assert len(table(tmp_path / "sweep" / "0" / "iterations.csv")) == 3


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (
            ["optimizer=annealing"],
            "Could not find 'optimizer/annealing'; choose one of: bo, coadapt, pso, uniform",
        ),
        (["resume=/definitely/not/a/run"], "is not a cpgquad-coopt run folder"),
        (["iterations=-2"], "iterations = -2 must be a whole number >= 1"),
        (
            ["iterations=abc"],
            "iterations = 'abc' is not allowed: Value 'abc' of type 'str' could not be "
            "converted to Integer",
        ),
        (["evaluation.workers=two"], "evaluation.workers = 'two' is not allowed"),
        (["evaluation.nokey=1"], "evaluation.nokey is not a config key; allowed here: horizon,"),
        (["seed=["], "seed=[: no viable alternative at input '['"),
    ],
)
def test_bad_overrides_end_with_a_clear_error(tmp_path, args, fragment):
    result = coopt("experiment=smoke", *args, cwd=tmp_path)
    assert result.returncode == 2
    (line,) = result.stderr.strip().splitlines()  # the promised one line, no traceback
    assert line.startswith("cpgquad-coopt: error: ")
    assert fragment in line


@pytest.mark.parametrize(
    ("overrides", "fragment"),
    [
        (
            ["experiment=smoke", "morphology.bounds.hind_leg_length=[1.2,0.8]"],
            "hind_leg_length bounds are inverted",
        ),
        (
            ["experiment=smoke", "training.steps_per_morphology=0"],
            "training.steps_per_morphology = 0 must be",
        ),
        (
            ["experiment=smoke", "evaluation.horizon=-5"],
            "evaluation.horizon = -5 must be a whole number >= 1",
        ),
        (
            ["experiment=smoke", "optimizer.bo_steps=-1"],
            "optimizer.bo_steps = -1 must be a whole number >= 0",
        ),
        (
            ["experiment=smoke", "initial_morphologies=[[1,1,1,1,1,1.5]]"],
            "hind_leg_radius = 1.5 is outside",
        ),
        (
            ["experiment=smoke", "evaluation.probe_every=-1"],
            "evaluation.probe_every = -1 must be a whole number >= 0",
        ),
        (
            ["experiment=smoke", "evaluation.validation_seeds=-2"],
            "evaluation.validation_seeds = -2 must be a whole number >= 0",
        ),
        (
            ["experiment=smoke", "seed=20001"],
            "seeds [20001] were used in training",
        ),
        (
            ["experiment=smoke", "torch_threads=0"],
            "torch_threads = 0 must be a whole number >= 1 or null",
        ),
        (["experiment=smoke", "agent.device=gpu"], "agent.device = 'gpu' is not allowed"),
        (["agent=sac"], "co-optimisation needs agent=dual_sac"),
        (["experiment=smoke", "env=vanilla"], "the morphology search needs env=cpg"),
    ],
)
def test_bad_values_are_refused_before_work_starts(tmp_path, overrides, fragment):
    register_all()
    with initialize_config_module(config_module="cpgquad.conf", version_base="1.3"):
        cfg = compose(config_name="coopt", overrides=overrides)
    with pytest.raises(ValueError) as err:
        make_coopt(cfg, tmp_path)
    assert fragment in str(err.value)
    assert not any(tmp_path.iterdir())


def test_tensorboard_logger_writes_iteration_and_training_metrics(tmp_path):
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    folder = tmp_path / "run"
    result = coopt(
        "experiment=smoke",
        "iterations=1",
        "logger=tensorboard",
        f"hydra.run.dir={folder}",
        cwd=tmp_path,
    )
    assert result.returncode == 0, result.stderr[-3000:]
    coopt_events = EventAccumulator(str(folder / "tensorboard" / "coopt")).Reload()
    fitness = coopt_events.Scalars("coopt/fitness")
    rows = table(folder / "iterations.csv")
    assert [e.step for e in fitness] == [0, 1, 2]
    assert [e.value for e in fitness] == pytest.approx([float(r["fitness"]) for r in rows])
    for column in DOCUMENTED_ITERATION_COLUMNS:
        if column.startswith("time_"):
            logged = [e.value for e in coopt_events.Scalars(f"coopt/{column}")]
            assert logged == pytest.approx([float(r[column]) for r in rows], rel=1e-6)
    (training_dir,) = [p for p in (folder / "tensorboard").iterdir() if p.name != "coopt"]
    training_tags = EventAccumulator(str(training_dir)).Reload().Tags()["scalars"]
    assert any(t.startswith("train/pop/") for t in training_tags)
    assert any(t.startswith("train/ind/") for t in training_tags)


def test_wandb_run_holds_each_sb3_point_once_and_coopt_against_its_iteration(tmp_path):
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    folder = tmp_path / "run"
    overrides = ["experiment=smoke", "iterations=1", "logger=wandb", "training.episode_steps=6"]
    result = coopt(*overrides, f"hydra.run.dir={folder}", cwd=tmp_path)
    assert result.returncode == 0, result.stderr[-3000:]
    records = wandb_records(folder)
    history = wandb_history(records)
    # coopt/*: one row per body (3), plotted against coopt/iteration
    coopt_rows = [h for h in history if "coopt/fitness" in h]
    assert [h["coopt/iteration"] for h in coopt_rows] == [0, 1, 2]
    rows = table(folder / "iterations.csv")
    assert [h["coopt/fitness"] for h in coopt_rows] == pytest.approx(
        [float(r["fitness"]) for r in rows]
    )
    metrics = {
        r.metric.glob_name or r.metric.name: r.metric.step_metric
        for r in records
        if r.HasField("metric")
    }
    assert metrics.get("coopt/*") == "coopt/iteration"
    # SB3's points: as many as the one TensorBoard writer of the run wrote, not one copy per body
    (events,) = (folder / "tensorboard").glob("dual_sac/events.out.tfevents.*")
    written = EventAccumulator(str(events)).Reload()
    tags = [t for t in written.Tags()["scalars"] if t.startswith("train/pop/")]
    assert tags
    for tag in tags:
        points = [e.value for e in written.Scalars(tag)]
        assert len(points) >= 2  # one dump per body at least for two bodies
        synced = [h[tag] for h in history if tag in h]
        assert synced == pytest.approx(points), tag
    (run,) = [r.run for r in records if r.HasField("run")]
    assert run.display_name == ",".join(sorted(overrides))  # Hydra's override_dirname
    assert wandb_artifact_files(records) == [{"gait.json", "model.zip"}]


@pytest.mark.parametrize("experiment", ["smoke", "quick", "paper"])
@pytest.mark.parametrize("optimizer", sorted(searchers()))
def test_every_experiment_composes_with_every_optimizer(tmp_path, experiment, optimizer):
    register_all()
    with initialize_config_module(config_module="cpgquad.conf", version_base="1.3"):
        cfg = compose(
            config_name="coopt", overrides=[f"experiment={experiment}", f"optimizer={optimizer}"]
        )
    run = make_coopt(cfg, tmp_path)
    assert run.searcher.name == optimizer

"""Trustworthy run folders (issue 17): safe model loading, the URDF cache, one run per folder,
resume after corruption or kill, bounded resources, one-line errors for bad input."""

from __future__ import annotations

import base64
import csv
import json
import os
import pickle
import shutil
import signal
import stat
import subprocess
import time
import zipfile
from collections.abc import Callable
from pathlib import Path

import gymnasium as gym
import numpy as np
import optuna
import psutil
import pybullet as pb
import pytest
import torch as th
import xmltodict
from hydra import compose, initialize_config_module
from optuna.storages import JournalStorage
from optuna.storages.journal import JournalFileBackend
from stable_baselines3 import SAC

import cpgquad.urdf as urdf_module
from cpgquad import CPG_ENV_ID, Morphology, RobotSpec
from cpgquad.agents import (
    DualSAC,
    DualSACConfig,
    ModelFileError,
    MorphologyPolicy,
    SACConfig,
    safe_load,
)
from cpgquad.apps.coopt import in_place
from cpgquad.config import make_coopt, register_all
from cpgquad.config.factories import hydra_files, restore_hydra_files
from cpgquad.coopt import (
    RESUME_OVERRIDES,
    CoOptimization,
    NullTracker,
    RunFolder,
    is_slurm_requeue,
)
from cpgquad.coopt.job import resume_changes
from cpgquad.coopt.loop import Stopped
from cpgquad.envs import QuadrupedEnv, SimParams
from cpgquad.envs.quadruped import RESET_WORLD_EVERY
from cpgquad.errors import ConfigError
from cpgquad.rollouts import CandidateEvaluator
from cpgquad.rollouts.evaluator import available_cores
from cpgquad.urdf import urdf_file_name, write_urdf

register_all()

SMALL = {
    "policy_kwargs": {"net_arch": [8, 8]},
    "batch_size": 4,
    "buffer_size": 50,
    "learning_starts": 2,
    "device": "cpu",
}


class Payload:
    """Unpickling this creates ``marker``: the proof that a zip's code ran."""

    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self):
        return (Path.touch, (self.marker,))


def make_env() -> gym.Env:
    return gym.make(CPG_ENV_ID, max_episode_steps=5)


@pytest.fixture(scope="module")
def model_zip(tmp_path_factory) -> Path:
    th.set_num_threads(1)
    path = tmp_path_factory.mktemp("model") / "model.zip"
    model = DualSAC(MorphologyPolicy, make_env(), pop_buffer_size=50, seed=0, **SMALL)
    model.learn(6)
    model.save(path)
    return path


def rewrite_data(source: Path, target: Path, change) -> Path:
    """A copy of the zip ``source`` whose ``data`` JSON went through ``change``."""
    with zipfile.ZipFile(source) as archive, zipfile.ZipFile(target, "w") as out:
        for name in archive.namelist():
            content = archive.read(name)
            if name == "data":
                data = json.loads(content)
                change(data)
                content = json.dumps(data).encode()
            out.writestr(name, content)
    return target


def planted(entry: dict, marker: Path) -> dict:
    return {**entry, ":serialized:": base64.b64encode(pickle.dumps(Payload(marker))).decode()}


# ---------------------------------------------------------------------- safe loading
@pytest.mark.parametrize("key", ["observation_space", "policy_class", "lr_schedule", "train_freq"])
def test_a_payload_in_a_pickled_entry_never_runs(model_zip, tmp_path, key):
    marker = tmp_path / "payload-ran"
    zip_path = rewrite_data(
        model_zip, tmp_path / "planted.zip", lambda d: d.update({key: planted(d[key], marker)})
    )
    model = DualSAC.load(zip_path, env=make_env(), device="cpu")
    assert not marker.exists()
    reference = DualSAC.load(model_zip, env=make_env(), device="cpu")
    obs = np.zeros((2, 46), dtype=np.float32)
    np.testing.assert_array_equal(
        model.predict(obs, deterministic=True)[0], reference.predict(obs, deterministic=True)[0]
    )


def test_a_pickled_entry_nothing_can_rebuild_needs_the_trust_flag(model_zip, tmp_path):
    marker = tmp_path / "payload-ran"
    zip_path = rewrite_data(
        model_zip,
        tmp_path / "planted.zip",
        lambda d: d.update({"extra": planted({":type:": "x"}, marker)}),
    )
    with pytest.raises(ModelFileError, match=r"\['extra'\].*trust=True"):
        DualSAC.load(zip_path, env=make_env(), device="cpu")
    assert not marker.exists()
    DualSAC.load(zip_path, env=make_env(), device="cpu", trust=True)
    assert marker.exists()  # the flag is what lets the code in the file run


def test_spaces_are_rebuilt_from_their_plain_copy_without_an_env(model_zip):
    model = DualSAC.load(model_zip, device="cpu")
    assert model.observation_space == make_env().observation_space
    assert model.action_space == make_env().action_space


@pytest.mark.parametrize(
    ("make", "fragment"),
    [
        (lambda p: p / "missing.zip", "missing.zip' does not exist"),
        (lambda p: zipfile.ZipFile(p / "empty.zip", "w").close() or p / "empty.zip", "no 'data'"),
        (lambda p: (p / "cut.zip").write_bytes(b"PK\x03\x04cut") and p / "cut.zip", "readable"),
    ],
)
def test_broken_model_files_are_one_line_errors(tmp_path, make, fragment):
    path = make(tmp_path)
    with pytest.raises(ModelFileError, match=fragment) as info:
        DualSAC.load(path, device="cpu")
    assert "\n" not in str(info.value) and ".zip.zip" not in str(info.value)


def test_a_truncated_model_zip_is_a_one_line_error(model_zip, tmp_path):
    cut = tmp_path / "cut.zip"
    cut.write_bytes(model_zip.read_bytes()[: model_zip.stat().st_size // 2])
    with pytest.raises(ModelFileError, match=r"cut\.zip"):
        DualSAC.load(cut, device="cpu")


def test_a_plain_sac_zip_is_not_a_dual_sac(tmp_path):
    path = tmp_path / "sac.zip"
    SAC(MorphologyPolicy, make_env(), **SMALL).save(path)
    with pytest.raises(ModelFileError, match=r"lacks \['pop_policy.pth'\]"):
        DualSAC.load(path, device="cpu")
    loaded = safe_load(SAC, path, device="cpu")
    assert loaded.observation_space.shape == (46,)


# ---------------------------------------------------------------------- the URDF cache
@pytest.fixture
def cache_home(tmp_path, monkeypatch) -> Path:
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    return tmp_path / "cache" / "cpgquad" / "urdf"


def test_the_urdf_cache_is_private_to_the_user(cache_home):
    path = write_urdf(Morphology.nominal())
    assert path.parent == cache_home
    assert stat.S_IMODE(cache_home.stat().st_mode) == 0o700


def test_a_cache_others_can_write_to_is_refused(cache_home):
    cache_home.mkdir(parents=True)
    cache_home.chmod(0o777)
    with pytest.raises(ConfigError, match=r"writable by others.*chmod 700"):
        write_urdf(Morphology.nominal())


def test_a_planted_urdf_in_the_cache_is_not_used(cache_home):
    path = write_urdf(Morphology.nominal())
    text = path.read_text()
    document = xmltodict.parse(text)
    body = next(link for link in document["robot"]["link"] if link["@name"] == "body")
    honest_mass = float(body["inertial"]["mass"]["@value"])
    body["inertial"]["mass"]["@value"] = "5.5"
    path.write_text(xmltodict.unparse(document))
    env = QuadrupedEnv()
    try:
        env.reset(seed=0)
        mass = pb.getDynamicsInfo(env.robot_id, -1, physicsClientId=env.client)[0]
    finally:
        env.close()
    spec = RobotSpec()  # eq 2: density x volume
    assert mass == pytest.approx(spec.body_density * spec.body_length * spec.body_width
                                 * spec.body_height)  # fmt: skip
    assert mass == pytest.approx(honest_mass) and path.read_text() == text


def test_the_cache_keeps_only_the_most_recently_used(cache_home, monkeypatch):
    monkeypatch.setattr(urdf_module, "CACHE_LIMIT", 3)
    bodies = [Morphology.from_array([1.0, 1.0, 1.0, 1.0, 1.0, 0.9 + 0.02 * k]) for k in range(5)]
    paths = []
    for k, body in enumerate(bodies):
        paths.append(write_urdf(body))
        os.utime(paths[-1], (k, k))  # a clear order of use, whatever the clock resolution
    write_urdf(bodies[0])  # reused: now the most recent
    stale = cache_home / ".quadruped-x.urdf.abc.tmp"
    stale.write_text("left by a killed process")
    os.utime(stale, (0, 0))
    write_urdf(Morphology.from_array([1.1] * 6))
    assert sorted(p.name for p in cache_home.iterdir()) == sorted(
        [paths[0].name, paths[4].name, urdf_file_name(Morphology.from_array([1.1] * 6))]
    )


def test_write_urdf_refuses_a_list_and_a_file_as_folder(tmp_path):
    with pytest.raises(ConfigError, match="must be a Morphology"):
        write_urdf([1.0] * 6)  # type: ignore[arg-type]
    (tmp_path / "file").write_text("")
    with pytest.raises(ConfigError, match="is a file"):
        write_urdf(Morphology.nominal(), directory=tmp_path / "file")


def test_1000_morphology_changes_keep_memory_flat(cache_home):
    env = QuadrupedEnv(sim=SimParams(settle_steps=0))
    bodies = [Morphology.nominal(), Morphology.from_array([1.1, 0.9, 1.2, 1.0, 0.8, 1.15])]
    try:
        for k in range(2 * RESET_WORLD_EVERY):  # warm up allocator pools
            env.reset(options={"morphology": bodies[k % 2]})
        before = psutil.Process().memory_info().rss
        for k in range(1000):
            env.reset(options={"morphology": bodies[k % 2]})
        growth = psutil.Process().memory_info().rss - before
    finally:
        env.close()
    assert growth <= 5 * 2**20, f"RSS grew {growth / 2**20:.1f} MB over 1000 changes"


# ---------------------------------------------------------------------- one run per folder
def smoke_config(*overrides: str):
    with initialize_config_module(config_module="cpgquad.conf", version_base="1.3"):
        return compose(config_name="coopt", overrides=["experiment=smoke", *overrides])


def smoke_run(folder: Path, *overrides: str, resume: bool = False, log=None) -> CoOptimization:
    return make_coopt(
        smoke_config("iterations=1", *overrides),
        folder,
        log=log or (lambda _: None),
        tracker=NullTracker(),
        resume=resume,
    )


@pytest.fixture(scope="module")
def finished_run(tmp_path_factory) -> Path:
    """A finished smoke co-optimisation (2 hand-set bodies + 1 searched), read-only."""
    folder = tmp_path_factory.mktemp("finished") / "run"
    smoke_run(folder).run()
    return folder


@pytest.fixture
def run_copy(finished_run, tmp_path) -> Path:
    folder = tmp_path / "run"
    shutil.copytree(finished_run, folder)
    return folder


def test_job_json_records_the_configuration(finished_run):
    job = json.loads((finished_run / "job.json").read_text())
    assert job["config"]["seed"] == 0 and job["config"]["iterations"] == 1
    assert job["config"]["optimizer"]["name"] == "bo"
    assert job["resumes"] == []


def test_a_run_with_the_old_checkpoint_names_resumes_and_renames_as_it_goes(run_copy):
    """Runs from before the iteration-NNNN naming hold iter-NNNN checkpoints (same 0-based
    numbers): a resume reads them, and its next checkpoint is the only one left, named anew."""
    checkpoints = run_copy / "checkpoints"
    (new,) = checkpoints.glob("iteration-*")
    assert new.name == "iteration-0002"  # 2 hand-set bodies + 1 searched one: iterations 0-2
    new.rename(checkpoints / "iter-0002")
    (checkpoints / "latest.json").write_text(json.dumps({"folder": "iter-0002"}))
    smoke_run(run_copy, "iterations=2", resume=True).run()
    rows = list(csv.DictReader((run_copy / "iterations.csv").open()))
    assert [int(r["iteration"]) for r in rows] == [0, 1, 2, 3]
    assert sorted(p.name for p in checkpoints.iterdir()) == [
        "iteration-0003", "latest.json", "replay"]  # fmt: skip


def test_a_fresh_run_refuses_a_folder_holding_a_run(run_copy):
    before = (run_copy / "job.json").read_text()
    with pytest.raises(ConfigError, match=rf"already holds a run.*resume={run_copy}"):
        smoke_run(run_copy, "seed=1").run()
    assert (run_copy / "job.json").read_text() == before


def test_a_second_concurrent_run_or_resume_is_refused(run_copy):
    holder = rf"in use by another process \(pid {os.getpid()}\)"
    with RunFolder(run_copy).lock():
        for resume in (True, False):
            run = smoke_run(run_copy, resume=resume)
            started = time.monotonic()
            with pytest.raises(ConfigError, match=holder):
                run.run()
            assert time.monotonic() - started < 1.0
    with RunFolder(run_copy).lock():  # released by the one who held it
        pass


@pytest.mark.parametrize(
    ("restarts", "job_id", "recorded", "expected"),
    [
        ("1", "42", "42", True),
        ("3", "42", "42", True),
        ("0", "42", "42", False),  # first start of the job
        (None, "42", "42", False),
        ("1", "43", "42", False),  # another job
        ("1", None, "42", False),  # not under SLURM
        ("1", "42", None, False),  # the run started outside SLURM
        ("x", "42", "42", False),
    ],
)
def test_is_slurm_requeue(tmp_path, monkeypatch, restarts, job_id, recorded, expected):
    for name, value in (("SLURM_RESTART_COUNT", restarts), ("SLURM_JOB_ID", job_id)):
        if value is None:
            monkeypatch.delenv(name, raising=False)
        else:
            monkeypatch.setenv(name, value)
    job = {"config": {}} if recorded is None else {"config": {}, "slurm_job_id": recorded}
    (tmp_path / "job.json").write_text(json.dumps(job))
    assert is_slurm_requeue(tmp_path) is expected
    assert is_slurm_requeue(tmp_path / "elsewhere") is False


def test_a_slurm_requeue_of_the_same_job_resumes(run_copy, monkeypatch):
    job = json.loads((run_copy / "job.json").read_text())
    (run_copy / "job.json").write_text(json.dumps({**job, "slurm_job_id": "42"}))
    monkeypatch.setenv("SLURM_JOB_ID", "42")
    monkeypatch.setenv("SLURM_RESTART_COUNT", "1")
    before = (run_copy / "iterations.csv").read_text()
    lines: list[str] = []
    smoke_run(run_copy, log=lines.append).run()
    assert lines[0].startswith("SLURM requeue of job 42: resuming")
    assert (run_copy / "iterations.csv").read_text() == before
    monkeypatch.setenv("SLURM_JOB_ID", "43")
    with pytest.raises(ConfigError, match="already holds a run"):
        smoke_run(run_copy).run()


@pytest.mark.parametrize(
    ("override", "fragment"),
    [
        ("seed=3", r"cannot change \['seed'\] \(seed: 0 -> 3\)"),
        ("agent.gamma=0.5", r"cannot change \['agent.gamma'\]"),
        ("evaluation.horizon=7", r"cannot change \['evaluation.horizon'\]"),
    ],
)
def test_resume_refuses_overrides_outside_the_allow_list(run_copy, override, fragment):
    with pytest.raises(ConfigError, match=fragment):
        smoke_run(run_copy, override, resume=True).run()


def test_resume_applies_and_records_allowed_overrides(run_copy):
    run = smoke_run(run_copy, "evaluation.workers=1", resume=True)
    run.run()
    assert run.evaluator.workers == 1
    job = json.loads((run_copy / "job.json").read_text())
    assert job["resumes"] == [{"changed": {"evaluation.workers": [0, 1]}}]
    assert job["config"]["evaluation"]["workers"] == 1
    assert set(RESUME_OVERRIDES) >= {"iterations", "evaluation.workers"}
    with pytest.raises(ConfigError, match="can only extend"):
        resume_changes("run", {"iterations": 3}, {"iterations": 2})


# ---------------------------------------------------------------------- bounded resources
def test_too_many_workers_is_an_error_within_a_second():
    started = time.monotonic()
    with pytest.raises(ConfigError, match=r"evaluation.workers = 10000 exceeds the \d+ cores"):
        CandidateEvaluator(workers=10000)
    assert time.monotonic() - started < 1.0
    CandidateEvaluator(workers=available_cores()).close()  # the cap itself is allowed


def test_never_more_workers_than_candidates():
    evaluator = CandidateEvaluator(horizon=1, workers=min(2, available_cores()))
    try:
        evaluator.evaluate(lambda obs: np.zeros((len(obs), 4)), [Morphology.nominal()])
        assert len(evaluator._processes) == 1
    finally:
        evaluator.close()


def test_buffer_capacities_are_checked_against_memory_at_full_size():
    per_transition = (46 * 2 + 4 + 3) * 4  # float32 obs, next obs, action, reward/done/timeout
    too_many = psutil.virtual_memory().total // per_transition
    config = DualSACConfig(pop_buffer_size=int(too_many))
    with pytest.raises(ConfigError, match=r"agent.pop_buffer_size = .* GiB when full \(396 bytes"):
        config.build(make_env())
    with pytest.raises(ConfigError, match=r"agent\.buffer_size"):
        SACConfig(buffer_size=int(too_many) + 1).build(make_env())


@pytest.mark.parametrize(
    "values",
    [[[1.0] * 6], "1.01.01.0", [1.0] * 5 + ["1.0"], [True] * 6, np.ones((1, 6)), 6, [1.0] * 7],
)
def test_morphology_from_array_takes_only_a_flat_sequence_of_6_reals(values):
    with pytest.raises(ConfigError, match="Morphology: expected") as info:
        Morphology.from_array(values)
    assert "\n" not in str(info.value)


# ---------------------------------------------------------------------- corruption -> outcome
def outputs(folder: Path) -> dict[str, str]:
    """What a run shows: its tables (without wall time) and gait.json."""
    shown = {name: (folder / name).read_text() for name in ("candidates.csv", "gait.json")}
    lines = (folder / "iterations.csv").read_text().splitlines()
    header = lines[0].split(",")
    timed = {k for k, c in enumerate(header) if c == "wall_time" or c.startswith("time_")}
    shown["iterations.csv"] = "\n".join(
        ",".join(v for k, v in enumerate(line.split(",")) if k not in timed) for line in lines
    )
    return shown


def checkpoint_of(folder: Path) -> Path:
    return (
        folder
        / "checkpoints"
        / json.loads((folder / "checkpoints/latest.json").read_text())["folder"]
    )


def cut_in_half(path: Path) -> None:
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])


def edit_first_fitness(path: Path) -> None:
    lines = path.read_text().splitlines(keepends=True)
    column = lines[0].split(",").index("fitness")
    cells = lines[1].split(",")
    cells[column] = "999.0"
    lines[1] = ",".join(cells)
    path.write_text("".join(lines))


def tear_last_line(path: Path) -> None:
    with path.open("a") as handle:
        handle.write('{"op_code": 5, "worker_id": "x", "trial_id": 3, "par')


def state_says(key: str, value) -> Callable[[Path], None]:
    def change(folder: Path) -> None:
        path = checkpoint_of(folder) / "state.json"
        path.write_text(json.dumps({**json.loads(path.read_text()), key: value}))

    return change


REPAIRED = [
    ("iterations.csv removed", lambda f: (f / "iterations.csv").unlink()),
    ("iterations.csv cut mid-line", lambda f: cut_in_half(f / "iterations.csv")),
    ("candidates.csv cut", lambda f: cut_in_half(f / "candidates.csv")),
    ("candidates.csv removed", lambda f: (f / "candidates.csv").unlink()),
    ("a fitness edited in iterations.csv", lambda f: edit_first_fitness(f / "iterations.csv")),
    ("a fitness edited in candidates.csv", lambda f: edit_first_fitness(f / "candidates.csv")),
    ("gait.json removed", lambda f: (f / "gait.json").unlink()),
    ("gait.json cut", lambda f: cut_in_half(f / "gait.json")),
    ("journal with a torn last line", lambda f: tear_last_line(f / "optuna.journal")),
    ("journal cut in half", lambda f: cut_in_half(f / "optuna.journal")),
    ("journal removed", lambda f: (f / "optuna.journal").unlink()),
    ("stale temporary files", lambda f: (f / ".gait.json.x1.tmp").write_text("partial")),
    ("a stale Optuna journal lock", lambda f: os.symlink("nowhere", f / "optuna.journal.lock")),
]
REFUSED = [
    ("completed_iterations = 99", state_says("completed_iterations", 99), r"state\.json"),
    ("completed_iterations = 2", state_says("completed_iterations", 2), r"state\.json"),
    ("model.zip cut", lambda f: cut_in_half(checkpoint_of(f) / "model.zip"), r"model\.zip"),
    (
        "a replay buffer chunk cut",
        lambda f: cut_in_half(next((checkpoint_of(f).parent / "replay").rglob("*.npz"))),
        r"replay chunk '.*/replay/(pop|ind)/.*\.npz' is unreadable",
    ),
    (
        "the checkpoint's table edited",
        lambda f: edit_first_fitness(checkpoint_of(f) / "iterations.csv"),
        r"iteration-0002/iterations\.csv",
    ),
    ("latest.json garbage", lambda f: (f / "checkpoints/latest.json").write_text("{"), "latest"),
    ("job.json garbage", lambda f: (f / "job.json").write_text("[1"), r"job\.json"),
]


@pytest.mark.parametrize(("case", "damage"), REPAIRED, ids=[c for c, _ in REPAIRED])
def test_damage_the_checkpoint_can_undo_is_repaired_exactly(finished_run, run_copy, case, damage):
    damage(run_copy)
    lines: list[str] = []
    smoke_run(run_copy, resume=True, log=lines.append).run()
    assert outputs(run_copy) == outputs(finished_run)
    journal = (run_copy / "optuna.journal").read_bytes()
    assert journal == (finished_run / "optuna.journal").read_bytes()
    assert not list(run_copy.glob(".*.tmp")) and not (run_copy / "optuna.journal.lock").exists()
    warnings = [line for line in lines if line.startswith("warning:")]
    assert all("\n" not in w for w in warnings)
    if "removed" in case or "cut" in case or "edited" in case or "torn" in case:
        assert warnings, "a repair is reported"


@pytest.mark.parametrize(("case", "damage", "names"), REFUSED, ids=[c for c, *_ in REFUSED])
def test_damage_the_checkpoint_cannot_undo_is_refused_naming_the_file(
    run_copy, case, damage, names
):
    damage(run_copy)
    with pytest.raises(ConfigError, match=names) as info:
        smoke_run(run_copy, resume=True).run()
    assert "\n" not in str(info.value)


# ---------------------------------------------------------------------- kills and signals
def app(*args: str, cwd: Path) -> subprocess.Popen:
    script = shutil.which("cpgquad-coopt")
    assert script, "the console script cpgquad-coopt is not installed"
    return subprocess.Popen(
        [script, "experiment=smoke", "iterations=1", *args],
        cwd=cwd,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )


def wait_for(path: Path, process: subprocess.Popen, text: str = "") -> None:
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and process.poll() is None:
        if path.exists() and text in path.read_text():
            return
        time.sleep(0.01)
    raise AssertionError(f"{path} never held {text!r} (exit {process.poll()})")


def test_kill_9_before_the_first_checkpoint_resumes_to_identical_results(finished_run, tmp_path):
    folder = tmp_path / "run"
    process = app(f"hydra.run.dir={folder}", cwd=tmp_path)
    wait_for(folder / "job.json", process)
    os.killpg(process.pid, signal.SIGKILL)
    process.wait()
    assert not (folder / "checkpoints" / "latest.json").exists(), "killed too late"
    lines: list[str] = []
    smoke_run(folder, resume=True, log=lines.append).run()
    assert any("no checkpoint yet: starting again at iteration 0" in line for line in lines)
    assert outputs(folder) == outputs(finished_run)


def test_sigterm_stops_after_the_current_write_with_one_line(finished_run, tmp_path):
    folder = tmp_path / "run"
    process = app(f"hydra.run.dir={folder}", cwd=tmp_path)
    wait_for(folder / "checkpoints" / "latest.json", process, "iteration-0000")
    os.killpg(process.pid, signal.SIGTERM)
    _, stderr = process.communicate(timeout=300)
    assert process.returncode == 130, stderr[-2000:]
    assert stderr.strip().splitlines()[-1].startswith("cpgquad-coopt: stopped by SIGTERM")
    assert "Traceback" not in stderr and f"resume={folder}" in stderr
    smoke_run(folder, resume=True).run()
    assert outputs(folder) == outputs(finished_run)


def trials(folder: Path) -> dict:
    storage = JournalStorage(JournalFileBackend(str(folder / "optuna.journal")))
    return {
        s.study_name: [
            (t.state, t.params, t.values)
            for t in optuna.load_study(study_name=s.study_name, storage=storage).trials
        ]
        for s in storage.get_all_studies()
    }


def test_a_kill_during_a_journal_append_resumes_to_identical_results(finished_run, tmp_path):
    folder = tmp_path / "run"
    run = smoke_run(folder)
    evaluate, calls = run.evaluator.evaluate, []

    def dies_in_the_search(policy, candidates, horizon=None, seeds=None):
        calls.append(len(candidates))
        if len(calls) == 6:  # iterations 0 and 1: body + gait each; then the search's second
            raise Stopped("killed")
        return evaluate(policy, candidates, horizon, seeds)

    run.evaluator.evaluate = dies_in_the_search
    with pytest.raises(Stopped):
        run.run()
    tear_last_line(folder / "optuna.journal")  # what kill -9 in mid-append leaves
    lines: list[str] = []
    smoke_run(folder, resume=True, log=lines.append).run()
    assert outputs(folder) == outputs(finished_run)
    assert trials(folder) == trials(finished_run)


# ---------------------------------------------------------------------- the app around a run
def test_resume_runs_in_the_run_folder_and_leaves_its_hydra_copy_alone(tmp_path):
    args = [f"resume={tmp_path}", "iterations=3"]
    assert in_place(args) == [
        *args,
        f"hydra.run.dir={tmp_path.resolve()}",
        "hydra.output_subdir=null",
    ]
    assert in_place(["resume=/no/such/folder"]) == ["resume=/no/such/folder"]
    assert in_place(["seed=1"]) == ["seed=1"]


def test_a_refused_fresh_start_puts_the_runs_hydra_files_back(tmp_path):
    hydra = tmp_path / ".hydra"
    hydra.mkdir()
    (hydra / "config.yaml").write_text("seed: 0\n")
    (hydra / "overrides.yaml").write_text("[]\n")
    record = {"config": {}, "hydra": hydra_files(tmp_path)}
    (tmp_path / "job.json").write_text(json.dumps(record))
    (hydra / "config.yaml").write_text("seed: 1\n")  # what Hydra writes for the refused start
    restore_hydra_files(tmp_path)
    assert (hydra / "config.yaml").read_text() == "seed: 0\n"

"""cpgquad-coopt on a real single-node SLURM cluster: a multirun through sbatch, a requeue.

The cluster is Debian's slurm-wlm and munge, started by ``.ci/slurm/start.sh`` for this test
session in a temporary folder and stopped by ``.ci/slurm/stop.sh`` at its end.
"""

import os
import re
import shutil
import signal
import subprocess
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest
from omegaconf import OmegaConf
from test_coopt import coopt, table, without_wall_time

SCRIPTS = Path(__file__).resolve().parents[1] / ".ci" / "slurm"
BINARIES = ("munged", "mungekey", "slurmctld", "slurmd", "sinfo", "squeue", "sbatch", "scontrol")
SMOKE = ["experiment=smoke", "iterations=4"]  # 2 hand-set + 4 searched bodies, workers=0
# smoke evaluates in the main process, so one core a job (evaluation.workers + 1)
SLURM = [
    "hydra/launcher=slurm",
    "hydra.launcher.cpus_per_task=1",
    "hydra.launcher.mem_gb=1",
    "hydra.launcher.timeout_min=10",
]


def slurm(*args: str) -> str:
    result = subprocess.run(args, capture_output=True, text=True, timeout=60, check=True)
    return result.stdout


def wait_for(condition: Callable[[], object], what: str, timeout: float = 300) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline, f"waited {timeout} s for {what}"
        time.sleep(0.1)


def job_record(job: str) -> dict[str, str]:
    """The controller's own record of ``job`` (``scontrol show job``)."""
    line = slurm("scontrol", "show", "job", "--oneliner", job)
    return dict(item.split("=", 1) for item in line.split() if "=" in item)


def finished_job(job: str) -> dict[str, str]:
    """:func:`job_record` once the job has left the queue (the launcher returns when the
    results are on disk, a moment before the jobs exit)."""
    active = ("PENDING", "RUNNING", "COMPLETING", "REQUEUED")
    wait_for(lambda: job_record(job)["JobState"] not in active, f"job {job} to end", 120)
    return job_record(job)


@pytest.fixture(scope="session")
def cluster(tmp_path_factory) -> Iterator[Path]:
    """A running cluster (SLURM_CONF set for this process and its children); its folder."""
    missing = [b for b in BINARIES if shutil.which(b) is None]
    if missing:
        pytest.fail(
            f"the SLURM tests need the Debian packages slurm-wlm and munge "
            f"({', '.join(missing)} not found)",
            pytrace=False,
        )
    folder = tmp_path_factory.mktemp("slurm")
    env = {**os.environ, "CPGQUAD_SLURM_DIR": str(folder)}
    started = subprocess.run(
        [SCRIPTS / "start.sh"], env=env, capture_output=True, text=True, timeout=120
    )
    assert started.returncode == 0, started.stderr
    pids = [int((folder / f"{d}.pid").read_text()) for d in ("slurmctld", "slurmd")]
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("SLURM_CONF", str(folder / "slurm.conf"))
        yield folder
        left = slurm("squeue", "--noheader")
    subprocess.run([SCRIPTS / "stop.sh"], env=env, timeout=120, check=True)
    assert not left, f"jobs left in the queue after the tests:\n{left}"
    for pid in pids:
        assert not Path(f"/proc/{pid}").exists(), f"daemon {pid} still runs after stop.sh"


@pytest.fixture(scope="module")
def local_sweep(tmp_path_factory) -> Path:
    """The jobs of the SLURM multirun, run locally (Hydra's basic launcher)."""
    folder = tmp_path_factory.mktemp("local")
    result = coopt("-m", *SMOKE, "seed=0,1", f"hydra.sweep.dir={folder}/sweep", cwd=folder)
    assert result.returncode == 0, result.stderr[-3000:]
    return folder / "sweep"


def assert_same_rows(run: Path, reference: Path) -> None:
    assert without_wall_time(table(run / "iterations.csv")) == without_wall_time(
        table(reference / "iterations.csv"))  # fmt: skip
    assert table(run / "candidates.csv") == table(reference / "candidates.csv")
    assert (run / "gait.json").read_text() == (reference / "gait.json").read_text()


def slurm_job(run: Path) -> str:
    """The SLURM id (array_task) Hydra recorded for this run folder."""
    return str(OmegaConf.load(run / ".hydra" / "hydra.yaml").hydra.job.id)


def test_multirun_through_slurm_matches_the_local_jobs(cluster, local_sweep, tmp_path):
    result = coopt(
        "-m", *SMOKE, "seed=0,1", *SLURM, f"hydra.sweep.dir={tmp_path}/sweep", cwd=tmp_path
    )
    assert result.returncode == 0, result.stderr[-3000:]
    node = slurm("hostname", "-s").strip()
    assert sorted(p.name for p in (tmp_path / "sweep").iterdir()) == [
        ".submitit", "0", "1", "multirun.yaml"]  # fmt: skip
    for job in ("0", "1"):
        run = tmp_path / "sweep" / job
        assert_same_rows(run, local_sweep / job)
        record = finished_job(slurm_job(run))  # the controller ran it, on this host, to the end
        assert (record["JobState"], record["BatchHost"], record["ExitCode"]) == (
            "COMPLETED", node, "0:0")  # fmt: skip


def test_requeued_job_resumes_in_its_run_folder_and_ends_like_an_uninterrupted_run(
    cluster, local_sweep, tmp_path
):
    # the default sweep folder, multirun/coopt/${now:...}: the requeued job must find it again
    process = coopt("-m", *SMOKE, "seed=0", *SLURM, cwd=tmp_path, wait=False)
    sweeps = tmp_path / "multirun" / "coopt"

    def first_checkpoint() -> bool:
        pointers = list(sweeps.glob("*/0/checkpoints/latest.json"))
        started = any("iteration-0000" in p.read_text() for p in pointers)
        return process.poll() is not None or started

    try:
        wait_for(first_checkpoint, "the first checkpoint")
        assert process.poll() is None, "the run ended before it was requeued"
        job = slurm("squeue", "--noheader", "--format=%A").strip()  # the only job: this run
        slurm("scontrol", "requeue", job)
        # SLURM holds a requeued job for two minutes (BeginTime); an admin's release skips that
        wait_for(lambda: job_record(job)["JobState"] == "PENDING", "the requeued job", 60)
        slurm("scontrol", "update", f"jobid={job}", "StartTime=now")
        assert process.wait(timeout=300) == 0
    finally:
        if process.poll() is None:  # the launcher waits for its job forever: stop it
            os.killpg(process.pid, signal.SIGKILL)
    record = finished_job(job)
    assert (record["JobState"], record["Restarts"]) == ("COMPLETED", "1")
    [sweep] = sweeps.iterdir()
    assert sorted(p.name for p in sweep.iterdir()) == [".submitit", "0", "multirun.yaml"]
    run = sweep / "0"
    resumed = re.search(r"resuming .*\((\d+)/6 done\)", (run / "coopt.log").read_text())
    assert resumed, "the requeued job did not resume from its checkpoint"
    assert 1 <= int(resumed[1]) < 6, "the run ended before it was requeued"
    assert_same_rows(run, local_sweep / "0")

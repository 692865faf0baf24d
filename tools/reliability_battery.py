"""Reliability battery: kills, corruptions, bad inputs and probes against the real package.

    python tools/reliability_battery.py --out tools/battery [--kills 4]

Each case is classified and written to ``<out>/battery.csv`` (case, kind, outcome, detail); the
counts per kind go to ``<out>/summary.md`` and stdout:

- kills (``kill -9`` of ``cpgquad-coopt`` at a file event, then ``resume``): identical to an
  uninterrupted run, or lost (different tables, or no resume);
- corruptions of a finished run folder, then ``resume``: clear error (a one-line
  ``ConfigError``), repaired (tables, ``gait.json`` and journal as before the damage), wrong
  (finished, but with other results), traceback (any other exception);
- bad inputs: clear error, traceback, or accepted (no error at all);
- probes (security and resources): pass or fail, with the measured value.

Everything runs on the smoke experiment (2 hand-set bodies + 1 searched), so the battery takes
minutes, most of them in the kills.
"""

from __future__ import annotations

import argparse
import base64
import csv
import json
import os
import pickle
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import traceback
import zipfile
from collections import Counter
from collections.abc import Callable
from pathlib import Path

import gymnasium as gym
import psutil
from hydra import compose, initialize_config_module

from cpgquad import CPG_ENV_ID, Morphology
from cpgquad.agents import DualSAC, DualSACConfig, SACConfig
from cpgquad.config import make_coopt, register_all
from cpgquad.coopt import CoOptSettings, NullTracker, RunFolder
from cpgquad.cpg import CPGParams
from cpgquad.envs import QuadrupedEnv, SimParams
from cpgquad.errors import ConfigError
from cpgquad.export import export_sketch
from cpgquad.gaits import GaitRecord
from cpgquad.rollouts import CandidateEvaluator
from cpgquad.urdf import write_urdf

SMOKE = ["experiment=smoke", "iterations=1"]
Row = dict[str, str]


def config(*overrides: str):
    with initialize_config_module(config_module="cpgquad.conf", version_base="1.3"):
        return compose(config_name="coopt", overrides=[*SMOKE, *overrides])


def run(folder: Path, *overrides: str, resume: bool = False) -> None:
    options = {"log": lambda _: None, "tracker": NullTracker()}
    try:
        coopt = make_coopt(config(*overrides), folder, resume=resume, **options)
    except TypeError:  # a version before one run per folder: it resumes what it finds
        coopt = make_coopt(config(*overrides), folder, **options)
    coopt.run()


def shown(folder: Path) -> dict[str, str]:
    """The results a run folder shows, without wall times."""
    result = {}
    for name in ("iterations.csv", "candidates.csv", "probes.csv", "gait.json"):
        path = folder / name
        text = path.read_text() if path.exists() else ""
        if name == "iterations.csv" and text:
            lines = text.splitlines()
            timed = {
                k
                for k, c in enumerate(lines[0].split(","))
                if c == "wall_time" or c.startswith("time_")
            }
            text = "\n".join(
                ",".join(v for k, v in enumerate(r.split(",")) if k not in timed) for r in lines
            )
        result[name] = text
    return result


def one_line(err: BaseException) -> bool:
    return isinstance(err, ValueError) and "\n" not in str(err).strip()


# ---------------------------------------------------------------------- kills
KILL_MOMENTS = [
    ("job.json written (before the first checkpoint)", "job.json", ""),
    ("first checkpoint published", "checkpoints/latest.json", "iteration-0000"),
    ("search under way (journal exists)", "optuna.journal", ""),
    ("second checkpoint published", "checkpoints/latest.json", "iteration-0001"),
]


def kills(reference: Path, work: Path, count: int) -> list[Row]:
    rows = []
    script = shutil.which("cpgquad-coopt")
    for k, (moment, name, text) in enumerate(KILL_MOMENTS[:count]):
        folder = work / f"kill-{k}"
        process = subprocess.Popen(
            [script, *SMOKE, f"hydra.run.dir={folder}"],
            cwd=work,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            start_new_session=True,
        )
        deadline = time.monotonic() + 600
        while time.monotonic() < deadline and process.poll() is None:
            path = folder / name
            if path.exists() and text in path.read_text(errors="replace"):
                break
            time.sleep(0.005)
        os.killpg(process.pid, signal.SIGKILL)
        process.wait()
        try:
            run(folder, resume=True)
            outcome = "identical" if shown(folder) == shown(reference) else "lost"
            detail = ""
        except Exception as err:
            outcome, detail = "lost", f"{type(err).__name__}: {err}"
        rows.append(
            {
                "case": f"kill -9: {moment}",
                "kind": "kill",
                "outcome": outcome,
                "detail": detail[:300],
            }
        )
    return rows


# ---------------------------------------------------------------------- corruptions
def _cut(path: Path) -> None:
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])


def _edit_cell(path: Path, column: str, value: str, row: int = 1) -> None:
    lines = path.read_text().splitlines(keepends=True)
    index = lines[0].rstrip("\n").split(",").index(column)
    cells = lines[row].rstrip("\n").split(",")
    cells[index] = value
    lines[row] = ",".join(cells) + "\n"
    path.write_text("".join(lines))


def _drop_last_row(path: Path) -> None:
    lines = path.read_text().splitlines(keepends=True)
    path.write_text("".join(lines[:-1]))


def _latest(folder: Path) -> Path:
    pointer = json.loads((folder / "checkpoints/latest.json").read_text())
    return folder / "checkpoints" / pointer["folder"]


def _last_replay_chunk(folder: Path) -> Path:
    """The last chunk, by name, of the replay buffers' append-only log (``checkpoints/replay/``)."""
    return sorted((folder / "checkpoints" / "replay").rglob("*.npz"))[-1]


def _state(key: str, value: object) -> Callable[[Path], None]:
    def change(folder: Path) -> None:
        path = _latest(folder) / "state.json"
        path.write_text(json.dumps({**json.loads(path.read_text()), key: value}))

    return change


def _append(name: str, text: str) -> Callable[[Path], None]:
    def change(folder: Path) -> None:
        with (folder / name).open("a") as handle:
            handle.write(text)

    return change


CORRUPTIONS: list[tuple[str, Callable[[Path], None]]] = [
    ("iterations.csv removed", lambda f: (f / "iterations.csv").unlink()),
    ("iterations.csv cut mid-line", lambda f: _cut(f / "iterations.csv")),
    ("iterations.csv last row dropped", lambda f: _drop_last_row(f / "iterations.csv")),
    ("iterations.csv fitness edited", lambda f: _edit_cell(f / "iterations.csv", "fitness", "9")),
    ("iterations.csv emptied", lambda f: (f / "iterations.csv").write_text("")),
    ("candidates.csv removed", lambda f: (f / "candidates.csv").unlink()),
    ("candidates.csv cut", lambda f: _cut(f / "candidates.csv")),
    ("candidates.csv last row dropped", lambda f: _drop_last_row(f / "candidates.csv")),
    ("candidates.csv fitness edited", lambda f: _edit_cell(f / "candidates.csv", "fitness", "9")),
    ("probes.csv removed", lambda f: (f / "probes.csv").unlink()),
    ("probes.csv cut", lambda f: _cut(f / "probes.csv")),
    ("gait.json removed", lambda f: (f / "gait.json").unlink()),
    ("gait.json cut", lambda f: _cut(f / "gait.json")),
    ("journal torn last line", _append("optuna.journal", '{"op_code": 4, "trial')),
    ("journal cut in half", lambda f: _cut(f / "optuna.journal")),
    ("journal removed", lambda f: (f / "optuna.journal").unlink()),
    ("journal garbage line", _append("optuna.journal", "not json\n")),
    ("stale journal lock", lambda f: os.symlink("x", f / "optuna.journal.lock")),
    ("stale .tmp files", lambda f: (f / ".gait.json.abc.tmp").write_text("{")),
    ("stale checkpoint folder", lambda f: (f / "checkpoints/iteration-0099").mkdir()),
    ("state completed_iterations=99", _state("completed_iterations", 99)),
    ("state completed_iterations=1", _state("completed_iterations", 1)),
    ("state completed_iterations='x'", _state("completed_iterations", "x")),
    ("state xi_new out of bounds", _state("xi_new", [5.0] * 6)),
    ("state.json cut", lambda f: _cut(_latest(f) / "state.json")),
    ("state.json removed", lambda f: (_latest(f) / "state.json").unlink()),
    ("latest.json garbage", lambda f: (f / "checkpoints/latest.json").write_text("{")),
    (
        "latest.json names a missing folder",
        lambda f: (f / "checkpoints/latest.json").write_text('{"folder": "iteration-0042"}'),
    ),
    ("model.zip cut", lambda f: _cut(_latest(f) / "model.zip")),
    ("model.zip removed", lambda f: (_latest(f) / "model.zip").unlink()),
    ("a replay buffer chunk cut", lambda f: _cut(_last_replay_chunk(f))),
    ("a replay buffer chunk removed", lambda f: _last_replay_chunk(f).unlink()),
    ("replay_buffers.json cut", lambda f: _cut(_latest(f) / "replay_buffers.json")),
    (
        "checkpoint table edited",
        lambda f: _edit_cell(_latest(f) / "iterations.csv", "fitness", "9"),
    ),
    ("job.json garbage", lambda f: (f / "job.json").write_text("[")),
    (
        "job.json seed changed",
        lambda f: (f / "job.json").write_text(
            (f / "job.json").read_text().replace('"seed": 0', '"seed": 1', 1)
        ),
    ),
]


def corruptions(reference: Path, work: Path) -> list[Row]:
    rows = []
    for k, (case, damage) in enumerate(CORRUPTIONS):
        folder = work / f"corrupt-{k}"
        shutil.copytree(reference, folder)
        damage(folder)
        try:
            run(folder, resume=True)
            outcome = "repaired" if shown(folder) == shown(reference) else "wrong"
            detail = ""
        except ConfigError as err:
            outcome = "clear error" if one_line(err) else "traceback"
            detail = str(err)
        except Exception as err:
            outcome, detail = "traceback", f"{type(err).__name__}: {err}"
        rows.append(
            {"case": case, "kind": "corruption", "outcome": outcome, "detail": detail[:300]}
        )
    return rows


# ---------------------------------------------------------------------- bad inputs
def _payload_zip(work: Path) -> Path:
    env = gym.make(CPG_ENV_ID, max_episode_steps=5)
    model = DualSACConfig(
        net_arch=[8, 8], buffer_size=50, pop_buffer_size=50, learning_starts=2, batch_size=4
    ).build(env)
    model.learn(4)
    path = work / "model.zip"
    model.save(path)
    return path


def _gait_file(work: Path, change: Callable[[dict], None]) -> Path:
    record = GaitRecord.create(Morphology.nominal(), [0.0, 3.14, 3.14, 0.0])
    data = record.to_dict()
    change(data)
    path = work / f"gait-{abs(hash(json.dumps(data, default=str))) % 10**8}.json"
    path.write_text(json.dumps(data))
    return path


def bad_inputs(reference: Path, work: Path) -> list[Row]:
    zip_path = _payload_zip(work)
    a_file = work / "a-file"
    a_file.write_text("")
    empty_zip = work / "empty.zip"
    zipfile.ZipFile(empty_zip, "w").close()
    cut_zip = work / "cut.zip"
    cut_zip.write_bytes(zip_path.read_bytes()[:1000])
    sac_zip = work / "sac.zip"
    SACConfig(net_arch=[8], buffer_size=50).build(gym.make(CPG_ENV_ID)).save(sac_zip)
    cut_npz = work / "cut-buffer"
    cut_npz.mkdir()
    (cut_npz / "pop_replay_buffer.npz").write_bytes(b"PK\x03\x04")
    env = gym.make(CPG_ENV_ID, max_episode_steps=5)
    inputs: list[tuple[str, Callable[[], object]]] = [
        ("Morphology.from_array nested", lambda: Morphology.from_array([[1.0] * 6])),
        ("Morphology.from_array string", lambda: Morphology.from_array("111111")),
        ("Morphology.from_array 5 values", lambda: Morphology.from_array([1.0] * 5)),
        ("Morphology.from_array NaN", lambda: Morphology.from_array([float("nan")] + [1.0] * 5)),
        ("Morphology.from_array booleans", lambda: Morphology.from_array([True] * 6)),
        ("Morphology out of bounds", lambda: Morphology.from_array([1.5] * 6)),
        ("write_urdf([list])", lambda: write_urdf([1.0] * 6)),  # type: ignore[arg-type]
        ("write_urdf(directory=<a file>)", lambda: write_urdf(None, directory=a_file)),
        ("DualSAC.load missing file", lambda: DualSAC.load(work / "missing.zip")),
        ("DualSAC.load empty zip", lambda: DualSAC.load(empty_zip)),
        ("DualSAC.load cut zip", lambda: DualSAC.load(cut_zip)),
        ("DualSAC.load plain SAC zip", lambda: DualSAC.load(sac_zip)),
        ("DualSAC.load a text file", lambda: DualSAC.load(a_file)),
        ("replay buffer cut", lambda: DualSAC.load(zip_path).load_replay_buffers(cut_npz)),
        ("evaluation.workers=10000", lambda: CandidateEvaluator(workers=10000)),
        ("evaluation.workers=-1", lambda: CandidateEvaluator(workers=-1)),
        ("evaluation.horizon=0", lambda: CandidateEvaluator(horizon=0)),
        ("agent.pop_buffer_size=1e11", lambda: DualSACConfig(pop_buffer_size=10**11).build(env)),
        ("agent.buffer_size=1e11 (SAC)", lambda: SACConfig(buffer_size=10**11).build(env)),
        ("agent.buffer_size=0", lambda: DualSACConfig(buffer_size=0)),
        ("agent.device=gpu", lambda: DualSACConfig(device="gpu").build(env)),
        ("torch_threads=0", lambda: CoOptSettings(torch_threads=0)),
        ("iterations=-2", lambda: CoOptSettings(iterations=-2)),
        ("initial_morphologies=[]", lambda: CoOptSettings(initial_morphologies=[])),
        ("CPG X=1e9", lambda: CPGParams(X=1e9)),
        ("CPG R=-1", lambda: CPGParams(R=-1)),
        ("CPG f*dt not whole", lambda: CPGParams(f=7.0)),
        (
            "gait.json NaN phase",
            lambda: GaitRecord.load(
                _gait_file(work, lambda d: d.update(phases=[float("nan"), 0, 0, 0]))
            ),
        ),
        (
            "gait.json inf phase",
            lambda: GaitRecord.load(
                _gait_file(work, lambda d: d.update(phases=[float("inf"), 0, 0, 0]))
            ),
        ),
        (
            "gait.json joint table not the phases'",
            lambda: GaitRecord.load(
                _gait_file(work, lambda d: d["joint_targets"][0].__setitem__(0, 1.0))
            ),
        ),
        (
            "gait.json joint table cut",
            lambda: GaitRecord.load(
                _gait_file(work, lambda d: d.update(joint_targets=d["joint_targets"][:-1]))
            ),
        ),
        (
            "gait.json format=other",
            lambda: GaitRecord.load(_gait_file(work, lambda d: d.update(format="other/9"))),
        ),
        (
            "gait.json cpg.X=1e9",
            lambda: GaitRecord.load(_gait_file(work, lambda d: d["cpg"].update(X=1e9))),
        ),
        (
            "gait.json 3 phases",
            lambda: GaitRecord.load(_gait_file(work, lambda d: d.update(phases=[0, 0, 0]))),
        ),
        (
            "export out=<a file>",
            lambda: export_sketch(GaitRecord.load(reference / "gait.json"), "playback", a_file),
        ),
        (
            "export mode=other",
            lambda: export_sketch(
                GaitRecord.load(reference / "gait.json"), "other", work / "sketch"
            ),
        ),
        ("env action NaN", lambda: QuadrupedEnv().step([float("nan")] * 4)),
        ("env reset unknown option", lambda: QuadrupedEnv().reset(options={"x": 1})),
        ("SimParams settle_steps=1.5", lambda: SimParams(settle_steps=1.5)),  # type: ignore[arg-type]
        ("resume of a folder that is no run", lambda: run(work / "nothing", resume=True)),
        ("fresh run in a folder holding a run", lambda: run(reference, "seed=1")),
        ("resume with seed=3", lambda: run(reference, "seed=3", resume=True)),
        ("resume with agent.gamma=0.5", lambda: run(reference, "agent.gamma=0.5", resume=True)),
        ("coopt evaluation.workers=10000", lambda: run(work / "w", "evaluation.workers=10000")),
    ]
    rows = []
    for case, call in inputs:
        try:
            call()
            outcome, detail = "accepted", ""
        except ValueError as err:
            outcome = "clear error" if one_line(err) else "traceback"
            detail = f"{type(err).__name__}: {err}"
        except Exception as err:
            outcome = "traceback"
            detail = f"{type(err).__name__}: {err}"
        rows.append(
            {
                "case": case,
                "kind": "input",
                "outcome": outcome,
                "detail": " ".join(detail.split())[:300],
            }
        )
    return rows


# ---------------------------------------------------------------------- probes
class _Payload:
    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self):
        return (Path.touch, (self.marker,))


Probe = list[tuple[str, bool, str]]


def _payload_probe(work: Path) -> Probe:
    """A payload in a pickled entry of a model zip must not run on load."""
    source, planted, marker = _payload_zip(work), work / "planted.zip", work / "payload-ran"
    with zipfile.ZipFile(source) as archive, zipfile.ZipFile(planted, "w") as out:
        for name in archive.namelist():
            content = archive.read(name)
            if name == "data":
                data = json.loads(content)
                data["observation_space"][":serialized:"] = base64.b64encode(
                    pickle.dumps(_Payload(marker))
                ).decode()
                content = json.dumps(data).encode()
            out.writestr(name, content)
    DualSAC.load(planted)
    return [("model zip payload does not run on load", not marker.exists(), "marker checked")]


def _urdf_probes(work: Path) -> Probe:
    """The URDF cache: private, verified, refused when others can write it, bounded."""
    results = []
    path = write_urdf(Morphology.nominal())
    cache = path.parent
    mode = cache.stat().st_mode & 0o777
    results.append(("URDF cache is private", mode & 0o077 == 0, f"{cache} mode {oct(mode)}"))
    honest = path.read_text()
    path.write_text(honest.replace("<mass value=", '<mass value="5.5" old=', 1))
    env = QuadrupedEnv()
    env.reset(seed=0)
    env.close()
    results.append(("planted URDF not used", path.read_text() == honest, "file compared"))
    cache.chmod(0o777)
    try:
        write_urdf(Morphology.nominal())
        results.append(("world-writable URDF cache refused", False, "accepted"))
    except ConfigError as err:
        results.append(("world-writable URDF cache refused", True, str(err)[:120]))
    finally:
        cache.chmod(mode)
    for k in range(600):
        write_urdf(Morphology.from_array([1.0] * 5 + [0.8 + k * 0.4 / 600]))
    count = len(list(cache.glob("*.urdf")))
    results.append(("URDF cache bounded (600 bodies)", count <= 512, f"{count} files"))
    return results


def _memory_probe(work: Path) -> Probe:
    env = QuadrupedEnv(sim=SimParams(settle_steps=0))
    bodies = [Morphology.nominal(), Morphology.from_array([1.1, 0.9, 1.2, 1.0, 0.8, 1.15])]
    for k in range(64):
        env.reset(options={"morphology": bodies[k % 2]})
    before = psutil.Process().memory_info().rss
    for k in range(1000):
        env.reset(options={"morphology": bodies[k % 2]})
    growth = (psutil.Process().memory_info().rss - before) / 2**20
    env.close()
    return [("RSS per 1000 morphology changes <= 5 MB", growth <= 5, f"{growth:.2f} MB")]


def _workers_probe(work: Path) -> Probe:
    started = time.monotonic()
    try:
        CandidateEvaluator(workers=10000).close()
        refused = False
    except ConfigError:
        refused = True
    elapsed = time.monotonic() - started
    return [("workers=10000 refused within 1 s", refused and elapsed < 1, f"{elapsed:.3f} s")]


def _lock_probe(work: Path) -> Probe:
    folder = work / "locked"
    with RunFolder(folder).lock():
        try:
            with RunFolder(folder).lock():
                return [("second concurrent run refused", False, "accepted")]
        except ConfigError as err:
            return [("second concurrent run refused", True, str(err)[:120])]


def probes(work: Path) -> list[Row]:
    """Security and resource probes; one that cannot run at all counts as failed."""
    rows = []
    for check in (_payload_probe, _urdf_probes, _memory_probe, _workers_probe, _lock_probe):
        try:
            results = check(work)
        except Exception as err:
            results = [(check.__name__.strip("_"), False, f"{type(err).__name__}: {err}")]
        rows += [
            {"case": case, "kind": "probe", "outcome": "pass" if ok else "fail", "detail": d}
            for case, ok, d in results
        ]
    return rows


# ---------------------------------------------------------------------- main
def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=Path("tools/battery"))
    parser.add_argument("--kills", type=int, default=len(KILL_MOMENTS))
    args = parser.parse_args()
    register_all()
    started = time.monotonic()
    with tempfile.TemporaryDirectory(prefix="cpgquad-battery-") as tmp:
        work = Path(tmp)
        os.environ["XDG_CACHE_HOME"] = str(work / "cache")
        os.environ.setdefault("WANDB_MODE", "offline")
        reference = work / "reference"
        run(reference)
        rows = []
        for part in (
            lambda: kills(reference, work, args.kills),
            lambda: corruptions(reference, work),
            lambda: bad_inputs(reference, work),
            lambda: probes(work),
        ):
            try:
                rows += part()
            except Exception:
                rows.append(
                    {
                        "case": "battery part crashed",
                        "kind": "battery",
                        "outcome": "traceback",
                        "detail": traceback.format_exc()[-300:],
                    }
                )
    args.out.mkdir(parents=True, exist_ok=True)
    with (args.out / "battery.csv").open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=["case", "kind", "outcome", "detail"])
        writer.writeheader()
        writer.writerows(rows)
    counts = Counter((r["kind"], r["outcome"]) for r in rows)
    lines = [
        f"# Reliability battery ({time.monotonic() - started:.0f} s, `{' '.join(sys.argv)}`)",
        "",
        "| kind | outcome | cases |",
        "| --- | --- | --- |",
    ]
    lines += [f"| {kind} | {outcome} | {n} |" for (kind, outcome), n in sorted(counts.items())]
    (args.out / "summary.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()

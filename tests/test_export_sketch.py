"""Sketch generation: the committed example, the ``cpgquad-export`` app, and refusals.

Firmware behaviour (pulses in simavr) is tested in ``test_export_firmware.py``.
"""

from __future__ import annotations

import math
import os
import re
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import pytest
from wandb_offline import wandb_artifact_files, wandb_records

from cpgquad.cpg import CPGParams
from cpgquad.export import ExportError, HardwareCalibration, LegCalibration, export_sketch
from cpgquad.gaits import CLASSICAL_GAITS, GaitRecord
from cpgquad.morphology import Morphology

REPO = Path(__file__).resolve().parents[1]
ARDUINO = REPO / "arduino"
EXAMPLE_GAIT = ARDUINO / "trot_nominal.gait.json"
SKETCH_FILES = {"calibration.h", "gait.h", "servo_timer1.h"}
MG90S_SPEED = 10.47  # rad/s, robot.servo_max_velocity
UNO_TABLE_ROOM = 32256 - 4096  # flash less the code reserve of conf/hardware/mg90s.yaml


def _export_app(*overrides: str, cwd: Path = REPO) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "cpgquad.apps.export", *overrides],
        cwd=cwd,
        capture_output=True,
        text=True,
        check=False,
        env={**os.environ, "WANDB_MODE": "offline", "WANDB_SILENT": "true"},
    )


def _gait(f: float = 2.0, R: float = 0.4, name: str = "g") -> GaitRecord:
    return GaitRecord.create(
        Morphology.nominal(), CLASSICAL_GAITS["walk"], CPGParams(f=f, R=R), name=name
    )


@pytest.mark.parametrize("example", ["trot_nominal", "coopt_mg90s"])
@pytest.mark.parametrize("mode", ["playback", "cpg"])
def test_committed_example_regenerates_identically(example: str, mode: str, tmp_path: Path):
    name = f"{example}_{mode}"
    source = ARDUINO / f"{example}.gait.json"
    result = _export_app(f"source={source}", f"mode={mode}", f"out={tmp_path}", f"name={name}")
    assert result.returncode == 0, result.stderr
    committed, fresh = ARDUINO / name, tmp_path / name
    assert Path(result.stdout.strip()) == fresh / f"{name}.ino"
    assert sorted(p.name for p in fresh.iterdir()) == sorted(SKETCH_FILES | {f"{name}.ino"})
    assert sorted(p.name for p in committed.iterdir()) == sorted(p.name for p in fresh.iterdir())
    for path in fresh.iterdir():
        assert path.read_text() == (committed / path.name).read_text(), path.name


def test_app_reads_a_run_folder_and_names_the_sketch_after_the_gait(tmp_path: Path):
    run = tmp_path / "run"
    _gait(name="walk_slow").save(run / "gait.json")
    result = _export_app(f"source={run}", "mode=cpg", f"out={tmp_path / 'out'}")
    assert result.returncode == 0, result.stderr
    ino = Path(result.stdout.strip())
    assert ino.parent.parent == tmp_path / "out" and ino.stem == ino.parent.name
    assert re.fullmatch(r"walk_slow_cpg_[0-9a-f]{8}", ino.stem) and ino.is_file()


@pytest.mark.parametrize("how", ["logger=wandb", "the run folder logged to W&B"])
def test_sketch_is_a_wandb_artifact_beside_the_run_that_made_the_gait(how: str, tmp_path: Path):
    run = tmp_path / "run"
    _gait(name="walk_slow").save(run / "gait.json")
    given = ["logger=wandb"] if how == "logger=wandb" else []
    if not given:
        (run / "wandb").mkdir()  # what logger=wandb leaves in a run folder
        quiet = _export_app(f"source={run}", "mode=cpg", f"out={tmp_path / 'out'}", "logger=none")
        assert quiet.returncode == 0, quiet.stderr
        assert not list((run / "wandb").iterdir())  # logger=none: nothing goes to W&B
    result = _export_app(f"source={run}", "mode=cpg", f"out={tmp_path / 'out'}", *given)
    assert result.returncode == 0, result.stderr
    ino = Path(result.stdout.strip())
    records = wandb_records(run)
    (wandb_run,) = [r.run for r in records if r.HasField("run")]
    assert wandb_run.job_type == "export"
    assert wandb_artifact_files(records) == [{p.name for p in ino.parent.iterdir()}]
    assert f"sketch logged to W&B ({run / 'wandb'})" in result.stderr


def test_default_names_keep_other_runs_gaits_and_modes_apart(tmp_path: Path):
    """Two runs' best gaits share a name (coopt_iteration_3); neither export overwrites the
    other, nor does mode=cpg overwrite mode=playback; exporting the same gait again does."""
    first, second = _gait(f=2.0, name="coopt_iteration_3"), _gait(f=1.5, name="coopt_iteration_3")
    out = tmp_path / "out"
    sketches = [
        export_sketch(first, "playback", out),
        export_sketch(second, "playback", out),
        export_sketch(first, "cpg", out),
        export_sketch(first, "playback", out),
    ]
    assert len({s.parent for s in sketches[:3]}) == 3 and sketches[3] == sketches[0]
    assert sorted(p.name for p in out.iterdir()) == sorted(s.parent.name for s in sketches[:3])


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        ((), "source is missing"),
        (("source=nowhere/gait.json",), "does not exist"),
        (("source=.",), "holds no gait.json"),
        ((f"source={EXAMPLE_GAIT}", "mode=stream"), "expected one of [playback, cpg]"),
        ((f"source={EXAMPLE_GAIT}", "name=bad name"), "sketch name 'bad name' is not allowed"),
        ((f"source={EXAMPLE_GAIT}", "hardware.legs.FL.pin=13"), "hardware.legs.FL.pin = 13"),
    ],
)
def test_app_refuses_bad_input_clearly(overrides: tuple[str, ...], message: str, tmp_path: Path):
    result = _export_app(*overrides, f"out={tmp_path / 'out'}", cwd=tmp_path)
    assert result.returncode != 0
    assert message in result.stderr
    assert "Traceback" not in result.stderr
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("mode", ["playback", "cpg"])
def test_gait_faster_than_the_servo_is_refused(mode: str, tmp_path: Path):
    """The paper's 10 Hz, 0.4 rad CPG: a step of dt moves a joint up to 2 R sin(pi f dt)."""
    params = CPGParams()
    record = GaitRecord.create(Morphology.nominal(), CLASSICAL_GAITS["trot"], params)
    with pytest.raises(ExportError) as refusal:
        export_sketch(record, mode, tmp_path)
    message = str(refusal.value)
    speed = float(re.search(r"for ([\d.]+) rad/s", message)[1])
    half_step = math.pi * params.f * params.dt
    peak = 2 * params.R * math.sin(half_step) / params.dt
    # The samples straddle the fastest instant by at most half a step; 0.01: 4 printed digits.
    assert peak * math.cos(half_step) - 0.01 <= speed <= peak + 0.01
    assert f"{MG90S_SPEED} rad/s" in message and "robot.servo_max_velocity" in message
    assert "cpg=mg90s" in message  # the setting that makes it feasible
    assert not any(tmp_path.iterdir())


def test_gait_beyond_the_joint_range_is_refused(tmp_path: Path):
    # X + R = 0.04 + 1.6 rad > pi/2, at 0.5 Hz so that the speed is fine (5 rad/s).
    with pytest.raises(ExportError, match=r"for 1\.6\d* rad .* outside \[-1\.571, 1\.571\]"):
        export_sketch(_gait(f=0.5, R=1.6), "playback", tmp_path)


def test_pulse_beyond_the_servo_travel_after_trim_is_refused(tmp_path: Path):
    # 1500 + 300 + 636.6 * (0.04 + 1.2) = 2589 us > 2500 us, inside the joint range.
    hardware = HardwareCalibration.load()
    trimmed = replace(hardware, legs={**hardware.legs, "HL": LegCalibration(4, 1, trim_us=300.0)})
    with pytest.raises(ExportError, match=r"leg HL for 2589 us pulse .* outside \[500, 2500\]"):
        export_sketch(_gait(f=0.5, R=1.2), "cpg", tmp_path, calibration=trimmed)


def test_playback_table_too_big_for_flash_is_refused_but_cpg_mode_fits(tmp_path: Path):
    slow = _gait(f=0.05)  # 1 / (0.05 Hz * 1/240 s) = 4800 steps of 4 int16 = 38400 bytes
    with pytest.raises(ExportError, match=rf"needs 38400 bytes of flash; .* {UNO_TABLE_ROOM} left"):
        export_sketch(slow, "playback", tmp_path)
    assert export_sketch(slow, "cpg", tmp_path).is_file()


def test_step_shorter_than_the_board_computes_is_refused(tmp_path: Path):
    # simavr: one step takes the 16 MHz board up to 1.8 ms in cpg mode, 0.23 ms in playback.
    fast = GaitRecord.create(
        Morphology.nominal(), CLASSICAL_GAITS["trot"], CPGParams(f=10.0, R=0.1, dt=0.001)
    )
    with pytest.raises(ExportError, match=r"mode=cpg: .* 2 ms per step .* cpg\.dt = 0\.001 s"):
        export_sketch(fast, "cpg", tmp_path)
    assert export_sketch(fast, "playback", tmp_path).is_file()
    faster = GaitRecord.create(
        Morphology.nominal(), CLASSICAL_GAITS["trot"], CPGParams(f=50.0, R=0.03, dt=0.0002)
    )
    with pytest.raises(ExportError, match=r"mode=playback: .* 0\.25 ms per step"):
        export_sketch(faster, "playback", tmp_path)


def test_recorded_cycle_of_the_wrong_length_is_refused(tmp_path: Path):
    record = _gait()
    cut = replace(record, joint_targets=record.joint_targets[:-1])
    with pytest.raises(ExportError, match=r"shape \(119, 4\), expected .* \(120, 4\)"):
        export_sketch(cut, "playback", tmp_path)


@pytest.mark.parametrize(
    ("legs", "message"),
    [
        ({"FL": 2, "FR": 3, "HL": 4, "HR": 8}, "lie on AVR ports ['B', 'D']"),
        ({"FL": 2, "FR": 2, "HL": 4, "HR": 5}, "two legs share a pin"),
        ({"FL": 0, "FR": 3, "HL": 4, "HR": 5}, "hardware.legs.FL.pin = 0"),
    ],
)
def test_unusable_wiring_is_refused(legs: dict[str, int], message: str):
    with pytest.raises(ExportError, match=re.escape(message)):
        HardwareCalibration(legs={leg: LegCalibration(pin=pin) for leg, pin in legs.items()})


def test_sketch_needs_nothing_beyond_the_arduino_core(tmp_path: Path):
    folder = export_sketch(_gait(), "cpg", tmp_path).parent
    includes = set()
    for path in folder.iterdir():
        includes |= set(re.findall(r'#include\s+([<"][^>"]+[>"])', path.read_text()))
    local = {f'"{name}"' for name in SKETCH_FILES}
    system = {"<avr/io.h>", "<avr/interrupt.h>", "<avr/pgmspace.h>", "<stdint.h>", "<math.h>"}
    assert includes <= local | system

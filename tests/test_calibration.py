"""cpgquad-calibrate: synthetic measurements made with known parameters are recovered, the fit
becomes a config the other apps take, and bad targets or parameters are refused up front."""

from __future__ import annotations

import csv
import dataclasses
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from hydra import compose, initialize_config_module

from cpgquad.calibration import (
    CALIBRATED,
    Calibration,
    CalibrationSettings,
    CalibrationTarget,
    apply,
    loss,
    simulate,
)
from cpgquad.config import make_calibration, register_all
from cpgquad.cpg import CPGParams
from cpgquad.envs import SimParams
from cpgquad.errors import ConfigError
from cpgquad.morphology import RobotSpec

TRUE = {"sim.lateral_friction": 0.45, "cpg.X": 0.02}
"""The "real robot" of the recovery test."""
FAST = SimParams(substeps=1)
"""One physics step per mini-step: the test is about the fit, not about converged physics."""
START = {"sim": dataclasses.replace(FAST, lateral_friction=0.9), "cpg": CPGParams(X=-0.03)}
"""Where the fit starts: both parameters far from the truth (and outside the search box)."""
BOX = {
    "sim": {"lateral_friction": {"low": 0.2, "high": 0.8}},
    "cpg": {"X": {"low": -0.05, "high": 0.05}},
}
TOLERANCE = {"sim.lateral_friction": 0.05, "cpg.X": 0.01}
"""How close the recovered values must be: about a tenth of the box. Over the box the speeds
change by tens of cm/s (walk on the hind-long body goes from -13 to -34 cm/s between friction
0.25 and 0.75; pace on the nominal body from -11 to +14 cm/s between X = -0.02 and 0.06)."""
SECONDS = 1.5
"""15 cycles at 10 Hz per measurement: past the start transient, short enough for the suite."""
TRIALS = 40
"""calibrate.yaml's default: at 20 TPE trials the fit is not settled on every machine (one of ours
stopped at friction 0.33, X 0.034, loss 10 % of the start's; chaotic rollouts differ in the last
bits between CPUs, and TPE's later proposals with them); at 40 it lands within the tolerances."""
HIND_LONG = {"front_leg_length": 0.9, "hind_leg_length": 1.1}
GAITS = [("pace", {}), ("trot", {}), ("trot", HIND_LONG), ("pace", HIND_LONG), ("walk", HIND_LONG)]
"""The synthetic measurements: on the nominal body pace follows X, on the hind-long body the
gaits follow friction."""

register_all()


def env_kwargs(**groups) -> dict:
    return {"robot": RobotSpec(), "sim": FAST, "cpg": CPGParams(), **groups}


def target_file(path: Path, speeds: list[float] | None = None) -> Path:
    """The GAITS as a target file, with the speeds of the TRUE model unless given."""
    entries = [{"gait": gait, "f": 10.0, "morphology": body, "speed": 0.0} for gait, body in GAITS]
    path.write_text(yaml.safe_dump({"name": "synthetic", "measurements": entries}))
    target = CalibrationTarget.load(path)
    if speeds is None:
        speeds = [
            s.speed for s in simulate(apply(env_kwargs(), TRUE), target.measurements, SECONDS)
        ]
    for entry, speed in zip(entries, speeds, strict=True):
        entry["speed"] = round(speed, 4)
    path.write_text(yaml.safe_dump({"name": "synthetic", "measurements": entries}))
    return path


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory) -> Path:
    return target_file(tmp_path_factory.mktemp("target") / "synthetic.yaml")


def test_the_true_parameters_reproduce_the_synthetic_speeds_exactly(synthetic):
    target = CalibrationTarget.load(synthetic)
    simulated = simulate(apply(env_kwargs(), TRUE), target.measurements, SECONDS)
    assert loss(target.measurements, simulated, 1.0, 5.0) < 1e-6
    # and the start model does not: the test below has something to recover
    start = simulate(apply(env_kwargs(**START), {}), target.measurements, SECONDS)
    assert loss(target.measurements, start, 1.0, 5.0) > 0.1


def test_fit_recovers_known_friction_and_offset_from_elsewhere(synthetic, tmp_path):
    settings = CalibrationSettings(
        target=str(synthetic), parameters=BOX, trials=TRIALS, sampler="tpe", seconds=SECONDS
    )
    calibration = Calibration(settings, env_kwargs(**START), CalibrationTarget.load(synthetic))
    result = calibration.run(tmp_path)
    assert result.start_values == {"sim.lateral_friction": 0.9, "cpg.X": -0.03}
    for key, value in TRUE.items():
        assert abs(result.values[key] - value) <= TOLERANCE[key], (key, result.values)
    assert result.loss < 0.05 * result.start_loss

    text = (tmp_path / CALIBRATED).read_text()
    fitted = yaml.safe_load(text)
    assert fitted == {  # with the physics step it was fitted at (FAST: one step per mini-step)
        "sim": {"substeps": 1, "lateral_friction": result.values["sim.lateral_friction"]},
        "cpg": {"X": result.values["cpg.X"]},
    }
    assert "# Fitted at the physics step 1/240 s (sim.substeps = 1" in text
    with (tmp_path / "trials.csv").open() as handle:
        trials = list(csv.DictReader(handle))
    assert len(trials) == TRIALS
    assert min(float(t["loss"]) for t in trials) == pytest.approx(result.loss)
    with (tmp_path / "fit.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    measured = [m.speed for m in CalibrationTarget.load(synthetic).measurements]
    assert [float(r["measured_speed"]) for r in rows] == measured


def run_app(module: str, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", f"cpgquad.apps.{module}", *args],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip


def test_app_writes_a_fit_that_cpgquad_gaits_composes(tmp_path):
    target = target_file(tmp_path / "robot.yaml", speeds=[5.0, 1.0, 2.0, 0.5, 1.5])
    run_dir = tmp_path / "run"
    result = run_app(
        "calibrate", f"hydra.run.dir={run_dir}", f"target={target}", "trials=3", "seconds=0.5",
        "timeout=0.001", "sim.substeps=1",
        "~parameters.cpg", "+parameters.robot.servo_max_velocity={low: 5.0, high: 12.0}",
    )  # fmt: skip
    assert result.returncode == 0, result.stderr[-3000:]
    with (run_dir / "trials.csv").open() as handle:
        assert len(list(csv.DictReader(handle))) == 1  # the timeout stops after the first trial
    fitted = yaml.safe_load((run_dir / CALIBRATED).read_text())
    assert set(fitted) == {"sim", "robot"}
    composed = run_app(
        "gaits", "--config-dir", str(run_dir), "calibrated=fit", "cpg=mg90s", "--cfg", "job"
    )
    assert composed.returncode == 0, composed.stderr[-3000:]
    config = yaml.safe_load(composed.stdout)
    assert config["sim"]["lateral_friction"] == fitted["sim"]["lateral_friction"]
    assert config["sim"]["substeps"] == fitted["sim"]["substeps"] == 1  # the fit's step, not 20
    assert config["robot"]["servo_max_velocity"] == fitted["robot"]["servo_max_velocity"]
    assert config["robot"]["leg_length"] == RobotSpec().leg_length  # the rest: the base robot
    assert config["cpg"]["f"] == 4.0


def compose_calibrate(*overrides: str):
    with initialize_config_module("cpgquad.conf", version_base="1.3"):
        return compose(config_name="calibrate", overrides=list(overrides))


@pytest.mark.parametrize(
    ("override", "message"),
    [
        ("target=nowhere", "target = 'nowhere' is neither a YAML file nor a shipped target"),
        ("+parameters.sim.dt={low: 0.001, high: 0.01}", "'sim.dt' cannot be fitted"),
        ("+parameters.robot.wheel={low: 0, high: 1}", "robot has no field 'wheel'"),
        ("+parameters.floor.mu={low: 0, high: 1}", "'floor.mu' is not a fittable key"),
        ("parameters.cpg.X={low: 0.1, high: -0.1}", "low = 0.1 must be below high = -0.1"),
        ("+parameters.sim.alpha1={low: 0, high: 1, log: true}", "log = true needs low > 0"),
        ("sampler=cmaes", "sampler = 'cmaes' is not allowed"),
        ("trials=0", "trials = 0 must be a whole number >= 1"),
        ("seconds=-1", "seconds = -1.0 must be > 0"),
        ("timeout=0", "timeout = 0.0 must be > 0 s or null"),
    ],
)
def test_bad_settings_are_refused_naming_the_key(override, message):
    with pytest.raises(ConfigError) as err:
        make_calibration(compose_calibrate(override))
    assert message in str(err.value)


def test_the_app_reports_bad_input_in_one_line_with_status_2(tmp_path):
    result = run_app("calibrate", f"hydra.run.dir={tmp_path}", "target=nowhere")
    assert result.returncode == 2
    errors = [line for line in result.stderr.splitlines() if "error" in line]
    assert errors == [
        "cpgquad-calibrate: error: target = 'nowhere' is neither a YAML file nor a shipped "
        "target ['paper_robot']"
    ], result.stderr
    assert not (tmp_path / "trials.csv").exists()


@pytest.mark.parametrize(
    ("entry", "message"),
    [
        ({"gait": "gallop", "f": 10, "speed": 1}, "unknown gait 'gallop'"),
        ({"gait": "trot", "phases": [0, 0, 0, 0], "f": 10, "speed": 1}, "exactly one of gait"),
        ({"phases": [0, 1], "f": 10, "speed": 1}, "measurements[0].phases = [0, 1] must be 4"),
        ({"gait": "trot", "f": 10}, "measurements[0]: speed is missing"),
        ({"gait": "trot", "f": -1, "speed": 1}, "measurements[0].f = -1.0 must be"),
        ({"gait": "trot", "f": 10, "speed": 1, "tempo": 2}, "unknown keys ['tempo']"),
        ({"gait": "trot", "f": 10, "speed": 1, "morphology": {"tail": 1}}, "must map scale"),
    ],
)
def test_bad_measurements_are_refused_with_their_index(entry, message, tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump({"measurements": [entry]}))
    with pytest.raises(ConfigError) as err:
        CalibrationTarget.load(path)
    assert message in str(err.value)


def test_a_frequency_the_time_step_cannot_divide_is_refused_before_any_rollout(tmp_path):
    path = tmp_path / "odd.yaml"
    path.write_text(yaml.safe_dump({"measurements": [{"gait": "trot", "f": 7.0, "speed": 1}]}))
    with pytest.raises(ConfigError, match="not a whole number of mini-steps"):
        Calibration(CalibrationSettings(), env_kwargs(), CalibrationTarget.load(path))


def test_the_paper_robot_target_is_table_iv_over_a_40_cm_course():
    target = CalibrationTarget.load("paper_robot")
    seconds = [13, 11, 80, 18, 15, 150, 24, 20, 200]  # Table IV, row by row
    assert [m.speed for m in target.measurements] == pytest.approx(
        [40.0 / s for s in seconds], abs=1e-3
    )
    assert {m.f for m in target.measurements} == {10.0}

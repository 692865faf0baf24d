"""Fit uncertain model parameters to a real robot's measured gait speeds (``cpgquad-calibrate``).

The parameters to fit are declared by their config key, ``<group>.<field>`` of the robot, sim
or cpg group (e.g. ``sim.lateral_friction``, ``cpg.X``), each with a range; any field of
:class:`~cpgquad.RobotSpec`, :class:`~cpgquad.envs.SimParams` or :class:`~cpgquad.CPGParams`
can be declared, so a new model parameter needs no code here. Every Optuna trial sets them,
simulates every measurement (its gait, body and CPG frequency for ``seconds`` of simulated
time, from the same reset seed) and scores the mismatch (:func:`loss`); the study is seeded, so
a fit is repeatable.

A run folder receives ``optuna.journal`` (``optuna-dashboard`` reads it), ``trials.csv`` (one
row per trial: the parameters, the loss and every simulated speed), ``fit.csv`` (per
measurement: measured, start-model and fitted speed and pitch) and ``calibrated/fit.yaml``:
the fitted values as a config the other apps take with
``--config-dir <run folder> calibrated=fit`` (:func:`calibrated_config`).
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import optuna
import yaml
from optuna.distributions import BaseDistribution, FloatDistribution, IntDistribution
from optuna.storages import JournalStorage
from optuna.storages.journal import JournalFileBackend

from cpgquad.atomic import atomic_write, write_table
from cpgquad.calibration.target import CalibrationTarget, Measurement
from cpgquad.cpg import CPGParams
from cpgquad.envs import SimParams
from cpgquad.errors import ConfigError, require_finite, require_whole
from cpgquad.morphology import RobotSpec
from cpgquad.observation import OBSERVATION
from cpgquad.rollouts import CandidateEvaluator

GROUPS: dict[str, type] = {"robot": RobotSpec, "sim": SimParams, "cpg": CPGParams}
"""Config groups whose fields can be fitted, and the dataclass each one builds."""
FIXED = ("cpg.f", "cpg.dt", "sim.dt")
"""Keys that cannot be fitted: f is each measurement's own, the time step is not a property of
the robot (and the CPG runs once per mini-step of sim.dt)."""
SAMPLERS = ("tpe", "gp", "random")
JOURNAL = "optuna.journal"
STUDY = "calibration"
PITCH = OBSERVATION.slice("base_orientation").start + 1
CALIBRATED = Path("calibrated") / "fit.yaml"
"""Where a run folder keeps its fitted config: ``--config-dir <run> calibrated=fit``."""


@dataclass
class ParameterRange:
    """The range ``[low, high]`` a declared parameter is searched in (log-uniform if ``log``)."""

    low: float = 0.0
    high: float = 1.0
    log: bool = False


def _default_parameters() -> dict[str, dict[str, ParameterRange]]:
    return {
        "sim": {"lateral_friction": ParameterRange(0.2, 1.2)},
        "cpg": {"X": ParameterRange(-0.1, 0.1)},
    }


@dataclass
class CalibrationSettings:
    """The keys of ``cpgquad-calibrate`` besides the shared groups (``conf/calibrate.yaml``).

    Attributes:
        target: a target YAML file, or the name of a shipped one (``paper_robot``).
        parameters: ``{group: {field: ParameterRange}}``, the parameters to fit (group robot,
            sim or cpg); :attr:`ranges` names them ``<group>.<field>``.
        trials: Optuna trials (each simulates every measurement once).
        sampler: ``tpe``, ``gp`` (Gaussian process) or ``random``, seeded with ``seed``.
        seed: sampler seed, and reset seed of every rollout.
        seconds: simulated time per measurement, s.
        speed_floor: cm/s; a speed residual is relative to max(|measured|, speed_floor).
        pitch_scale: deg; a pitch residual is the difference over this.
        workers: rollout worker processes (0: in this process).
        timeout: s of wall time after which no new trial starts (null: run every trial); the
            fit then reports the trials it finished (at least one).
    """

    target: str = "paper_robot"
    parameters: dict[str, Any] = field(default_factory=_default_parameters)
    trials: int = 40
    sampler: str = "tpe"
    seed: int = 0
    seconds: float = 5.0
    speed_floor: float = 1.0
    pitch_scale: float = 5.0
    workers: int = 0
    timeout: float | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.parameters, Mapping) or not all(
            isinstance(v, Mapping) for v in self.parameters.values()
        ):
            raise ConfigError(
                f"parameters = {self.parameters!r} must map groups to {{field: {{low, high}}}}"
            )
        self.ranges = {
            f"{group}.{name}": _range(f"{group}.{name}", value)
            for group, entries in self.parameters.items()
            for name, value in entries.items()
        }
        if not self.ranges:
            raise ConfigError(
                "parameters is empty; declare at least one, e.g. sim.lateral_friction"
            )
        for key in self.ranges:
            _field_type(key)
        require_whole("trials", self.trials)
        require_whole("seed", self.seed, 0)
        require_whole("workers", self.workers, 0)
        if self.sampler not in SAMPLERS:
            raise ConfigError(
                f"sampler = {self.sampler!r} is not allowed; choose one of {list(SAMPLERS)}"
            )
        if self.timeout is not None and require_finite("timeout", self.timeout) <= 0:
            raise ConfigError(f"timeout = {self.timeout!r} must be > 0 s or null")
        for key in ("seconds", "speed_floor", "pitch_scale"):
            if require_finite(key, getattr(self, key)) <= 0:
                raise ConfigError(f"{key} = {getattr(self, key)!r} must be > 0")

    def distributions(self) -> dict[str, BaseDistribution]:
        """The Optuna search space (integer fields get an integer range)."""
        spaces: dict[str, BaseDistribution] = {}
        for key, r in self.ranges.items():
            if _field_type(key) is int:
                spaces[key] = IntDistribution(int(r.low), int(r.high), log=r.log)
            else:
                spaces[key] = FloatDistribution(r.low, r.high, log=r.log)
        return spaces


def _range(key: str, value: ParameterRange | Mapping[str, Any]) -> ParameterRange:
    if isinstance(value, Mapping):
        unknown = sorted(set(value) - {"low", "high", "log"})
        if unknown:
            raise ConfigError(f"parameters.{key}: unknown keys {unknown}; allowed: low, high, log")
        value = ParameterRange(**value)
    if not isinstance(value, ParameterRange):
        raise ConfigError(f"parameters.{key} = {value!r} must be {{low, high, log}}")
    require_finite(f"parameters.{key}.low", value.low)
    require_finite(f"parameters.{key}.high", value.high)
    if not value.low < value.high:
        raise ConfigError(f"parameters.{key}: low = {value.low} must be below high = {value.high}")
    if value.log and value.low <= 0:
        raise ConfigError(f"parameters.{key}: log = true needs low > 0, got {value.low}")
    return value


def _field_type(key: str) -> type:
    """The Python type of the field ``key`` names; a clear error for keys that name none."""
    group, _, name = key.partition(".")
    if group not in GROUPS or not name:
        raise ConfigError(
            f"parameters: {key!r} is not a fittable key; use <group>.<field> with group one of "
            f"{sorted(GROUPS)}"
        )
    if key in FIXED:
        raise ConfigError(f"parameters: {key!r} cannot be fitted; fixed keys: {list(FIXED)}")
    types = {f.name: f.type for f in dataclasses.fields(GROUPS[group])}
    if name not in types:
        raise ConfigError(
            f"parameters: {key!r}: {group} has no field {name!r}; fields: {sorted(types)}"
        )
    default = getattr(GROUPS[group](), name)
    if isinstance(default, bool) or not isinstance(default, (int, float)):
        raise ConfigError(f"parameters: {key!r} is not numeric and cannot be fitted")
    return type(default)


def apply(env_kwargs: Mapping[str, Any], values: Mapping[str, float]) -> dict[str, Any]:
    """``env_kwargs`` with the fields ``values`` names (``<group>.<field>``) replaced."""
    kwargs = dict(env_kwargs)
    changes: dict[str, dict[str, float]] = {}
    for key, value in values.items():
        group, _, name = key.partition(".")
        changes.setdefault(group, {})[name] = value
    for group, fields_ in changes.items():
        kwargs[group] = dataclasses.replace(kwargs[group], **fields_)
    return kwargs


@dataclass(frozen=True)
class Simulated:
    """What the model did on one measurement: forward speed (cm/s), mean pitch (deg), a fall."""

    speed: float
    pitch: float
    fell: bool


class _ConstantPhasesRecordingPitch:
    """Batch "policy": constant phases per candidate; keeps the body pitch it is shown."""

    def __init__(self, phases: Sequence[Sequence[float]]) -> None:
        self.phases = np.asarray(phases, dtype=np.float32).reshape(-1, 4)
        self.pitch: list[np.ndarray] = []

    def __call__(self, observations: np.ndarray) -> np.ndarray:
        self.pitch.append(np.asarray(observations)[:, PITCH].copy())
        return self.phases


def simulate(
    env_kwargs: Mapping[str, Any],
    measurements: Sequence[Measurement],
    seconds: float,
    seed: int = 0,
    workers: int = 0,
) -> list[Simulated]:
    """Each measurement's gait on its body at its CPG frequency for ``seconds`` of sim time.

    The speed is the distance covered over the whole ``seconds`` (a robot that falls stops
    there), the pitch the mean of the cycle-averaged pitch after the first cycle.
    """
    results: list[Simulated | None] = [None] * len(measurements)
    for f in sorted({m.f for m in measurements}):
        index = [i for i, m in enumerate(measurements) if m.f == f]
        kwargs = {**env_kwargs, "cpg": dataclasses.replace(env_kwargs["cpg"], f=f)}
        steps = max(1, round(seconds * f))
        policy = _ConstantPhasesRecordingPitch([measurements[i].phases for i in index])
        with CandidateEvaluator(kwargs, steps, 1.0, workers, seed) as evaluator:
            evaluations = evaluator.evaluate(policy, [measurements[i].morphology for i in index])
        pitch = np.stack(policy.pitch)  # (steps seen, candidates); row 0 is the reset state
        for column, (i, e) in enumerate(zip(index, evaluations, strict=True)):
            seen = pitch[1 : e.steps, column] if e.steps > 1 else pitch[:1, column]
            results[i] = Simulated(
                speed=100.0 * e.distance / (steps / f),
                pitch=math.degrees(float(seen.mean())),
                fell=e.fell,
            )
    return results  # type: ignore[return-value]


def residuals(
    measurements: Sequence[Measurement],
    simulated: Sequence[Simulated],
    speed_floor: float,
    pitch_scale: float,
) -> np.ndarray:
    """Weighted residuals: per measurement its speed error relative to max(|measured|,
    ``speed_floor``), and, where a pitch was measured, the pitch error over ``pitch_scale``."""
    values = []
    for m, s in zip(measurements, simulated, strict=True):
        w = math.sqrt(m.weight)
        values.append(w * (s.speed - m.speed) / max(abs(m.speed), speed_floor))
        if m.pitch is not None:
            values.append(w * (s.pitch - m.pitch) / pitch_scale)
    return np.asarray(values)


def loss(
    measurements: Sequence[Measurement],
    simulated: Sequence[Simulated],
    speed_floor: float,
    pitch_scale: float,
) -> float:
    """Weighted mean squared residual (:func:`residuals`); 0 is a perfect fit."""
    total = sum(m.weight * (1 + (m.pitch is not None)) for m in measurements)
    r = residuals(measurements, simulated, speed_floor, pitch_scale)
    return float(np.sum(r**2) / total)


@dataclass(frozen=True)
class CalibrationResult:
    """The fitted values, their loss and simulations, and the start model's for comparison."""

    values: dict[str, float]
    loss: float
    simulated: tuple[Simulated, ...]
    start_values: dict[str, float]
    start_loss: float
    start_simulated: tuple[Simulated, ...]
    trials: int


def _sampler(name: str, seed: int) -> optuna.samplers.BaseSampler:
    if name == "gp":
        return optuna.samplers.GPSampler(seed=seed)
    if name == "random":
        return optuna.samplers.RandomSampler(seed=seed)
    return optuna.samplers.TPESampler(seed=seed)


@dataclass
class Calibration:
    """One fit: the settings, the start model (``gym.make`` kwargs of the CPG env) and target.

    :meth:`run` fits and writes the run folder; the start model's values of the declared
    parameters are also simulated, so the folder shows what the fit changed.
    """

    settings: CalibrationSettings
    env_kwargs: Mapping[str, Any]
    target: CalibrationTarget

    def __post_init__(self) -> None:
        for m in self.target.measurements:
            CPGParams(**{**vars(self.env_kwargs["cpg"]), "f": m.f})  # 1/(f dt) whole, or say so

    def evaluate(self, values: Mapping[str, float]) -> tuple[float, list[Simulated]]:
        """Loss and simulations of the model with ``values`` set."""
        s = self.settings
        simulated = simulate(
            apply(self.env_kwargs, values), self.target.measurements, s.seconds, s.seed, s.workers
        )
        return loss(self.target.measurements, simulated, s.speed_floor, s.pitch_scale), simulated

    def start_values(self) -> dict[str, float]:
        """The start model's values of the declared parameters."""
        return {
            key: getattr(self.env_kwargs[key.partition(".")[0]], key.partition(".")[2])
            for key in self.settings.ranges
        }

    def run(self, run_dir: str | Path) -> CalibrationResult:
        """Fit, then write ``optuna.journal``, ``trials.csv``, ``fit.csv`` and
        ``calibrated/fit.yaml`` into ``run_dir``."""
        s, run_dir = self.settings, Path(run_dir)
        run_dir.mkdir(parents=True, exist_ok=True)
        optuna.logging.set_verbosity(optuna.logging.WARNING)
        storage = JournalStorage(JournalFileBackend(str(run_dir / JOURNAL)))
        if any(x.study_name == STUDY for x in storage.get_all_studies()):
            optuna.delete_study(study_name=STUDY, storage=storage)
        study = optuna.create_study(
            storage=storage, sampler=_sampler(s.sampler, s.seed), study_name=STUDY,
            direction="minimize",
        )  # fmt: skip
        study.set_user_attr("target", self.target.name)
        space = s.distributions()
        start = self.start_values()
        start_loss, start_simulated = self.evaluate(start)
        rows, best = [], (math.inf, {}, [])
        started = time.monotonic()
        for _ in range(s.trials):
            if rows and s.timeout is not None and time.monotonic() - started > s.timeout:
                break
            trial = study.ask(space)
            value, simulated = self.evaluate(trial.params)
            for label, sim in zip(self._labels(), simulated, strict=True):
                trial.set_user_attr(f"speed {label}", sim.speed)
            study.tell(trial, value)
            speeds = {f"speed_{i}": sim.speed for i, sim in enumerate(simulated)}
            rows.append({"trial": trial.number, **trial.params, "loss": value, **speeds})
            if value < best[0]:
                best = (value, dict(trial.params), simulated)
        result = CalibrationResult(
            values=best[1], loss=best[0], simulated=tuple(best[2]), start_values=start,
            start_loss=start_loss, start_simulated=tuple(start_simulated), trials=len(rows),
        )  # fmt: skip
        self._write(run_dir, rows, result)
        return result

    def _labels(self) -> list[str]:
        return [m.label for m in self.target.measurements]

    def _write(self, run_dir: Path, rows: list[dict], result: CalibrationResult) -> None:
        write_table(run_dir / "trials.csv", list(rows[0]), rows)
        fit_rows = [
            {
                "measurement": i, "note": m.label, "f": m.f, "measured_speed": m.speed,
                "start_speed": a.speed, "fitted_speed": b.speed, "measured_pitch": m.pitch,
                "start_pitch": a.pitch, "fitted_pitch": b.pitch, "start_fell": a.fell,
                "fitted_fell": b.fell,
            }
            for i, (m, a, b) in enumerate(
                zip(self.target.measurements, result.start_simulated, result.simulated, strict=True)
            )
        ]  # fmt: skip
        write_table(run_dir / "fit.csv", list(fit_rows[0]), fit_rows)
        atomic_write(run_dir / CALIBRATED, calibrated_config(self, result))


def calibrated_config(calibration: Calibration, result: CalibrationResult) -> str:
    """The fitted values as a config of the ``calibrated`` group (YAML text).

    It is a ``_global_`` package that sets every fitted key in its own group
    (``sim.lateral_friction`` lands in ``sim``), so one choice ``calibrated=<name>`` carries the
    whole fit; the apps list the group after robot, cpg and sim, so the fit wins over them. It
    also sets ``sim.substeps`` to the physics step the fit was made at: fitted values make up for
    the model's error at that step, and the distances change with it.
    """
    s, sim = calibration.settings, calibration.env_kwargs["sim"]
    groups: dict[str, dict[str, float]] = {"sim": {"substeps": sim.substeps}}
    for key, value in result.values.items():
        group, _, name = key.partition(".")
        groups.setdefault(group, {})[name] = value
    header = [
        "# @package _global_",
        f"# Fitted by cpgquad-calibrate to target {calibration.target.name!r} "
        f"({len(calibration.target.measurements)} measurements),",
        f"# {result.trials} {s.sampler} trials,"
        f" seed {s.seed}, {s.seconds} s simulated per measurement. Loss {result.loss:.4g} "
        f"(start model {result.start_loss:.4g}).",
        "# Start values: " + ", ".join(f"{k} = {v:.4g}" for k, v in result.start_values.items()),
        f"# Fitted at the physics step 1/{round(1 / sim.physics_dt)} s"
        f" (sim.substeps = {sim.substeps}, set below): the fit holds there",
        "# Use: cpgquad-gaits --config-dir <this run folder> calibrated=fit",
    ]
    body = groups
    return "\n".join(header) + "\n" + yaml.safe_dump(body, sort_keys=False)

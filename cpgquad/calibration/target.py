"""What a real robot did: measured gait speeds (and optionally body pitch) to calibrate against.

A target file is YAML with a ``name`` and a list of ``measurements``; each measurement is one
gait on one body at one CPG frequency::

    name: my_robot
    measurements:
      - {gait: trot, f: 4.0, speed: 5.2, morphology: {hind_leg_length: 1.1}, note: "3 runs"}
      - {phases: [0.0, 3.1416, 1.5708, -1.5708], f: 4.0, speed: 3.0, pitch: 2.5}

``gait`` is a classical gait name or ``phases`` four phases in rad (FL, FR, HL, HR), ``f`` in
Hz, ``speed`` the forward speed in cm/s, ``pitch`` (optional) the mean body pitch in degrees
(rotation about the body's left axis, nose down positive, as PyBullet's Euler pitch),
``morphology`` the scale factors that are not 1, ``weight`` (default 1) the measurement's share
of the loss. ``conf/calibration/paper_robot.yaml`` is the paper's physical robot (§VI).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from cpgquad.errors import ConfigError, require_finite
from cpgquad.gaits.classical import classical_gait
from cpgquad.morphology import MORPHOLOGY_FIELDS, Morphology

TARGET_DIR = Path(__file__).resolve().parents[1] / "conf" / "calibration"
"""Where the shipped target files live (``target=<name>`` finds ``<name>.yaml`` here)."""
MEASUREMENT_KEYS = ("gait", "phases", "f", "speed", "pitch", "morphology", "weight", "note")


@dataclass(frozen=True)
class Measurement:
    """One measured gait: phases (rad), body, CPG frequency (Hz), speed (cm/s), pitch (deg)."""

    label: str
    phases: tuple[float, float, float, float]
    morphology: Morphology
    f: float
    speed: float
    pitch: float | None = None
    weight: float = 1.0

    @classmethod
    def from_mapping(cls, index: int, values: Mapping[str, Any]) -> Measurement:
        """A measurement from one entry of a target file; errors name the entry and key."""
        where = f"measurements[{index}]"
        if not isinstance(values, Mapping):
            raise ConfigError(f"{where} = {values!r} must be a mapping of {list(MEASUREMENT_KEYS)}")
        unknown = sorted(set(values) - set(MEASUREMENT_KEYS))
        if unknown:
            raise ConfigError(f"{where}: unknown keys {unknown}; allowed: {list(MEASUREMENT_KEYS)}")
        if ("gait" in values) == ("phases" in values):
            raise ConfigError(f"{where}: give exactly one of gait (walk | pace | trot) or phases")
        if "gait" in values:
            phases = classical_gait(values["gait"])
        else:
            phases = np.asarray(_numbers(f"{where}.phases", values["phases"]), dtype=float)
            if phases.shape != (4,):
                raise ConfigError(f"{where}.phases = {values['phases']!r} must be 4 angles (rad)")
        factors = values.get("morphology") or {}
        if not isinstance(factors, Mapping) or set(factors) - set(MORPHOLOGY_FIELDS):
            raise ConfigError(
                f"{where}.morphology = {factors!r} must map scale factors of "
                f"{list(MORPHOLOGY_FIELDS)} to numbers"
            )
        for key in ("f", "speed"):
            if key not in values:
                raise ConfigError(f"{where}: {key} is missing (f in Hz, speed in cm/s)")
        f = require_finite(f"{where}.f", values["f"])
        if f <= 0:
            raise ConfigError(f"{where}.f = {f!r} must be a CPG frequency > 0 Hz")
        weight = require_finite(f"{where}.weight", values.get("weight", 1.0))
        if weight <= 0:
            raise ConfigError(f"{where}.weight = {weight!r} must be > 0")
        pitch = values.get("pitch")
        body = {k: require_finite(f"{where}.morphology.{k}", v) for k, v in factors.items()}
        return cls(
            label=str(values.get("note") or f"{values.get('gait', 'phases')} {index}"),
            phases=tuple(float(p) for p in phases),  # type: ignore[arg-type]
            morphology=Morphology(**body),
            f=f,
            speed=require_finite(f"{where}.speed", values["speed"]),
            pitch=None if pitch is None else require_finite(f"{where}.pitch", pitch),
            weight=weight,
        )


@dataclass(frozen=True)
class CalibrationTarget:
    """A named set of measurements of one real robot."""

    name: str
    measurements: tuple[Measurement, ...]

    @classmethod
    def load(cls, target: str | Path) -> CalibrationTarget:
        """The target file ``target``: a path to a YAML file, or the name of a shipped one."""
        path = Path(target).expanduser()
        if not path.is_file():
            path = TARGET_DIR / f"{target}.yaml"
        if not path.is_file():
            shipped = sorted(p.stem for p in TARGET_DIR.glob("*.yaml"))
            raise ConfigError(
                f"target = {str(target)!r} is neither a YAML file nor a shipped target {shipped}"
            )
        try:
            data = yaml.safe_load(path.read_text())
        except yaml.YAMLError as err:
            raise ConfigError(f"target = {str(path)!r} is not valid YAML: {err}") from None
        if not isinstance(data, Mapping) or not data.get("measurements"):
            raise ConfigError(f"target = {str(path)!r} needs a non-empty list 'measurements'")
        entries = data["measurements"]
        if not isinstance(entries, list):
            raise ConfigError(f"target = {str(path)!r}: measurements must be a list")
        return cls(
            name=str(data.get("name", path.stem)),
            measurements=tuple(Measurement.from_mapping(i, m) for i, m in enumerate(entries)),
        )


def _numbers(key: str, values: Any) -> list[float]:
    if not isinstance(values, (list, tuple)):
        raise ConfigError(f"{key} = {values!r} must be a list of numbers")
    return [require_finite(key, v) for v in values]

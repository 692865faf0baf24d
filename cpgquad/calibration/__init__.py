"""Calibration to a real robot: fit declared model parameters to measured gait speeds.

:mod:`~cpgquad.calibration.target` reads what the robot did (a YAML target file);
:mod:`~cpgquad.calibration.fit` simulates it under trial parameters, fits them with Optuna and
writes the result as a robot config (``cpgquad-calibrate``).
"""

from cpgquad.calibration.fit import (
    CALIBRATED,
    Calibration,
    CalibrationResult,
    CalibrationSettings,
    ParameterRange,
    Simulated,
    apply,
    loss,
    simulate,
)
from cpgquad.calibration.target import CalibrationTarget, Measurement

__all__ = [
    "CALIBRATED",
    "Calibration",
    "CalibrationResult",
    "CalibrationSettings",
    "CalibrationTarget",
    "Measurement",
    "ParameterRange",
    "Simulated",
    "apply",
    "loss",
    "simulate",
]

"""Hydra schema of ``cpgquad-export`` (``conf/export.yaml``, group ``conf/hardware/``)."""

from __future__ import annotations

from dataclasses import dataclass

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING

from cpgquad.config import RobotConfig
from cpgquad.export.calibration import HardwareCalibration
from cpgquad.export.sketch import ExportMode


@dataclass
class ExportConfig:
    """``source`` (gait.json or run folder), ``mode``, ``out`` folder, sketch ``name``."""

    source: str = MISSING
    mode: ExportMode = ExportMode.playback
    out: str = "arduino"
    name: str | None = None  # null: the gait's name
    hardware: HardwareCalibration = MISSING
    robot: RobotConfig = MISSING  # type: ignore[valid-type]


def register_export_configs() -> None:
    """Put the export and hardware schemas in Hydra's ConfigStore."""
    store = ConfigStore.instance()
    store.store(name="export_schema", node=ExportConfig)
    store.store(group="hardware", name="hardware_schema", node=HardwareCalibration)

"""Every Hydra schema of the apps, derived from the library's dataclasses, and their registration.

The library keeps each component's settings in a plain dataclass beside the component, with its
defaults and checks (:class:`~cpgquad.RobotSpec`, :class:`~cpgquad.CPGParams`,
:class:`~cpgquad.envs.SimParams`, :class:`~cpgquad.Morphology`, the agents' ``SACConfig``, each
searcher's options, :class:`~cpgquad.coopt.LoggerConfig`, the experiments' settings). Here they
become Hydra structured configs: frozen ones as mutable copies (:func:`mutable_schema`), the
searchers' from the registry, the apps' roots as the shared groups plus the experiment's keys.
So a new field is one edit of the library dataclass, and a new searcher needs nothing here.
Hydra checks types while composing; the library dataclasses check values when the factories of
:mod:`cpgquad.config.factories` build them, before any work starts.
"""

from __future__ import annotations

import dataclasses
import typing
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING

from cpgquad.agents import DualSACConfig, SACConfig
from cpgquad.calibration import CalibrationSettings
from cpgquad.coopt import CoOptSettings, LoggerConfig
from cpgquad.cpg import CPGParams
from cpgquad.envs import SimParams
from cpgquad.export import ExportMode, HardwareCalibration
from cpgquad.gaits.experiment import GaitsSettings
from cpgquad.morphology import DEFAULT_SCALE_RANGE, MORPHOLOGY_FIELDS, Morphology, RobotSpec
from cpgquad.search import searchers
from cpgquad.training import TrainSettings

FieldSpec = tuple[str, Any, Any]
"""``(name, type, dataclasses.field(...))`` as :func:`dataclasses.make_dataclass` takes it."""


def mutable_schema(
    cls: type,
    name: str,
    exclude: Sequence[str] = (),
    extra: Sequence[FieldSpec] = (),
    first: Sequence[FieldSpec] = (),
    bases: tuple[type, ...] = (),
) -> type:
    """A plain dataclass with the fields, types and defaults of ``cls`` (none of its checks).

    ``first`` fields come before those of ``cls``, ``extra`` ones after; fields of ``bases``
    come first of all.
    """
    hints = typing.get_type_hints(cls)
    specs = []
    for f in dataclasses.fields(cls):
        if f.name in exclude:
            continue
        default = (
            field(default_factory=f.default_factory)
            if f.default_factory is not dataclasses.MISSING
            else field(default=f.default)
        )
        specs.append((f.name, hints[f.name], default))
    return dataclasses.make_dataclass(name, [*first, *specs, *extra], bases=bases)


RobotConfig = mutable_schema(RobotSpec, "RobotConfig")
CPGConfig = mutable_schema(CPGParams, "CPGConfig")
SimConfig = mutable_schema(SimParams, "SimConfig")
MorphologyConfig = mutable_schema(
    Morphology,
    "MorphologyConfig",
    exclude=("bounds",),
    extra=[
        (
            "bounds",
            dict[str, list[float]],
            field(
                default_factory=lambda: {n: list(DEFAULT_SCALE_RANGE) for n in MORPHOLOGY_FIELDS}
            ),
        )
    ],
)


@dataclass
class AppGroups:
    """Root-schema fields of every app: the shared groups its defaults list fills in."""

    robot: Any = MISSING
    cpg: Any = MISSING
    sim: Any = MISSING
    env: Any = MISSING
    morphology: Any = MISSING


ENV_KINDS = ("cpg", "vanilla")


@dataclass
class EnvConfig:
    """Which env: ``cpg`` (phases, one CPG cycle per step) or ``vanilla`` (joint targets)."""

    kind: str = "cpg"
    max_episode_steps: int | None = None  # null: 1000 RL steps (x N mini-steps if vanilla)


def _group(name: str) -> FieldSpec:
    return (name, Any, field(default=MISSING))


CoOptConfig = mutable_schema(
    CoOptSettings,
    "CoOptConfig",
    first=[_group("agent"), _group("optimizer"), _group("logger")],
    extra=[("resume", str | None, field(default=None))],  # a run folder to continue
    bases=(AppGroups,),
)
"""Root of ``coopt.yaml``: the shared groups, agent, optimizer, logger and the run's keys."""
TrainConfig = mutable_schema(
    TrainSettings, "TrainConfig", first=[_group("agent"), _group("logger")], bases=(AppGroups,)
)
"""Root of ``train.yaml``: the shared groups, the agent, the logger, and the run's own keys."""
GaitsConfig = mutable_schema(
    GaitsSettings, "GaitsConfig", first=[_group("logger")], bases=(AppGroups,)
)
"""Root of ``gaits.yaml``: the shared groups, the logger, and the run's own keys."""
CalibrateConfig = mutable_schema(CalibrationSettings, "CalibrateConfig", bases=(AppGroups,))
"""Root of ``calibrate.yaml``: the shared groups (the start model) and the fit's keys."""


@dataclass
class ExportConfig:
    """Root of ``export.yaml``: ``source`` (gait.json or run folder), ``mode``, ``out`` folder,
    sketch ``name``, and the hardware, robot and logger groups."""

    source: str = MISSING
    mode: ExportMode = ExportMode.playback
    out: str = "arduino"
    name: str | None = None  # null: the gait's name
    hardware: HardwareCalibration = MISSING
    robot: RobotConfig = MISSING  # type: ignore[valid-type]
    logger: LoggerConfig = MISSING


def optimizer_schemas() -> dict[str, type]:
    """Each registered searcher's schema: ``name`` and the fields of its options dataclass."""
    return {
        name: mutable_schema(
            searcher.config_class,
            searcher.config_class.__name__,
            first=[("name", str, field(default=name))],
        )
        for name, searcher in searchers().items()
    }


def register_all() -> None:
    """Put every schema in Hydra's ConfigStore (the YAML files in conf/ extend them).

    Idempotent; every app calls it before Hydra composes its config.
    """
    store = ConfigStore.instance()
    groups: list[tuple[str | None, str, Any]] = [
        ("robot", "robot_schema", RobotConfig),
        ("cpg", "cpg_schema", CPGConfig),
        ("sim", "sim_schema", SimConfig),
        ("env", "env_schema", EnvConfig),
        ("morphology", "morphology_schema", MorphologyConfig),
        ("agent", "sac_schema", SACConfig),
        ("agent", "dual_sac_schema", DualSACConfig),
        ("logger", "logger_schema", LoggerConfig),
        ("hardware", "hardware_schema", HardwareCalibration),
        *(("optimizer", f"{n}_schema", s) for n, s in optimizer_schemas().items()),
        (None, "coopt_schema", CoOptConfig),
        (None, "train_schema", TrainConfig),
        (None, "gaits_schema", GaitsConfig),
        (None, "calibrate_schema", CalibrateConfig),
        (None, "export_schema", ExportConfig),
    ]
    for group, name, node in groups:
        store.store(group=group, name=name, node=node)

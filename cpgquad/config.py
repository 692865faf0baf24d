"""Hydra structured configs of the shared groups (robot, cpg, sim, env, morphology).

The schemas are derived from the library's own frozen dataclasses (:class:`RobotSpec`,
:class:`CPGParams`, :class:`SimParams`, :class:`Morphology`), so a field added there is a
config key here; Hydra checks types while composing and the dataclasses check values when
:func:`env_kwargs_from_config` builds them, before any simulation starts.
"""

from __future__ import annotations

import dataclasses
import typing
from dataclasses import dataclass, field
from typing import Any

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING, DictConfig, OmegaConf

from cpgquad.cpg import CPGParams
from cpgquad.envs.factory import CPG_ENV_ID, PAPER_HORIZON, VANILLA_ENV_ID
from cpgquad.envs.sim_params import SimParams
from cpgquad.morphology import (
    DEFAULT_SCALE_RANGE,
    MORPHOLOGY_FIELDS,
    Morphology,
    MorphologyBounds,
    RobotSpec,
)

ENV_KINDS = {"cpg": CPG_ENV_ID, "vanilla": VANILLA_ENV_ID}


def mutable_schema(cls: type, name: str, exclude: tuple[str, ...] = (), extra=()) -> type:
    """A plain (non-frozen) dataclass with the fields, types and defaults of ``cls``."""
    hints = typing.get_type_hints(cls)
    specs = [
        (f.name, hints[f.name], field(default=f.default))
        for f in dataclasses.fields(cls)
        if f.name not in exclude
    ]
    return dataclasses.make_dataclass(name, [*specs, *extra])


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


@dataclass
class EnvConfig:
    """Which env: ``cpg`` (phases, one CPG cycle per step) or ``vanilla`` (joint targets)."""

    kind: str = "cpg"
    max_episode_steps: int | None = None  # null: 1000 RL steps (x N physics steps if vanilla)


def register_configs() -> None:
    """Put the schemas in Hydra's ConfigStore (YAML files in conf/ extend them)."""
    store = ConfigStore.instance()
    for group, node in (
        ("robot", RobotConfig),
        ("cpg", CPGConfig),
        ("sim", SimConfig),
        ("env", EnvConfig),
        ("morphology", MorphologyConfig),
    ):
        store.store(group=group, name=f"{group}_schema", node=node)


def _section(cfg: DictConfig, key: str) -> dict:
    return OmegaConf.to_container(cfg[key], resolve=True)  # type: ignore[return-value]


def morphology_from_config(cfg: DictConfig) -> Morphology:
    """The :class:`Morphology` of ``cfg.morphology`` (factors and bounds), validated."""
    section = _section(cfg, "morphology")
    bounds = MorphologyBounds.from_mapping(section.pop("bounds"))
    return Morphology.from_dict(section, bounds=bounds)


def env_kwargs_from_config(cfg: DictConfig) -> tuple[str, dict, int]:
    """``(env id, gym.make kwargs, horizon)`` for a composed config; bad values raise ValueError."""
    kind = cfg.env.kind
    if kind not in ENV_KINDS:
        raise ValueError(f"env.kind = {kind!r} is not allowed; choose one of {sorted(ENV_KINDS)}")
    sim = SimParams(**_section(cfg, "sim"))
    cpg = CPGParams(**_section(cfg, "cpg"))
    morphology = morphology_from_config(cfg)
    kwargs = {
        "morphology": morphology,
        "bounds": morphology.bounds,
        "robot": RobotSpec(**_section(cfg, "robot")),
        "sim": sim,
    }
    horizon = cfg.env.max_episode_steps
    if horizon is not None and horizon <= 0:
        raise ValueError(
            f"env.max_episode_steps = {horizon} must be a positive number of steps or null"
        )
    if kind == "cpg":
        if abs(cpg.dt - sim.dt) > 1e-12:
            raise ValueError(
                f"cpg.dt = {cpg.dt} differs from sim.dt = {sim.dt}; "
                "the CPG runs once per physics step"
            )
        kwargs["cpg"] = cpg
        default_horizon = PAPER_HORIZON
    else:
        default_horizon = PAPER_HORIZON * cpg.steps_per_cycle
    return ENV_KINDS[kind], kwargs, horizon or default_horizon

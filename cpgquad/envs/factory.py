"""Constructors behind the registered env ids (``gym.make`` calls them with its kwargs)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar

from cpgquad.cpg import CPGParams
from cpgquad.envs.cpg_wrapper import CPGActionWrapper
from cpgquad.envs.quadruped import QuadrupedEnv
from cpgquad.envs.sim_params import SimParams
from cpgquad.errors import ConfigError
from cpgquad.morphology import MorphologyBounds, RobotSpec

CPG_ENV_ID = "cpgquad/QuadrupedCPG-v0"
VANILLA_ENV_ID = "cpgquad/Quadruped-v0"
PAPER_HORIZON = 1000
"""RL steps per episode (Table I); the vanilla env gets N times as many physics steps."""

T = TypeVar("T")


def _coerce(cls: type[T], value: T | Mapping[str, Any] | None) -> T:
    if value is None:
        return cls()
    if isinstance(value, cls):
        return value
    if isinstance(value, Mapping):
        return cls(**value)
    raise ConfigError(f"expected a {cls.__name__} or a mapping of its fields, got {value!r}")


def _bounds(value: MorphologyBounds | Mapping | None) -> MorphologyBounds:
    if value is None or isinstance(value, MorphologyBounds):
        return value or MorphologyBounds()
    return MorphologyBounds.from_mapping(value)


def make_vanilla_env(
    morphology=None, robot=None, sim=None, bounds=None, render_mode=None, urdf_dir=None
) -> QuadrupedEnv:
    """The raw env: 4 joint targets per mini-step of ``sim.dt`` (the "vanilla DRL" ablation)."""
    return QuadrupedEnv(
        morphology=morphology,
        robot=_coerce(RobotSpec, robot),
        sim=_coerce(SimParams, sim),
        bounds=_bounds(bounds),
        render_mode=render_mode,
        urdf_dir=urdf_dir,
    )


def make_cpg_env(
    morphology=None, robot=None, sim=None, cpg=None, bounds=None, render_mode=None, urdf_dir=None
) -> CPGActionWrapper:
    """The CPG env: 4 phases per RL step, one CPG cycle of physics steps each (eq 24)."""
    sim = _coerce(SimParams, sim)
    cpg_params = _coerce(CPGParams, {"dt": sim.dt} if cpg is None else cpg)
    env = make_vanilla_env(morphology, robot, sim, bounds, render_mode, urdf_dir)
    return CPGActionWrapper(env, cpg_params)

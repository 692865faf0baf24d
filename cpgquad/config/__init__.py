"""The config layer: Hydra schemas and config -> object factories, above the whole library.

Nothing below this package imports Hydra or OmegaConf. :func:`register_all` stores every schema
(:mod:`cpgquad.config.schemas`, derived from the library's dataclasses); the factories of
:mod:`cpgquad.config.factories` turn a composed config into envs, learners, searchers, trackers
and the experiments the apps run.
"""

from cpgquad.config.factories import (
    env_kwargs_from_config,
    export_from_config,
    make_agent,
    make_calibration,
    make_coopt,
    make_env,
    make_gait_experiment,
    make_searcher,
    make_tracker,
    make_training,
    make_wandb_run,
    morphology_from_config,
    resumed_config,
    urdf_from_config,
)
from cpgquad.config.schemas import AppGroups, mutable_schema, optimizer_schemas, register_all

__all__ = [
    "AppGroups",
    "env_kwargs_from_config",
    "export_from_config",
    "make_agent",
    "make_calibration",
    "make_coopt",
    "make_env",
    "make_gait_experiment",
    "make_searcher",
    "make_tracker",
    "make_training",
    "make_wandb_run",
    "morphology_from_config",
    "mutable_schema",
    "optimizer_schemas",
    "register_all",
    "resumed_config",
    "urdf_from_config",
]

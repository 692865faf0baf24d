"""Gymnasium environments of the quadruped: raw joint targets and the CPG-driven version."""

from cpgquad.envs.cpg_wrapper import CPGActionWrapper
from cpgquad.envs.factory import make_cpg_env, make_env, make_vanilla_env
from cpgquad.envs.quadruped import OBS_DIM, OBS_ENV_DIM, QuadrupedEnv
from cpgquad.envs.sim_params import SimParams

__all__ = [
    "OBS_DIM",
    "OBS_ENV_DIM",
    "CPGActionWrapper",
    "QuadrupedEnv",
    "SimParams",
    "make_cpg_env",
    "make_env",
    "make_vanilla_env",
]

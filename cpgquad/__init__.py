"""cpgquad: co-optimise the body and the CPG gait of a small four-servo quadruped.

Importing the package registers the Gymnasium environments ``cpgquad/QuadrupedCPG-v0``
(action: 4 oscillator phases, one step = one CPG cycle) and ``cpgquad/Quadruped-v0``
(action: 4 joint targets, one step = one physics step). ``cpgquad.DualSAC`` is the
dual-network SAC of the paper (population and individual networks and replay buffers).
"""

import gymnasium as _gym

from cpgquad.agents import DualSAC
from cpgquad.cpg import CPG, CPGParams
from cpgquad.envs.factory import CPG_ENV_ID, PAPER_HORIZON, VANILLA_ENV_ID
from cpgquad.morphology import MORPHOLOGY_FIELDS, Morphology, MorphologyBounds, RobotSpec

__version__ = "0.1.0"

__all__ = [
    "CPG",
    "CPG_ENV_ID",
    "MORPHOLOGY_FIELDS",
    "VANILLA_ENV_ID",
    "CPGParams",
    "DualSAC",
    "Morphology",
    "MorphologyBounds",
    "RobotSpec",
]


def _register_envs() -> None:
    steps_per_cycle = CPGParams().steps_per_cycle
    for env_id, entry_point, horizon in (
        (CPG_ENV_ID, "cpgquad.envs.factory:make_cpg_env", PAPER_HORIZON),
        (VANILLA_ENV_ID, "cpgquad.envs.factory:make_vanilla_env", PAPER_HORIZON * steps_per_cycle),
    ):
        if env_id not in _gym.registry:
            _gym.register(id=env_id, entry_point=entry_point, max_episode_steps=horizon)


_register_envs()

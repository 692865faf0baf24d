"""DualSAC and its policy pieces: the Fig. 4 morphology encoder and the SAC policy using it.

``SACConfig`` / ``DualSACConfig`` are the ``agent`` group's hyperparameters (Table I);
``DualSACConfig().build(env)`` makes the learner. ``DualSAC.load`` and :func:`safe_load` (for
SB3's SAC) load a zip without unpickling anything from it unless told ``trust=True``.
"""

from cpgquad.agents.config import DualSACConfig, SACConfig
from cpgquad.agents.dual_sac import DualSAC
from cpgquad.agents.encoder import MorphologyEncoder
from cpgquad.agents.policies import MorphologyPolicy
from cpgquad.agents.safe_load import ModelFileError, safe_load

__all__ = [
    "DualSAC",
    "DualSACConfig",
    "ModelFileError",
    "MorphologyEncoder",
    "MorphologyPolicy",
    "SACConfig",
    "safe_load",
]

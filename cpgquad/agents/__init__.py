"""DualSAC and its policy pieces: the Fig. 4 morphology encoder and the SAC policy using it."""

from cpgquad.agents.dual_sac import DualSAC
from cpgquad.agents.encoder import MorphologyEncoder
from cpgquad.agents.policies import MorphologyPolicy

__all__ = ["DualSAC", "MorphologyEncoder", "MorphologyPolicy"]

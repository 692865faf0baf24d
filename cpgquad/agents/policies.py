"""SAC policy with the morphology encoder of Fig. 4 in front of actor and critic."""

from __future__ import annotations

from typing import Any

from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from stable_baselines3.sac.policies import SACPolicy

from cpgquad.agents.encoder import MorphologyEncoder


class MorphologyPolicy(SACPolicy):
    """SB3 ``SACPolicy`` whose features extractor is the :class:`MorphologyEncoder`.

    Everything else is SACPolicy's defaults, which are Table I's: ReLU, Adam, ``net_arch``
    [256, 256] for actor and critic, two Q-networks, and a separate encoder for the actor and
    for the critic (``share_features_extractor=False``).
    """

    def __init__(
        self,
        *args: Any,
        features_extractor_class: type[BaseFeaturesExtractor] = MorphologyEncoder,
        **kwargs: Any,
    ) -> None:
        super().__init__(*args, features_extractor_class=features_extractor_class, **kwargs)

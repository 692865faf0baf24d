"""The morphology encoder of Fig. 4: an SB3 features extractor for obs = [e_t, xi] (eq 18)."""

from __future__ import annotations

from collections.abc import Callable

import torch as th
from gymnasium import spaces
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from torch import nn

from cpgquad.errors import ConfigError
from cpgquad.observation import BASE_X, MORPHOLOGY_SLICE

PLANAR_POSITION = (BASE_X, BASE_X + 1)
"""Indices of the base's x and y position: unbounded, they grow with the distance walked."""


class MorphologyEncoder(BaseFeaturesExtractor):
    """Split the observation into e_t and xi, lift xi with one FC layer, concatenate.

    The last ``xi_dim`` entries of the observation are the morphology scale factors xi (eq 18;
    by default as many as :data:`cpgquad.observation.OBSERVATION` has).
    e_t is several times longer than xi, so xi goes through ``Linear(xi_dim, xi_features)`` and
    an activation first; by default ``xi_features`` is half of e_t's length (40 : 20, the paper's
    2 : 1). Features are ``[e_t, act(W xi + b)]``; the MLP of the actor or critic follows.

    ``masked`` entries of e_t (indices into the observation) are set to 0 before anything
    reads them: the buffer keeps the observation whole, the networks do not see those parts.
    The x and y position (:data:`PLANAR_POSITION`) grow without bound as the robot walks, so
    the networks would meet values at evaluation that training never showed them.
    """

    def __init__(
        self,
        observation_space: spaces.Box,
        xi_dim: int = MORPHOLOGY_SLICE.stop - MORPHOLOGY_SLICE.start,
        xi_features: int | None = None,
        activation_fn: type[nn.Module] = nn.ReLU,
        masked: tuple[int, ...] = (),
    ) -> None:
        if not isinstance(observation_space, spaces.Box) or len(observation_space.shape) != 1:
            raise ConfigError(
                f"MorphologyEncoder needs a 1-D Box observation, got {observation_space}"
            )
        obs_dim = int(observation_space.shape[0])
        if not 0 < xi_dim < obs_dim:
            raise ConfigError(
                f"xi_dim={xi_dim} must be in (0, {obs_dim}) for a {obs_dim}-D observation"
            )
        e_dim = obs_dim - xi_dim
        if any(not 0 <= i < e_dim for i in masked):
            raise ConfigError(f"masked = {list(masked)}: indices must lie in e_t, [0, {e_dim})")
        xi_features = e_dim // 2 if xi_features is None else xi_features
        if xi_features <= 0:
            raise ConfigError(f"xi_features={xi_features} must be positive")
        super().__init__(observation_space, features_dim=e_dim + xi_features)
        self.e_dim = e_dim
        self.xi_net = nn.Sequential(nn.Linear(xi_dim, xi_features), activation_fn())
        keep = th.ones(e_dim)
        keep[list(masked)] = 0.0
        self.register_buffer("keep", keep, persistent=False)
        self.masked = tuple(masked)

    def forward_with(
        self, observations: th.Tensor, xi_net: Callable[[th.Tensor], th.Tensor]
    ) -> th.Tensor:
        """Features of ``observations`` (any leading dims) with ``xi_net`` standing in for the FC.

        The twin (batched) update of DualSAC passes a stacked version of ``xi_net`` here.
        """
        e_t, xi = observations[..., : self.e_dim], observations[..., self.e_dim :]
        if self.masked:
            e_t = e_t * self.keep
        return th.cat([e_t, xi_net(xi)], dim=-1)

    def forward(self, observations: th.Tensor) -> th.Tensor:
        return self.forward_with(observations, self.xi_net)

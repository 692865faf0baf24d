"""Two same-shaped SB3 SAC policies trained in one batched pass, weights stacked on a new axis.

DualSAC trains the population and the individual networks, which have the same architecture,
on two different batches at every gradient step. :class:`TwinParameters` stores each
parameter of K same-shaped modules as one (K, *shape) leaf tensor and turns the modules' own
parameters into views of its rows. Training runs on the leaves: every pair of matrix products
becomes one ``torch.baddbmm``, gradients land in one tensor per parameter, and one Adam over
the leaves equals one Adam per network (Adam is elementwise). Everything else (``predict``,
``state_dict``/``load_state_dict``, SB3 save/load) keeps using the SB3 modules, which read and
write the same memory.

Tensors here carry the stacked index first: observations (K, B, obs_dim), actions (K, B, A).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from functools import partial

import torch as th
from stable_baselines3.common.policies import ContinuousCritic
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor, FlattenExtractor
from stable_baselines3.sac.policies import LOG_STD_MAX, LOG_STD_MIN, SACPolicy
from torch import nn
from torch.distributions import Normal

from cpgquad.agents.encoder import MorphologyEncoder

Layer = tuple[th.Tensor, th.Tensor] | nn.Module
"""A stacked linear layer (weights transposed (K, in, out), biases (K, 1, out)) or an activation."""

TANH_EPSILON = 1e-6
"""Same as SB3's SquashedDiagGaussianDistribution, so log-probabilities match it."""


class TwinParameters:
    """The parameters of K same-shaped modules, stored as (K, *shape) leaf tensors.

    After construction the k-th module's parameters are views of row k of the leaves, so
    in-place updates of the leaves (optimizer steps, Polyak averaging) and in-place writes to
    the modules (``load_state_dict``) are seen on both sides. Linear weights are stored
    transposed, (K, in, out), the layout ``baddbmm`` consumes, so that their gradients arrive
    contiguous (a transposed view would cost a strided copy per weight and step). Modules must
    not be moved to another device afterwards (that would replace their parameters).
    """

    def __init__(self, modules: Sequence[nn.Module]) -> None:
        rows = [dict(module.named_parameters()) for module in modules]
        linear_weights = {
            f"{prefix}.weight" if prefix else "weight"
            for prefix, module in modules[0].named_modules()
            if isinstance(module, nn.Linear)
        }
        self._leaf_of: dict[th.Tensor, th.Tensor] = {}  # parameter of modules[0] -> its leaf
        for name, first in rows[0].items():
            transposed = name in linear_weights
            leaf = th.stack([row[name].detach().T if transposed else row[name].detach()
                             for row in rows]).requires_grad_(True)  # fmt: skip
            for k, row in enumerate(rows):
                row[name].data = leaf.data[k].T if transposed else leaf.data[k]
            self._leaf_of[first] = leaf

    def leaves(self) -> list[th.Tensor]:
        """The stacked tensors, for an optimizer or Polyak averaging."""
        return list(self._leaf_of.values())

    def layers(self, net: nn.Module, detach: bool = False) -> list[Layer]:
        """Stacked layers of ``net``, a Linear or Sequential inside the first module.

        Linear layers become (weight, bias) pairs; parameter-free modules (activations) are
        kept as they are, they act elementwise. ``detach`` cuts the gradient to the parameters
        (inputs still get gradients), e.g. for the critic inside the actor loss.
        """
        layers: list[Layer] = []
        for module in net if isinstance(net, nn.Sequential) else [net]:
            if isinstance(module, nn.Linear) and module.bias is not None:
                weight, bias = self._leaf_of[module.weight], self._leaf_of[module.bias]
                if detach:
                    weight, bias = weight.detach(), bias.detach()
                layers.append((weight, bias.unsqueeze(1)))
            elif next(module.parameters(), None) is None:
                layers.append(module)
            else:
                raise TypeError(
                    f"cannot stack {type(module).__name__}: only Linear layers with bias and "
                    "parameter-free activations are supported"
                )
        return layers


def copy_first_half(tensors: Sequence[th.Tensor]) -> None:
    """Rows [K/2:] <- rows [:K/2] of each stacked tensor: the second network <- the first."""
    with th.no_grad():
        for tensor in tensors:
            half = tensor.shape[0] // 2
            tensor[half:] = tensor[:half]


def run(layers: Sequence[Layer], x: th.Tensor) -> th.Tensor:
    """Apply stacked layers to ``x`` of shape (K, B, in)."""
    for layer in layers:
        x = th.baddbmm(layer[1], x, layer[0]) if isinstance(layer, tuple) else layer(x)
    return x


def check_stackable(extractor: BaseFeaturesExtractor) -> None:
    """Raise ``TypeError`` unless the twin update knows how to batch this features extractor."""
    if isinstance(extractor, FlattenExtractor) and len(extractor._observation_space.shape) == 1:
        return
    if not isinstance(extractor, MorphologyEncoder):
        raise TypeError(
            "the twin update supports MorphologyEncoder and FlattenExtractor on 1-D "
            f"observations, not {type(extractor).__name__}"
        )


def squashed_gaussian(
    mean: th.Tensor, log_std: th.Tensor, noise: th.Tensor
) -> tuple[th.Tensor, th.Tensor]:
    """tanh-squashed reparameterised sample and its log-probability (summed over the last axis).

    Same computation as SB3's ``SquashedDiagGaussianDistribution.log_prob_from_params`` with the
    standard-normal ``noise`` given, so that the caller controls the random stream.
    """
    std = log_std.exp()
    gaussian = mean + noise * std
    actions = th.tanh(gaussian)
    log_prob = Normal(mean, std).log_prob(gaussian).sum(dim=-1)
    log_prob = log_prob - th.log(1 - actions**2 + TANH_EPSILON).sum(dim=-1)
    return actions, log_prob


def _features(
    extractor: BaseFeaturesExtractor, params: TwinParameters, detach: bool
) -> Callable[[th.Tensor], th.Tensor]:
    if isinstance(extractor, MorphologyEncoder):
        xi_layers = params.layers(extractor.xi_net, detach)
        return lambda obs: extractor.forward_with(obs.float(), partial(run, xi_layers))
    return lambda obs: obs.float()  # flattening a 1-D observation is the identity


class _TwinCritic:
    """Both networks' ContinuousCritics: per Q-network index, the two copies in one product.

    The n_critics Q-networks are not stacked together too: on CPU the (2 n_critics, B, 256)
    activations fall out of the cache and the elementwise ops become memory-bound.
    """

    def __init__(self, critics: Sequence[ContinuousCritic]) -> None:
        self._first = critics[0]
        check_stackable(self._first.features_extractor)
        self.encoders = TwinParameters([c.features_extractor for c in critics])
        self.q_networks = [
            TwinParameters(list(qs)) for qs in zip(*(c.q_networks for c in critics), strict=True)
        ]

    def leaves(self) -> list[th.Tensor]:
        return [leaf for twin in (self.encoders, *self.q_networks) for leaf in twin.leaves()]

    def __call__(self, obs: th.Tensor, actions: th.Tensor, detach: bool = False) -> th.Tensor:
        """Q-values of shape (K, n_critics, B, 1)."""
        features = _features(self._first.features_extractor, self.encoders, detach)(obs)
        x = th.cat([features, actions], dim=-1)
        return th.stack(
            [run(twin.layers(q, detach), x)
             for twin, q in zip(self.q_networks, self._first.q_networks, strict=True)],
            dim=1,
        )  # fmt: skip


class TwinSAC:
    """The actor, critic and critic target of two SB3 SAC policies, stacked (first, second)."""

    def __init__(self, first: SACPolicy, second: SACPolicy) -> None:
        if first.share_features_extractor or second.share_features_extractor:
            raise ValueError("the twin update needs share_features_extractor=False")
        self._actor = first.actor
        check_stackable(self._actor.features_extractor)
        self.actor = TwinParameters([first.actor, second.actor])
        self.critic = _TwinCritic([first.critic, second.critic])
        self.critic_target = _TwinCritic([first.critic_target, second.critic_target])

    def action_log_prob(self, obs: th.Tensor, noise: th.Tensor) -> tuple[th.Tensor, th.Tensor]:
        """Squashed actions (K, B, A) and log-probabilities (K, B), as ``Actor.action_log_prob``."""
        actor = self._actor
        features = _features(actor.features_extractor, self.actor, detach=False)(obs)
        latent = run(self.actor.layers(actor.latent_pi), features)
        mean = run(self.actor.layers(actor.mu), latent)
        log_std = run(self.actor.layers(actor.log_std), latent)  # type: ignore[arg-type]
        return squashed_gaussian(mean, th.clamp(log_std, LOG_STD_MIN, LOG_STD_MAX), noise)

    def leaves(self) -> list[th.Tensor]:
        return self.actor.leaves() + self.critic.leaves() + self.critic_target.leaves()

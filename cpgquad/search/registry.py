"""Searchers by the name the ``optimizer`` config group gives them."""

from __future__ import annotations

from dataclasses import dataclass

from hydra.core.config_store import ConfigStore
from omegaconf import DictConfig, OmegaConf

from cpgquad.morphology import MorphologyBounds
from cpgquad.search.base import MorphologySearcher
from cpgquad.search.bo import BayesianSearcher


@dataclass
class BOConfig:
    """GP-UCB (eq 31): Table I's 30 random + 30 BO steps per outer iteration."""

    name: str = "bo"
    random_steps: int = 30
    bo_steps: int = 30
    beta: float = 2.576**2  # kappa = beta^(1/2) = 2.576, bayes_opt's default
    batch_size: int = 2  # BO points proposed together, evaluated in parallel (constant liar)


SEARCHERS: dict[str, tuple[type, type[MorphologySearcher]]] = {
    "bo": (BOConfig, BayesianSearcher),
}


def register_optimizer_configs() -> None:
    """Put each searcher's schema in Hydra's ConfigStore (group ``optimizer``)."""
    for name, (schema, _) in SEARCHERS.items():
        ConfigStore.instance().store(group="optimizer", name=f"{name}_schema", node=schema)


def make_searcher(
    cfg: DictConfig | dict, bounds: MorphologyBounds, seed: int
) -> MorphologySearcher:
    """The searcher ``cfg.name`` with the rest of ``cfg`` as its keyword arguments."""
    options = (
        OmegaConf.to_container(cfg, resolve=True) if isinstance(cfg, DictConfig) else dict(cfg)
    )
    name = options.pop("name", None)
    if name not in SEARCHERS:
        raise ValueError(
            f"optimizer {name!r} is not known; allowed: {', '.join(sorted(SEARCHERS))}"
        )
    return SEARCHERS[name][1](bounds, seed, **options)

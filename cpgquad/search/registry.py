"""Searchers by the name the ``optimizer`` config group gives them."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

from hydra.core.config_store import ConfigStore
from omegaconf import DictConfig, OmegaConf

from cpgquad.morphology import MorphologyBounds
from cpgquad.search.base import MorphologySearcher
from cpgquad.search.bo import BayesianSearcher
from cpgquad.search.coadapt import CoadaptSearcher
from cpgquad.search.pso import ACCELERATION, INERTIA, VELOCITY_CLAMP
from cpgquad.search.pso_search import PSOSearcher
from cpgquad.search.uniform import UniformSearcher


@dataclass
class BOConfig:
    """GP-UCB (eq 31): Table I's 30 random + 30 BO steps per outer iteration."""

    name: str = "bo"
    random_steps: int = 30
    bo_steps: int = 30
    beta: float = 2.576**2  # kappa = beta^(1/2) = 2.576, bayes_opt's default
    batch_size: int = 2  # BO points proposed together, evaluated in parallel (constant liar)


@dataclass
class UniformConfig:
    """One uniform draw per outer iteration, never evaluated (the paper's lower bound)."""

    name: str = "uniform"


@dataclass
class PSOConfig:
    """PSO with pi_pop rollouts as fitness; 30 x 2 = BO's 60 rollouts per outer iteration."""

    name: str = "pso"
    particles: int = 30
    generations: int = 2
    w: float = INERTIA  # Clerc & Kennedy's constriction constants
    c1: float = ACCELERATION
    c2: float = ACCELERATION
    velocity_clamp: float = VELOCITY_CLAMP  # vmax = half of each factor's range


@dataclass
class CoadaptConfig(PSOConfig):
    """PSO on the population critic (Luck et al.); see cpgquad/conf/optimizer/coadapt.yaml."""

    name: str = "coadapt"
    particles: int = 100
    generations: int = 30
    start_states: int = 32


SEARCHERS: dict[str, tuple[type, type[MorphologySearcher]]] = {
    "bo": (BOConfig, BayesianSearcher),
    "uniform": (UniformConfig, UniformSearcher),
    "pso": (PSOConfig, PSOSearcher),
    "coadapt": (CoadaptConfig, CoadaptSearcher),
}


def register_optimizer_configs() -> None:
    """Put each searcher's schema in Hydra's ConfigStore (group ``optimizer``)."""
    for name, (schema, _) in SEARCHERS.items():
        ConfigStore.instance().store(group="optimizer", name=f"{name}_schema", node=schema)


def make_searcher(
    cfg: DictConfig | dict,
    bounds: MorphologyBounds,
    seed: int,
    run_dir: str | Path | None = None,
) -> MorphologySearcher:
    """The searcher ``cfg.name`` with the rest of ``cfg`` as its keyword arguments.

    With ``run_dir`` the searcher keeps its records (Optuna studies) in that run folder.
    """
    options = (
        OmegaConf.to_container(cfg, resolve=True) if isinstance(cfg, DictConfig) else dict(cfg)
    )
    name = options.pop("name", None)
    if name not in SEARCHERS:
        raise ValueError(
            f"optimizer {name!r} is not known; allowed: {', '.join(sorted(SEARCHERS))}"
        )
    schema, searcher_class = SEARCHERS[name]
    allowed = [f.name for f in dataclasses.fields(schema) if f.name != "name"]
    unknown = sorted(set(options) - set(allowed))
    if unknown:
        raise ValueError(
            f"optimizer {name!r} has no option {', '.join(unknown)}; "
            f"allowed: {', '.join(allowed) or 'none'}"
        )
    searcher = searcher_class(bounds, seed, **options)
    if run_dir is not None:
        searcher.bind(run_dir)
    return searcher

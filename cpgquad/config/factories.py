"""From a composed config to the library's objects: the only code that reads a ``DictConfig``.

Each function checks what it builds before any work starts (the library dataclasses raise
:class:`~cpgquad.errors.ConfigError` naming the key), so an app is: compose, call one of these,
run what it returns, report.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, TypeVar

import gymnasium as gym
from hydra import compose
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import DictConfig, ListConfig, OmegaConf

from cpgquad.agents import DualSACConfig, SACConfig
from cpgquad.atomic import atomic_write
from cpgquad.calibration import Calibration, CalibrationSettings, CalibrationTarget
from cpgquad.config.schemas import ENV_KINDS
from cpgquad.coopt import CoOptimization, CoOptSettings, NullTracker, RunFolder
from cpgquad.coopt.tracking import LoggerConfig, TensorBoardTracker, WandbRun, WandbTracker
from cpgquad.cpg import CPGParams
from cpgquad.envs import CPG_ENV_ID, PAPER_HORIZON, VANILLA_ENV_ID, SimParams
from cpgquad.errors import ConfigError
from cpgquad.export import export_sketch, load_gait
from cpgquad.gaits.experiment import GaitExperiment, GaitsSettings
from cpgquad.morphology import Morphology, MorphologyBounds, RobotSpec
from cpgquad.search import MorphologySearcher, create_searcher
from cpgquad.training import Training, TrainSettings
from cpgquad.urdf import write_urdf

T = TypeVar("T")

ENV_IDS = dict(zip(ENV_KINDS, (CPG_ENV_ID, VANILLA_ENV_ID), strict=True))


def plain(value: Any) -> Any:
    """A config node as Python objects: a typed node as its dataclass, others as dict/list."""
    if isinstance(value, DictConfig | ListConfig):
        return OmegaConf.to_object(value)
    return value


def section(cfg: DictConfig, key: str) -> dict:
    """``cfg[key]`` as a plain, resolved dict."""
    return OmegaConf.to_container(cfg[key], resolve=True)  # type: ignore[return-value]


def settings_from_config(cls: type[T], cfg: DictConfig) -> T:
    """The library settings dataclass ``cls`` from the root keys of ``cfg`` (checked by it)."""
    return cls(**{f.name: plain(cfg[f.name]) for f in dataclasses.fields(cls)})  # type: ignore[arg-type]


# ---------------------------------------------------------------------- the body and the env
def morphology_from_config(cfg: DictConfig) -> Morphology:
    """The :class:`Morphology` of ``cfg.morphology`` (factors and bounds), validated."""
    values = section(cfg, "morphology")
    bounds = MorphologyBounds.from_mapping(values.pop("bounds"))
    return Morphology.from_dict(values, bounds=bounds)


def env_kwargs_from_config(cfg: DictConfig) -> tuple[str, dict, int]:
    """``(env id, gym.make kwargs, horizon)`` for a composed config; bad values raise
    :class:`ConfigError`."""
    kind = cfg.env.kind
    if kind not in ENV_IDS:
        raise ConfigError(f"env.kind = {kind!r} is not allowed; choose one of {sorted(ENV_IDS)}")
    sim = SimParams(**section(cfg, "sim"))
    cpg = CPGParams(**section(cfg, "cpg"))
    morphology = morphology_from_config(cfg)
    kwargs = {
        "morphology": morphology,
        "bounds": morphology.bounds,
        "robot": RobotSpec(**section(cfg, "robot")),
        "sim": sim,
    }
    horizon = cfg.env.max_episode_steps
    if horizon is not None and horizon <= 0:
        raise ConfigError(
            f"env.max_episode_steps = {horizon} must be a positive number of steps or null"
        )
    if kind == "cpg":
        if abs(cpg.dt - sim.dt) > 1e-12:
            raise ConfigError(
                f"cpg.dt = {cpg.dt} differs from sim.dt = {sim.dt}; "
                "the CPG runs once per mini-step of sim.dt"
            )
        kwargs["cpg"] = cpg
        default_horizon = PAPER_HORIZON
    else:
        default_horizon = PAPER_HORIZON * cpg.steps_per_cycle
    return ENV_IDS[kind], kwargs, horizon or default_horizon


def make_env(
    cfg: DictConfig,
    render_mode: str | None = None,
    max_episode_steps: int | None = None,
    **overrides: Any,
) -> gym.Env:
    """Build the env a composed config describes (groups robot, cpg, sim, env, morphology).

    ``cfg.env.kind`` is ``cpg`` or ``vanilla``; the horizon is ``max_episode_steps`` if given,
    else ``cfg.env.max_episode_steps`` in that env's steps (null: 1000 RL steps, i.e. 1000 N
    mini-steps for the vanilla env). ``overrides`` replace constructor arguments.
    """
    env_id, kwargs, horizon = env_kwargs_from_config(cfg)
    kwargs.update(overrides)
    return gym.make(
        env_id, max_episode_steps=max_episode_steps or horizon, render_mode=render_mode, **kwargs
    )


# ---------------------------------------------------------------------- learner, searcher, logger
def make_agent(agent: DictConfig, env: gym.Env, **kwargs: Any) -> Any:
    """The learner ``cfg.agent`` describes (DualSAC or SB3 SAC) on ``env``; ``kwargs`` go to
    :meth:`~cpgquad.agents.SACConfig.build` (seed, tensorboard_log, verbose)."""
    config: SACConfig = OmegaConf.to_object(agent)  # type: ignore[assignment]  # validates
    return config.build(env, **kwargs)


def make_searcher(
    optimizer: DictConfig | dict,
    bounds: MorphologyBounds,
    seed: int,
    run_dir: str | Path | None = None,
) -> MorphologySearcher:
    """The searcher ``optimizer.name`` with the rest of ``optimizer`` as its options.

    With ``run_dir`` the searcher keeps its records (Optuna studies) in that run folder.
    """
    options = (
        OmegaConf.to_container(optimizer, resolve=True)
        if isinstance(optimizer, DictConfig)
        else dict(optimizer)
    )
    searcher = create_searcher(options.pop("name", None), bounds, seed, **options)  # type: ignore[union-attr]
    if run_dir is not None:
        searcher.bind(run_dir)
    return searcher


def make_tracker(cfg: DictConfig, run_dir: Path) -> NullTracker:
    """The co-optimisation tracker ``cfg.logger`` asks for (W&B gets the whole resolved config)."""
    logger: LoggerConfig = OmegaConf.to_object(cfg.logger)  # type: ignore[assignment]
    if logger.kind == "tensorboard":
        return TensorBoardTracker(run_dir)
    if logger.kind == "wandb":
        config = OmegaConf.to_container(cfg, resolve=True)
        return WandbTracker(run_dir, config, logger, *_wandb_name_and_group())  # type: ignore[arg-type]
    return NullTracker()


def make_wandb_run(
    cfg: DictConfig, run_dir: Path, job_type: str, logger: LoggerConfig | None = None
) -> WandbRun | None:
    """The W&B run of a ``job_type`` job in ``run_dir`` if ``logger`` (default: ``cfg.logger``)
    is ``wandb``, else None; named and grouped as :func:`make_tracker`'s, with the whole
    resolved config."""
    if logger is None:
        logger = OmegaConf.to_object(cfg.logger)  # type: ignore[assignment]
    if logger.kind != "wandb":  # type: ignore[union-attr]
        return None
    config = OmegaConf.to_container(cfg, resolve=True)
    return WandbRun(run_dir, config, logger, *_wandb_name_and_group(), job_type=job_type)  # type: ignore[arg-type]


def _wandb_name_and_group() -> tuple[str | None, str | None]:
    """The job's overrides as its W&B run name (``optimizer=bo,seed=1``), and the multirun's
    sweep folder as its group; (None, None) outside a Hydra job."""
    if not HydraConfig.initialized():
        return None, None
    hydra = HydraConfig.get()
    name = hydra.job.override_dirname or None
    group = hydra.sweep.dir if hydra.mode == RunMode.MULTIRUN else None
    return name, group


# ---------------------------------------------------------------------- what the apps run
def make_coopt(
    cfg: DictConfig,
    run_dir: str | Path,
    log: Callable[[str], None] | None = None,
    tracker: NullTracker | None = None,
    resume: bool | None = None,
    job_extra: dict | None = None,
) -> CoOptimization:
    """The co-optimisation ``cfg`` (root ``coopt.yaml``) describes, checked, in ``run_dir``.

    Without ``tracker``, the one ``cfg.logger`` asks for is made, once everything else has
    passed its checks. ``resume`` (default: whether ``cfg.resume`` is set) continues the run
    in ``run_dir``; ``job_extra`` goes into a fresh run's ``job.json``.
    """
    settings = settings_from_config(CoOptSettings, cfg)
    agent = OmegaConf.to_object(cfg.agent)
    if not isinstance(agent, DualSACConfig):
        raise ConfigError(
            f"agent={cfg.agent.name} is not allowed here: co-optimisation needs "
            "agent=dual_sac (population and individual networks)"
        )
    _, env_kwargs, _ = env_kwargs_from_config(cfg)
    searcher = make_searcher(cfg.optimizer, env_kwargs["bounds"], settings.seed)
    if "cpg" not in env_kwargs:
        raise ConfigError("env=vanilla is not allowed here: the morphology search needs env=cpg")
    options: dict[str, Any] = {} if log is None else {"log": log}
    resume = bool(cfg.resume) if resume is None else resume
    run = CoOptimization(
        settings,
        env_kwargs,
        agent,
        searcher,
        run_dir,
        resume=resume,
        job_extra=job_extra,
        **options,
    )
    run.tracker = tracker or make_tracker(cfg, Path(run_dir))
    return run


HYDRA_FILES = ("config.yaml", "hydra.yaml", "overrides.yaml")


def hydra_files(run_dir: str | Path) -> dict[str, str]:
    """The texts of the ``.hydra/`` files Hydra wrote for this run (kept in ``job.json``)."""
    folder = Path(run_dir) / ".hydra"
    return {name: (folder / name).read_text() for name in HYDRA_FILES if (folder / name).is_file()}


def restore_hydra_files(run_dir: str | Path) -> None:
    """Put back the ``.hydra/`` files recorded in the run's ``job.json`` (Hydra rewrites them
    at every start, also at a start that is then refused)."""
    try:
        job = RunFolder(run_dir).read_job() or {}
    except ConfigError:
        return
    for name, text in (job.get("hydra") or {}).items():
        if name in HYDRA_FILES:
            atomic_write(Path(run_dir) / ".hydra" / name, text)


def resumed_config(folder: str, overrides: Sequence[str] = ()) -> tuple[DictConfig, Path]:
    """The config a run folder was started with, composed again from its recorded overrides,
    with ``overrides`` (those given with ``resume=``) on top.

    Composing (rather than reading a saved config back) restores the typed schemas. Which new
    values a resume may bring is checked by the run against its ``job.json``
    (:data:`~cpgquad.coopt.RESUME_OVERRIDES`); a folder from before ``job.json`` must compose
    to its saved ``.hydra/config.yaml``, so it never resumes under changed defaults. Needs
    Hydra initialised (as inside an app).
    """
    run_dir = Path(folder).expanduser().resolve()
    hydra_dir = run_dir / ".hydra"
    job = RunFolder(run_dir).read_job() if run_dir.is_dir() else None
    if job is not None and isinstance(job.get("overrides"), list):
        saved = [str(o) for o in job["overrides"]]
    elif (hydra_dir / "overrides.yaml").is_file() and (hydra_dir / "config.yaml").is_file():
        saved = [str(o) for o in OmegaConf.load(hydra_dir / "overrides.yaml")]
    else:
        raise ConfigError(
            f"resume={folder!r} is not a cpgquad-coopt run folder (it needs the job.json or "
            ".hydra/ a run writes at its start); give the folder a run printed at its start"
        )
    saved = [o for o in saved if not o.startswith("resume=")]
    new = [o for o in overrides if not str(o).startswith("resume=")]
    if job is None:
        cfg = compose(config_name="coopt", overrides=[*saved, f"resume={run_dir}"])
        recorded = OmegaConf.to_container(OmegaConf.load(hydra_dir / "config.yaml"), resolve=True)
        now = OmegaConf.to_container(cfg, resolve=True)
        changed = sorted(
            k
            for k in set(recorded) | set(now)  # type: ignore[arg-type]
            if k != "resume" and recorded.get(k) != now.get(k)  # type: ignore[union-attr]
        )
        if changed:
            raise ConfigError(
                f"resume={folder!r}: the configuration differs from the one the run started "
                f"with (keys {changed}); resume with the cpgquad version and configs that "
                "started it"
            )
    return compose(config_name="coopt", overrides=[*saved, *new, f"resume={run_dir}"]), run_dir


def make_training(cfg: DictConfig) -> Training:
    """The training run ``cfg`` (root ``train.yaml``) describes, checked."""
    agent: SACConfig = OmegaConf.to_object(cfg.agent)  # type: ignore[assignment]  # validates
    settings = settings_from_config(TrainSettings, cfg)
    _, env_kwargs, _ = env_kwargs_from_config(cfg)  # checks the env groups before training
    gait_env = env_kwargs if cfg.env.kind == "cpg" else None
    return Training(settings, agent, lambda: make_env(cfg), cfg.env.kind, gait_env)


def make_gait_experiment(cfg: DictConfig) -> GaitExperiment:
    """The gait experiment ``cfg`` (root ``gaits.yaml``) describes, checked."""
    if cfg.env.kind != "cpg":
        raise ConfigError(f"env = {cfg.env.kind!r}: gaits are phase vectors, use env=cpg")
    settings = settings_from_config(GaitsSettings, cfg)
    _, env_kwargs, _ = env_kwargs_from_config(cfg)
    return GaitExperiment(settings, env_kwargs)


def make_calibration(cfg: DictConfig) -> Calibration:
    """The fit ``cfg`` (root ``calibrate.yaml``) describes, checked, with its target loaded."""
    if cfg.env.kind != "cpg":
        raise ConfigError(f"env = {cfg.env.kind!r}: measurements are CPG gaits, use env=cpg")
    settings = settings_from_config(CalibrationSettings, cfg)
    _, env_kwargs, _ = env_kwargs_from_config(cfg)
    return Calibration(settings, env_kwargs, CalibrationTarget.load(settings.target))


def export_from_config(cfg: DictConfig) -> Path:
    """Write the sketch ``cfg`` (root ``export.yaml``) asks for; returns its ``.ino`` path."""
    if OmegaConf.is_missing(cfg, "source"):
        raise ConfigError("source is missing: give source=<gait.json or run folder>")
    return export_sketch(
        load_gait(cfg.source),
        cfg.mode,
        out=Path(cfg.out).expanduser(),
        name=cfg.name,
        calibration=OmegaConf.to_object(cfg.hardware),  # type: ignore[arg-type]
        robot=RobotSpec(**section(cfg, "robot")),
    )


def urdf_from_config(cfg: DictConfig) -> Path:
    """Write the URDF of ``cfg.morphology`` on ``cfg.robot`` into ``cfg.out``; returns its path."""
    return write_urdf(
        morphology_from_config(cfg), RobotSpec(**cfg.robot), Path(cfg.out).expanduser()
    )

"""The gait experiment of ``cpgquad-gaits``: gaits on one morphology (§V-C, Tables II-III, Fig. 8).

Run from the command line, e.g.

cpgquad-gaits mode=classical morphology.front_leg_length=0.9 morphology.hind_leg_length=1.1
cpgquad-gaits mode=pso pso.particles=30 pso.iterations=100 workers=2
cpgquad-gaits mode=policy policy.path=outputs/train/dual_sac_cpg/<date>/model.zip

The Hydra run folder receives:

- ``gaits.csv``: one row per evaluated gait, columns :data:`GAIT_COLUMNS`, scored under the
  evaluation protocol (:class:`~cpgquad.rollouts.EvaluationProtocol`): ``distance`` (m),
  ``energy`` (the paper's sum of |theta|^2 over all mini-steps) and ``return`` (the
  undiscounted sum of rewards) are means over ``seeds`` = ``evaluation_seeds`` rollouts of
  ``steps`` RL steps, reset with seeds 10000, 10001, ... (never the search's or the model's
  training seed), each with its sample sd in ``<name>_sd``; ``fell`` counts the rollouts that
  fell (and stopped early); ``seed`` is the rollout seed of the PSO search and of the contact
  trace and GIFs; ``evaluations`` the rollouts the PSO search ran (0 in the other modes);
- ``contacts.csv``: stance (1) or swing (0) of each leg after every mini-step of
  ``contact_cycles`` cycles per gait, columns :data:`CONTACT_COLUMNS`;
- ``gait.json``: the gait of the run with the largest mean distance
  (:class:`~cpgquad.gaits.GaitRecord`), its protocol means as ``metrics``;
- ``pso_trials.csv`` (mode=pso): every particle's rollout, all reset with ``seed`` (the
  search's own rollouts, one seed each; the gait it returns is then scored like the others),
  rewritten after each generation with ``pso_search.json`` beside it, so that a search stopped
  at any moment continues when run again in the same folder
  (:mod:`cpgquad.gaits.pso_journal`). With ``pso.validation_seeds`` > 0, ``gaits.csv`` has a
  second row, ``pso_validated``: of the search's ``pso.validation_top`` best gaits (each more
  than ``pso.validation_separation`` rad from the others on some leg), the one with the best
  mean over that many validation seeds (20000 on), scored like the others
  (:func:`~cpgquad.gaits.search.keep_by_validation`);
- ``<gait>.gif`` (record=true): ``record_steps * N / record_every`` frames, rendered headless.

In mode=policy a trained model's phases can change every step; its row is the learned gait
(:mod:`cpgquad.gaits.learned`: the circular mean of the policy's phases over
``policy.gait_steps`` steps, reset with the first evaluation seed), scored like any other gait,
as are its contact trace and video; the evaluation seeds must avoid the model's training seed.
"""

from __future__ import annotations

import logging
import math
import time
import zipfile
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import imageio.v2 as imageio

from cpgquad.atomic import write_table
from cpgquad.envs import CPG_ENV_ID
from cpgquad.errors import ConfigError, require_whole
from cpgquad.gaits.classical import CLASSICAL_GAITS, PHASE_NAMES, classical_gait
from cpgquad.gaits.contacts import trace_gait
from cpgquad.gaits.learned import learned_gait
from cpgquad.gaits.pso_journal import PSOJournal
from cpgquad.gaits.record import GaitRecord
from cpgquad.gaits.search import keep_by_validation, pso_gait_search, score_gait
from cpgquad.morphology import LEG_NAMES, XI_COLUMNS, Morphology
from cpgquad.rollouts import (
    MIN_REPORT_SEEDS,
    CandidateEvaluator,
    EvaluationProtocol,
    SeedSummary,
    evaluation_seeds,
    validation_protocol,
)
from cpgquad.rollouts.protocol import VALIDATION_SEED_BASE

MEASURES = ("distance", "energy", "return")
"""The rollout measures of a ``gaits.csv`` row: each a mean over the evaluation seeds, with sd."""
GAIT_COLUMNS = (
    "mode", "gait", *PHASE_NAMES, *XI_COLUMNS,
    *(column for name in MEASURES for column in (name, f"{name}_sd")), "seeds", "fell",
    "steps", "seed", "evaluations", "wall_time_s", "source",
)  # fmt: skip
CONTACT_COLUMNS = ("gait", "cycle", "mini_step", "time_s", *LEG_NAMES)
MODES = ("classical", "pso", "policy")
_LOGGER = logging.getLogger("cpgquad.gaits")


@dataclass
class GaitPSOConfig:
    """mode=pso: the swarm over the 4 phases (§V-C2: 30 particles x 100 iterations)."""

    particles: int = 30
    iterations: int = 100
    seed: int = 0
    seed_classical: bool = True  # put walk, trot and pace on the first particles
    validation_seeds: int = 0  # > 0: also keep the best of the top gaits on that many seeds
    validation_top: int = 10  # how many of the search's best gaits validation chooses among
    validation_separation: float = 0.3  # rad: each that far from the others on some leg


@dataclass
class PolicyConfig:
    """mode=policy: a trained model (DualSAC or SAC on env=cpg) or a gait.json to play."""

    path: str | None = None
    network: str = "individual"
    gait_steps: int = 20  # RL steps of the policy whose circular mean is the learned gait
    trust: bool = False  # allow a zip whose pickled entries would run code on loading


@dataclass
class GaitsSettings:
    """The keys of ``cpgquad-gaits`` besides the shared groups (``conf/gaits.yaml``), checked."""

    mode: str = "classical"
    gait: str = "all"
    steps: int = 100
    seed: int = 0
    evaluation_seeds: int = MIN_REPORT_SEEDS  # rollouts behind each gaits.csv row, seeds 10000 on
    workers: int = 2
    pso: GaitPSOConfig = field(default_factory=GaitPSOConfig)
    policy: PolicyConfig = field(default_factory=PolicyConfig)
    contact_cycles: int = 4
    contact_warmup: int = 10
    record: bool = False
    record_steps: int = 20
    record_every: int = 8
    torch_threads: int = 1

    def __post_init__(self) -> None:
        if self.mode not in MODES:
            raise ConfigError(f"mode = {self.mode!r} is not allowed; choose one of {list(MODES)}")
        allowed = ["all", *sorted(CLASSICAL_GAITS)]
        if self.gait not in allowed:
            raise ConfigError(f"gait = {self.gait!r} is not allowed; choose one of {allowed}")
        for key in ("steps", "contact_cycles", "record_steps", "record_every", "torch_threads"):
            require_whole(key, getattr(self, key))
        for key in ("workers", "contact_warmup"):
            require_whole(key, getattr(self, key), 0)
        require_whole("policy.gait_steps", self.policy.gait_steps)
        require_whole("evaluation_seeds", self.evaluation_seeds, MIN_REPORT_SEEDS)
        if self.mode == "pso":
            self.protocol((self.seed,), f"seed = {self.seed} (the PSO search's rollout seed)")
            require_whole("pso.validation_seeds", self.pso.validation_seeds, 0)
            require_whole("pso.validation_top", self.pso.validation_top)
            if not 0.0 <= self.pso.validation_separation < math.pi:
                raise ConfigError(
                    f"pso.validation_separation = {self.pso.validation_separation} rad: "
                    "must be in [0, pi)"
                )
            if self.pso.validation_seeds:
                self.validation()
        if self.mode == "policy":
            path = self.policy.path
            if path is None:
                raise ConfigError("mode=policy needs policy.path=<model.zip or gait.json>")
            if not Path(path).is_file():
                raise ConfigError(f"policy.path = {path!r} does not exist")
            if self.policy.network not in ("individual", "population"):
                raise ConfigError(
                    f"policy.network = {self.policy.network!r}; choose individual or population"
                )

    def validation(self) -> EvaluationProtocol:
        """mode=pso: the ``pso.validation_seeds`` seeds (20000 on) that choose among the
        search's best gaits, refusing the search's rollout seed ``seed``."""
        count = self.pso.validation_seeds
        try:
            return validation_protocol(count, (self.seed,))
        except ConfigError:
            raise ConfigError(
                f"seed = {self.seed} (the PSO search's rollout seed) is one of the "
                f"pso.validation_seeds = {count} seeds from {VALIDATION_SEED_BASE}; use a seed "
                "outside them"
            ) from None

    def protocol(
        self, training_seeds: Sequence[int] = (), used_by: str = "a training seed"
    ) -> EvaluationProtocol:
        """The protocol of every reported number: ``evaluation_seeds`` seeds from 10000 on,
        refusing ``training_seeds`` (the rollout seeds of a search or a learner, described by
        ``used_by`` in the error)."""
        seeds = evaluation_seeds(self.evaluation_seeds)
        try:
            return EvaluationProtocol(seeds, tuple(training_seeds))
        except ConfigError:
            raise ConfigError(
                f"{used_by} is one of the evaluation seeds {seeds[0]}..{seeds[-1]} that score "
                "every gait; use a seed outside them"
            ) from None


@dataclass(frozen=True)
class GaitResult:
    """One evaluated gait: its name, phases, rollouts under the protocol and how it was found
    (``evaluations``: the rollouts a search ran to find it)."""

    name: str
    phases: tuple[float, ...]
    summary: SeedSummary
    evaluations: int = 0
    source: str = ""


def _score(
    settings: GaitsSettings,
    evaluator: CandidateEvaluator,
    body: Morphology,
    protocol: EvaluationProtocol,
    name: str,
    phases: Sequence[float],
    evaluations: int = 0,
    source: str = "",
) -> GaitResult:
    """``phases`` on ``body`` scored under ``protocol``, as the result ``name``."""
    summary = score_gait(evaluator, body, phases, protocol, settings.steps)
    return GaitResult(name, tuple(float(p) for p in phases), summary, evaluations, source)


def _classical(settings: GaitsSettings, evaluator: CandidateEvaluator, body: Morphology) -> list:
    names = sorted(CLASSICAL_GAITS) if settings.gait == "all" else [settings.gait]
    protocol = settings.protocol()
    return [_score(settings, evaluator, body, protocol, n, classical_gait(n)) for n in names]


def _pso(
    settings: GaitsSettings,
    evaluator: CandidateEvaluator,
    env_kwargs: Mapping[str, Any],
    run_dir: Path,
) -> list:
    body: Morphology = env_kwargs["morphology"]
    initial = CLASSICAL_GAITS if settings.pso.seed_classical else None
    journal = PSOJournal(
        run_dir,
        env_kwargs=env_kwargs,
        steps=settings.steps,
        rollout_seed=settings.seed,
        particles=settings.pso.particles,
        swarm_seed=settings.pso.seed,
        initial=initial,
    )
    with journal.lock():  # one search per folder: a second one would mix its generations
        done = journal.read()
        if done:
            generations = len(done) // settings.pso.particles
            _LOGGER.info(
                f"PSO: {generations} generations found in {run_dir}, continuing the search"
            )
        result = pso_gait_search(
            evaluator,
            body,
            settings.steps,
            settings.pso.particles,
            settings.pso.iterations,
            settings.pso.seed,
            initial,
            log=_LOGGER.info,
            done=done,
            on_generation=journal.append,
        )
    protocol = settings.protocol((settings.seed,))  # checked in GaitsSettings
    scored = _score(
        settings, evaluator, body, protocol, "pso", result.phases, evaluations=len(result.trials)
    )
    _LOGGER.info(
        f"PSO gait: {result.evaluation.distance:+.3f} m in its search rollout (seed "
        f"{settings.seed}), {scored.summary.mean():+.3f} +- {scored.summary.sd():.3f} m over "
        f"the {len(protocol.seeds)} evaluation seeds"
    )
    if not settings.pso.validation_seeds:
        return [scored]
    validation = settings.validation()
    top = settings.pso.validation_top
    kept = keep_by_validation(
        evaluator, body, result.trials, top, validation, settings.steps,
        settings.pso.validation_separation,
    )  # fmt: skip
    validated = _score(
        settings, evaluator, body, protocol, "pso_validated", kept.trial.phases,
        evaluations=len(result.trials) + kept.candidates * len(validation.seeds),
    )  # fmt: skip
    _LOGGER.info(
        f"PSO gait kept by {len(validation.seeds)} validation seeds among the search's "
        f"{kept.candidates} best gaits: {kept.validation.mean():+.3f} m over them, "
        f"{validated.summary.mean():+.3f} +- {validated.summary.sd():.3f} m over the "
        "evaluation seeds"
    )
    return [scored, validated]


def _policy(settings: GaitsSettings, evaluator: CandidateEvaluator, body: Morphology) -> list:
    path = Path(settings.policy.path)
    if path.suffix == ".json":
        record, protocol = GaitRecord.load(path), settings.protocol()
        name, phases = record.name, record.phases
        return [_score(settings, evaluator, body, protocol, name, phases, source=str(path))]
    model = _load_model(path, settings.torch_threads, settings.policy.trust)
    protocol = settings.protocol(
        () if model.seed is None else (model.seed,),
        f"policy.path: the model's training seed {model.seed}",
    )
    gait = learned_gait(
        model, evaluator, body, protocol, settings.policy.network, settings.policy.gait_steps
    )
    return [_score(settings, evaluator, body, protocol, "learned", gait, source=str(path))]


def _load_model(path: Path, threads: int, trust: bool):
    """A DualSAC (its zip holds ``pop_policy.pth``) or an SB3 SAC from ``path``, on the CPU
    with ``threads`` torch threads, unpickling nothing from the zip unless ``trust``."""
    import torch as th
    from stable_baselines3 import SAC

    from cpgquad.agents import DualSAC, ModelFileError, safe_load

    try:
        names = zipfile.ZipFile(path).namelist()
    except (zipfile.BadZipFile, OSError):
        message = f"policy.path = {str(path)!r} is neither a model zip nor a gait.json"
        raise ConfigError(message) from None
    th.set_num_threads(threads)
    try:
        if "pop_policy.pth" in names:
            model = DualSAC.load(path, device="cpu", trust=trust)
        else:
            model = safe_load(SAC, path, device="cpu", trust=trust)
    except ModelFileError as err:
        message = str(err).replace("trust=true", "policy.trust=true")
        raise ModelFileError(f"policy.path: {message}") from None
    if model.action_space.shape not in ((4,), (3,)) or model.observation_space.shape != (46,):
        raise ConfigError(f"policy.path = {str(path)!r} was not trained on env=cpg")
    return model


def _trace_and_record(
    settings: GaitsSettings,
    env_kwargs: Mapping[str, Any],
    results: list[GaitResult],
    run_dir: Path,
) -> list[dict]:
    """Contact rows of every gait; with ``record``, a GIF per gait."""
    rows: list[dict] = []
    render_mode = "rgb_array" if settings.record else None
    env = gym.make(CPG_ENV_ID, max_episode_steps=10**9, render_mode=render_mode, **env_kwargs)
    try:
        for result in results:
            trace = trace_gait(
                env, result.phases, settings.contact_cycles, warmup_cycles=settings.contact_warmup,
                seed=settings.seed,
            )  # fmt: skip
            n = trace.steps_per_cycle
            for k, stance in enumerate(trace.contacts.astype(int).tolist()):
                rows.append({
                    "gait": result.name, "cycle": k // n, "mini_step": k % n,
                    "time_s": k * trace.dt, **dict(zip(CONTACT_COLUMNS[4:], stance, strict=True)),
                })  # fmt: skip
            if settings.record:
                video = trace_gait(
                    env, result.phases, settings.record_steps, seed=settings.seed,
                    frame_every=settings.record_every,
                )  # fmt: skip
                frame_ms = 1000.0 * trace.dt * settings.record_every  # imageio's GIF unit: ms
                imageio.mimsave(
                    run_dir / f"{result.name}.gif", video.frames, duration=frame_ms, loop=0
                )
    finally:
        env.close()
    return rows


@dataclass
class GaitExperiment:
    """Gaits on one body: ``settings`` and the CPG env's ``gym.make`` kwargs (with the body).

    :meth:`run` evaluates the gaits the settings ask for and writes ``gaits.csv``,
    ``contacts.csv``, ``gait.json`` (and ``pso_trials.csv``, GIFs) into the run folder.
    """

    settings: GaitsSettings
    env_kwargs: Mapping[str, Any]

    def run(self, run_dir: str | Path) -> list[dict]:
        """Run the experiment into ``run_dir``; returns the ``gaits.csv`` rows."""
        settings, env_kwargs, run_dir = self.settings, dict(self.env_kwargs), Path(run_dir)
        body: Morphology = env_kwargs["morphology"]
        started = time.monotonic()
        with CandidateEvaluator(
            env_kwargs, settings.steps, 1.0, settings.workers, settings.seed
        ) as evaluator:
            if settings.mode == "classical":
                results = _classical(settings, evaluator, body)
            elif settings.mode == "pso":
                results = _pso(settings, evaluator, env_kwargs, run_dir)
            else:
                results = _policy(settings, evaluator, body)
        wall = time.monotonic() - started
        xi = dict(zip(XI_COLUMNS, body.to_array().tolist(), strict=True))
        rows = [
            {
                "mode": settings.mode, "gait": r.name,
                **dict(zip(PHASE_NAMES, r.phases, strict=True)),
                **xi, **r.summary.to_row(MEASURES), "steps": settings.steps,
                "seed": settings.seed, "evaluations": r.evaluations, "wall_time_s": wall,
                "source": r.source,
            }
            for r in results
        ]  # fmt: skip
        contacts = _trace_and_record(settings, env_kwargs, results, run_dir)
        write_table(run_dir / "contacts.csv", CONTACT_COLUMNS, contacts)
        best = max(results, key=lambda r: r.summary.mean("distance"))
        GaitRecord.create(
            body, best.phases, cpg=env_kwargs["cpg"], name=best.name,
            metrics=best.summary.to_row(MEASURES),
        ).save(run_dir / "gait.json")  # fmt: skip
        write_table(run_dir / "gaits.csv", GAIT_COLUMNS, rows)
        return rows

"""``cpgquad-gaits``: gaits on one morphology (paper §V-C, Tables II-III, Fig. 8), e.g.

cpgquad-gaits mode=classical morphology.front_leg_length=0.9 morphology.hind_leg_length=1.1
cpgquad-gaits mode=pso pso.particles=30 pso.iterations=100 workers=2
cpgquad-gaits mode=policy policy.path=outputs/train/dual_sac_cpg/<date>/model.zip

The Hydra run folder receives:

- ``gaits.csv``: one row per evaluated gait, columns :data:`GAIT_COLUMNS` (``return`` is the
  undiscounted sum of rewards, ``energy`` the paper's sum of |theta|^2 over all mini-steps,
  ``distance`` in m, ``steps`` the RL steps run, fewer than asked if the robot ``fell``);
- ``contacts.csv``: stance (1) or swing (0) of each leg after every mini-step of
  ``contact_cycles`` cycles per gait, columns :data:`CONTACT_COLUMNS`;
- ``gait.json``: the best gait of the run (:class:`~cpgquad.gaits.GaitRecord`);
- ``pso_trials.csv`` (mode=pso): every particle's rollout;
- ``<gait>.gif`` (record=true): ``record_steps * N / record_every`` frames, rendered headless.

In mode=policy a trained model's phases can change every step; its row reports the mean
action of the rollout as its phases, and its contact trace and video play those mean phases.
"""

from __future__ import annotations

import csv
import time
import zipfile
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import hydra
import imageio.v2 as imageio
import numpy as np
from hydra.core.config_store import ConfigStore
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from cpgquad.apps.errors import report_bad_input
from cpgquad.checks import require_whole
from cpgquad.config import AppGroups, env_kwargs_from_config, register_configs
from cpgquad.contacts import trace_gait
from cpgquad.envs import make_env
from cpgquad.gait_search import PHASE_NAMES, evaluate_gaits, pso_gait_search
from cpgquad.gaits import CLASSICAL_GAITS, GaitRecord, classical_gait
from cpgquad.morphology import Morphology
from cpgquad.runs import XI_COLUMNS
from cpgquad.search.base import Evaluation
from cpgquad.search.evaluate import CandidateEvaluator

GAIT_COLUMNS = (
    "mode", "gait", *PHASE_NAMES, *XI_COLUMNS,
    "distance", "energy", "return", "fell", "steps", "seed", "evaluations", "wall_time_s", "source",
)  # fmt: skip
CONTACT_COLUMNS = ("gait", "cycle", "mini_step", "time_s", "FL", "FR", "HL", "HR")
PSO_TRIAL_COLUMNS = ("generation", "particle", *PHASE_NAMES, "distance", "energy", "return", "fell")
MODES = ("classical", "pso", "policy")


@dataclass
class PSOConfig:
    particles: int = 30
    iterations: int = 100
    seed: int = 0
    seed_classical: bool = True


@dataclass
class PolicyConfig:
    path: str | None = None
    network: str = "individual"


@dataclass
class GaitsConfig(AppGroups):
    """Root of ``gaits.yaml``: the shared groups and the run's own keys."""

    mode: str = "classical"
    gait: str = "all"
    steps: int = 100
    seed: int = 0
    workers: int = 2
    pso: PSOConfig = field(default_factory=PSOConfig)
    policy: PolicyConfig = field(default_factory=PolicyConfig)
    contact_cycles: int = 4
    contact_warmup: int = 10
    record: bool = False
    record_steps: int = 20
    record_every: int = 8
    torch_threads: int = 1


register_configs()
ConfigStore.instance().store(name="gaits_schema", node=GaitsConfig)


@dataclass(frozen=True)
class GaitResult:
    """One evaluated gait: its name, phases, rollout and how it was found."""

    name: str
    phases: tuple[float, ...]
    evaluation: Evaluation
    evaluations: int = 1
    source: str = ""


def _check(cfg: DictConfig) -> None:
    if cfg.mode not in MODES:
        raise ValueError(f"mode = {cfg.mode!r} is not allowed; choose one of {list(MODES)}")
    if cfg.env.kind != "cpg":
        raise ValueError(f"env = {cfg.env.kind!r}: gaits are phase vectors, use env=cpg")
    allowed = ["all", *sorted(CLASSICAL_GAITS)]
    if cfg.gait not in allowed:
        raise ValueError(f"gait = {cfg.gait!r} is not allowed; choose one of {allowed}")
    for key in ("steps", "contact_cycles", "record_steps", "record_every", "torch_threads"):
        require_whole(key, cfg[key])
    for key in ("workers", "contact_warmup"):
        require_whole(key, cfg[key], 0)
    if cfg.mode == "policy":
        path = cfg.policy.path
        if path is None:
            raise ValueError("mode=policy needs policy.path=<model.zip or gait.json>")
        if not Path(path).is_file():
            raise ValueError(f"policy.path = {path!r} does not exist")
        if cfg.policy.network not in ("individual", "population"):
            raise ValueError(
                f"policy.network = {cfg.policy.network!r}; choose individual or population"
            )


def _classical(cfg: DictConfig, evaluator: CandidateEvaluator, body: Morphology) -> list:
    names = sorted(CLASSICAL_GAITS) if cfg.gait == "all" else [cfg.gait]
    phases = [classical_gait(n) for n in names]
    evaluations = evaluate_gaits(evaluator, body, phases, cfg.steps)
    return [
        GaitResult(n, tuple(p.tolist()), e)
        for n, p, e in zip(names, phases, evaluations, strict=True)
    ]


def _pso(cfg: DictConfig, evaluator: CandidateEvaluator, body: Morphology, run_dir: Path) -> list:
    initial = CLASSICAL_GAITS if cfg.pso.seed_classical else None
    result = pso_gait_search(
        evaluator, body, cfg.steps, cfg.pso.particles, cfg.pso.iterations, cfg.pso.seed, initial
    )
    rows = [
        {
            "generation": t.generation,
            "particle": t.particle,
            **dict(zip(PHASE_NAMES, t.phases, strict=True)),
            **_metrics(t.evaluation, ("distance", "energy", "return", "fell")),
        }
        for t in result.trials
    ]
    _write_csv(run_dir / "pso_trials.csv", PSO_TRIAL_COLUMNS, rows)
    return [GaitResult("pso", result.phases, result.evaluation, len(result.trials))]


def _policy(cfg: DictConfig, evaluator: CandidateEvaluator, body: Morphology) -> list:
    path = Path(cfg.policy.path)
    if path.suffix == ".json":
        record = GaitRecord.load(path)
        evaluation = evaluate_gaits(evaluator, body, [record.phases], cfg.steps)[0]
        return [GaitResult(record.name, record.phases, evaluation, source=str(path))]
    model, network = _load_model(path, cfg.torch_threads), cfg.policy.network
    actions: list[np.ndarray] = []

    def act(obs: np.ndarray) -> np.ndarray:
        kwargs = {"network": network} if hasattr(model, "pop_policy") else {}
        action = model.predict(obs, deterministic=True, **kwargs)[0]
        actions.append(action[0])
        return action

    evaluation = evaluator.evaluate(act, [body], horizon=cfg.steps)[0]
    phases = tuple(np.mean(actions[: evaluation.steps], axis=0).tolist())
    return [GaitResult("learned", phases, evaluation, source=str(path))]


def _load_model(path: Path, threads: int):
    """A DualSAC (its zip holds ``pop_policy.pth``) or an SB3 SAC from ``path``, on the CPU
    with ``threads`` torch threads."""
    import torch as th
    from stable_baselines3 import SAC

    from cpgquad import DualSAC

    try:
        names = zipfile.ZipFile(path).namelist()
    except zipfile.BadZipFile:
        message = f"policy.path = {str(path)!r} is neither a model zip nor a gait.json"
        raise ValueError(message) from None
    cls = DualSAC if "pop_policy.pth" in names else SAC
    th.set_num_threads(threads)
    model = cls.load(path, device="cpu")
    if model.action_space.shape != (4,) or model.observation_space.shape != (46,):
        raise ValueError(f"policy.path = {str(path)!r} was not trained on env=cpg")
    return model


def _metrics(evaluation: Evaluation, keys: Sequence[str]) -> dict[str, Any]:
    values = {
        "distance": evaluation.distance,
        "energy": evaluation.energy,
        "return": evaluation.episode_return,
        "fell": evaluation.fell,
        "steps": evaluation.steps,
    }
    return {k: values[k] for k in keys}


def _write_csv(path: Path, columns: Sequence[str], rows: list[dict]) -> None:
    with path.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=columns)
        writer.writeheader()
        writer.writerows(rows)


def _trace_and_record(cfg: DictConfig, results: list[GaitResult], run_dir: Path) -> list[dict]:
    """Contact rows of every gait; with ``record``, a GIF per gait."""
    rows: list[dict] = []
    env = make_env(cfg, render_mode="rgb_array" if cfg.record else None, max_episode_steps=10**9)
    try:
        for result in results:
            trace = trace_gait(
                env, result.phases, cfg.contact_cycles, warmup_cycles=cfg.contact_warmup,
                seed=cfg.seed,
            )  # fmt: skip
            n = trace.steps_per_cycle
            for k, stance in enumerate(trace.contacts.astype(int).tolist()):
                rows.append({
                    "gait": result.name, "cycle": k // n, "mini_step": k % n,
                    "time_s": k * trace.dt, **dict(zip(CONTACT_COLUMNS[4:], stance, strict=True)),
                })  # fmt: skip
            if cfg.record:
                video = trace_gait(
                    env, result.phases, cfg.record_steps, seed=cfg.seed,
                    frame_every=cfg.record_every,
                )  # fmt: skip
                fps = 1.0 / (trace.dt * cfg.record_every)
                imageio.mimsave(run_dir / f"{result.name}.gif", video.frames, duration=1 / fps)
    finally:
        env.close()
    return rows


def run(cfg: DictConfig, run_dir: Path) -> list[dict]:
    """Evaluate the gaits ``cfg`` asks for and write the run's files into ``run_dir``.

    Returns the ``gaits.csv`` rows. Bad values raise ``ValueError`` before any rollout.
    """
    _check(cfg)
    _, env_kwargs, _ = env_kwargs_from_config(cfg)
    body: Morphology = env_kwargs["morphology"]
    started = time.monotonic()
    with CandidateEvaluator(env_kwargs, cfg.steps, 1.0, cfg.workers, cfg.seed) as evaluator:
        if cfg.mode == "classical":
            results = _classical(cfg, evaluator, body)
        elif cfg.mode == "pso":
            results = _pso(cfg, evaluator, body, run_dir)
        else:
            results = _policy(cfg, evaluator, body)
    wall = time.monotonic() - started
    xi = dict(zip(XI_COLUMNS, body.to_array().tolist(), strict=True))
    rows = [
        {
            "mode": cfg.mode, "gait": r.name, **dict(zip(PHASE_NAMES, r.phases, strict=True)),
            **xi, **_metrics(r.evaluation, ("distance", "energy", "return", "fell", "steps")),
            "seed": cfg.seed, "evaluations": r.evaluations, "wall_time_s": wall, "source": r.source,
        }
        for r in results
    ]  # fmt: skip
    _write_csv(run_dir / "contacts.csv", CONTACT_COLUMNS, _trace_and_record(cfg, results, run_dir))
    best = max(results, key=lambda r: r.evaluation.distance)
    GaitRecord.create(
        body, best.phases, cpg=env_kwargs["cpg"], name=best.name,
        metrics=_metrics(best.evaluation, ("distance", "energy", "return")),
    ).save(run_dir / "gait.json")  # fmt: skip
    _write_csv(run_dir / "gaits.csv", GAIT_COLUMNS, rows)
    return rows


@hydra.main(version_base="1.3", config_path="../conf", config_name="gaits")
@report_bad_input("cpgquad-gaits")
def main(cfg: DictConfig) -> Path:
    run_dir = Path(HydraConfig.get().runtime.output_dir)
    for row in run(cfg, run_dir):
        print(
            f"{row['gait']:>8}: distance {row['distance']:+.3f} m, energy {row['energy']:.1f}, "
            f"return {row['return']:.1f}, {row['steps']} steps{' (fell)' if row['fell'] else ''}"
        )
    return run_dir


if __name__ == "__main__":
    main()

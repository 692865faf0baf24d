"""Algorithm 1: co-optimisation of morphology and gait with DualSAC and a morphology searcher.

Per outer iteration: ``start_morphology(xi)`` (lines 3-5) -> train on xi (lines 6-18), probing
pi_ind's learned gait and keeping the best by the validation seeds (:mod:`cpgquad.gaits.probe`)
-> evaluate xi with pi_pop -> search the next xi with pi_pop rollouts as fitness (lines 19-26)
-> xi_new = argmax (line 27). The first ``len(initial_morphologies)`` iterations train on the
hand-set bodies (the paper's five) and search only after the last of them.

Each iteration's randomness is seeded from (seed, iteration), and a checkpoint is written after
every completed iteration, so ``resume`` continues a killed run and ends with the same results
as an uninterrupted one (same machine, same config).
"""

from __future__ import annotations

import contextlib
import functools
import logging
import math
import signal
import threading
import time
from collections.abc import Callable, Iterator, Mapping
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch as th
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.logger import Logger
from stable_baselines3.common.logger import configure as configure_sb3_logger
from stable_baselines3.common.monitor import Monitor

from cpgquad.agents import DualSAC, DualSACConfig
from cpgquad.agents.phases import phases_from_actions
from cpgquad.coopt.job import resume_changes
from cpgquad.coopt.progress import progress_line
from cpgquad.coopt.requeue import JOB_ID_KEY, is_slurm_requeue, slurm_job_id
from cpgquad.coopt.run_folder import PROBE_COLUMNS, RunFolder
from cpgquad.coopt.settings import CoOptSettings
from cpgquad.coopt.timing import Stopwatch
from cpgquad.coopt.tracking import NullTracker
from cpgquad.cpg import CPGParams
from cpgquad.envs import CPG_ENV_ID, SimParams
from cpgquad.errors import ConfigError
from cpgquad.gaits import PHASE_NAMES, GaitRecord
from cpgquad.gaits.probe import GaitScorer, LearnedGaitProbe
from cpgquad.json_data import plain
from cpgquad.morphology import XI_COLUMNS, Morphology, MorphologyBounds
from cpgquad.rollouts import (
    ActorPolicy,
    CandidateEvaluator,
    EvaluationProtocol,
    validation_protocol,
)
from cpgquad.search import MorphologySearcher, derived_seed

_LOGGER = logging.getLogger("cpgquad.coopt")


class _EpisodeReturns(BaseCallback):
    """Collect the returns of the training episodes that finish (SB3 Monitor infos)."""

    def __init__(self) -> None:
        super().__init__()
        self.returns: list[float] = []

    def _on_step(self) -> bool:
        self.returns.extend(i["episode"]["r"] for i in self.locals["infos"] if "episode" in i)
        return True


class Stopped(KeyboardInterrupt):
    """The run was stopped by Ctrl-C or SIGTERM; the message says how to continue it."""


class CoOptimization:
    """One run of Algorithm 1 in ``run_dir`` (fresh or resumed), from plain objects.

    Args:
        settings: seed, iterations, hand-set bodies, training and evaluation budgets.
        env_kwargs: ``gym.make`` kwargs of the CPG env (``morphology``, ``bounds``, ``robot``,
            ``sim``, ``cpg``; each may be left out); the bounds are the search space.
        agent: the DualSAC's hyperparameters.
        searcher: proposes the next body each iteration (bound to ``run_dir`` here).
        run_dir: the run folder (tables, checkpoints, ``gait.json``).
        log: receives one progress line per iteration.
        tracker: receives every iteration's row; closed when :meth:`run` ends.
        resume: continue the run in ``run_dir`` (which must hold one); without it ``run_dir``
            must not hold a run, except when this is a SLURM requeue of the job that started
            it (:func:`~cpgquad.coopt.requeue.is_slurm_requeue`), which resumes.
        job_extra: more JSON data for a fresh run's ``job.json`` (the app's overrides).

    Everything is checked here, before any work starts; :meth:`run` then holds the folder's
    lock and checks the folder against this configuration before the first write.
    """

    def __init__(
        self,
        settings: CoOptSettings,
        env_kwargs: Mapping[str, Any],
        agent: DualSACConfig,
        searcher: MorphologySearcher,
        run_dir: str | Path,
        log: Callable[[str], None] = _LOGGER.info,
        tracker: NullTracker | None = None,
        resume: bool = False,
        job_extra: Mapping[str, Any] | None = None,
    ) -> None:
        self.settings = settings
        self.resume = resume
        self.job_extra = dict(job_extra or {})
        self._latest: tuple[Path, dict] | None = None  # the checkpoint a resume starts from
        self._writing = False  # a checkpoint is being written: a stop signal waits for it
        self._pending: int | None = None
        self.env_kwargs = dict(env_kwargs)
        sim = self.env_kwargs.setdefault("sim", SimParams())
        self.env_kwargs.setdefault("cpg", CPGParams(dt=sim.dt))  # the gait.json records it
        self.agent_config = agent
        self.run_dir = Path(run_dir)
        self.log = log
        self.tracker = tracker or NullTracker()
        self.bounds: MorphologyBounds = self.env_kwargs.get("bounds") or MorphologyBounds()
        self.initial = [
            Morphology.from_array(m, bounds=self.bounds) for m in settings.initial_morphologies
        ]
        self.searcher = searcher
        self.searcher.bind(self.run_dir)
        evaluation = settings.evaluation
        # candidates (and each iteration's row) get one rollout, at the first evaluation seed;
        # the learner's envs are reset with the run seed, which the protocol refuses to reuse
        self.protocol = EvaluationProtocol(training_seeds=(settings.seed,))
        self.validation = (
            validation_protocol(evaluation.validation_seeds, (settings.seed,))
            if evaluation.validation_seeds
            else None
        )
        self.evaluator = CandidateEvaluator(
            env_kwargs={k: v for k, v in self.env_kwargs.items() if k != "morphology"},
            horizon=evaluation.horizon,
            discount=evaluation.discount,
            workers=evaluation.workers,
            seed=self.protocol.seeds[0],
        )
        self.folder = RunFolder(self.run_dir)
        self.total = len(self.initial) + settings.iterations
        self._sb3_logger: Logger | None = None

    # ------------------------------------------------------------------ the run folder
    def job_config(self) -> dict:
        """This run's configuration as JSON data (what ``job.json`` records)."""
        return plain(
            {
                **plain(self.settings),
                "agent": self.agent_config,
                "optimizer": {"name": self.searcher.name, **plain(self.searcher.config)},
                "env": self.env_kwargs,
            }
        )

    def _claim(self) -> None:
        """Check the folder against this run and record the job (under the folder's lock)."""
        folder, root = self.folder, str(self.run_dir)
        holds = folder.holds_run()
        if holds and not self.resume:
            if not is_slurm_requeue(self.run_dir):
                raise ConfigError(
                    f"run folder {root!r} already holds a run; continue it with "
                    f"resume={root} (resume=True in Python) or give a new folder"
                )
            self.log(f"SLURM requeue of job {slurm_job_id()}: resuming {root}")
            self.resume = True
        if self.resume and not holds:
            raise ConfigError(f"resume={root!r}: that folder holds no run to continue")
        config = self.job_config()
        job = folder.read_job() or {"config": config, "resumes": [], **self.job_extra}
        changed = resume_changes(root, job["config"], config) if self.resume else {}
        if changed:
            self.log(f"resume applies {changed}")
            job["resumes"].append({"changed": changed})
        job["config"] = config
        if slurm_job_id() is not None:
            job[JOB_ID_KEY] = slurm_job_id()
        self._latest = None
        if self.resume:
            folder.clean()
            self._latest = folder.latest_checkpoint()
            if self._latest is None:
                self.log(f"{root} has no checkpoint yet: starting again at iteration 0")
            for warning in folder.restore(self._latest):
                self.log(f"warning: {warning}")
        folder.write_job(job)

    @contextlib.contextmanager
    def _stop_on_signals(self) -> Iterator[None]:
        """Ctrl-C and SIGTERM raise :class:`Stopped`, but never while a checkpoint is written
        (then right after it); only the main thread can take signals."""
        if threading.current_thread() is not threading.main_thread():
            yield
            return

        def stop(signum: int, _frame: Any) -> None:
            if self._writing:
                self._pending = signum
            else:
                self._stop(signum)

        previous = {s: signal.signal(s, stop) for s in (signal.SIGINT, signal.SIGTERM)}
        try:
            yield
        finally:
            for number, handler in previous.items():
                signal.signal(number, handler)

    def _stop(self, signum: int) -> None:
        done = self._latest[1]["completed_iterations"] if self._latest else 0
        raise Stopped(
            f"stopped by {signal.Signals(signum).name} with {done} iterations saved; "
            f"continue with resume={self.run_dir}"
        )

    # ------------------------------------------------------------------ pieces
    def _make_agent(self) -> DualSAC:
        env = gym.make(
            CPG_ENV_ID,
            max_episode_steps=self.settings.training.episode_steps,
            render_mode=None,
            **self.env_kwargs,
        )
        return self.agent_config.build(Monitor(env), seed=self.settings.seed)

    def _training_logger(self) -> Logger | None:
        """One SB3 TensorBoard logger for the whole run. Left to SB3, every ``learn()`` opens a
        new writer, and W&B's TensorBoard sync then gets one copy of each point per body."""
        if not self.tracker.wants_tensorboard:
            return None
        if self._sb3_logger is None:
            folder = self.run_dir / "tensorboard" / "dual_sac"
            self._sb3_logger = configure_sb3_logger(str(folder), ["tensorboard"])
        return self._sb3_logger

    def _candidate_rows(self, iteration: int) -> list[dict]:
        return [
            {
                "iteration": iteration,
                "candidate": k,
                "optimizer": self.searcher.name,
                **_xi_columns(m),
                **e.to_row(),
            }
            for k, (m, e) in enumerate(
                zip(self.searcher.candidates, self.searcher.evaluations, strict=True)
            )
        ]

    def _search(self, iteration: int, watch: Stopwatch, policy: ActorPolicy) -> Morphology:
        """Lines 19-27: propose, evaluate with pi_pop, return the argmax."""
        with watch.part("search_proposals"):
            self.searcher.begin(iteration, self.agent)
            candidates = self.searcher.ask()
        while candidates:
            with watch.part("search_rollouts"):
                evaluations = self.evaluator.evaluate(policy, candidates)
            with watch.part("search_proposals"):
                self.searcher.tell(candidates, evaluations)
                candidates = self.searcher.ask()
        with watch.part("search_proposals"):
            return self.searcher.best()

    def _gait_probe(self, xi: Morphology) -> LearnedGaitProbe:
        """The probe of pi_ind's gait on ``xi``: with validation seeds, every ``probe_every``
        RL steps and at the end, scored on them only (the kept gait is scored on the
        evaluation seeds once, after training); without, the final gait, scored."""
        evaluation = self.settings.evaluation
        scorer = functools.partial(
            GaitScorer,
            self.evaluator,
            xi,
            steps=evaluation.gait_rollout_steps,
            gait_steps=evaluation.gait_steps,
        )
        validation = scorer(self.validation) if self.validation is not None else None
        return LearnedGaitProbe(
            scorer(self.protocol),
            evaluation.probe_every if validation is not None else 0,
            self.agent_config.decision_steps,
            validation=validation,
            final=True,
            score_each=validation is None,
        )

    # ------------------------------------------------------------------ the loop
    def _iteration(
        self, iteration: int, xi: Morphology, watch: Stopwatch
    ) -> tuple[dict, list[dict], list[dict], Morphology]:
        settings = self.settings
        episodes = _EpisodeReturns()
        probe = self._gait_probe(xi)
        with watch.part("training"):
            self.agent.set_random_seed(derived_seed(settings.seed, iteration, "train"))
            self.agent.start_morphology(xi)
            if (logger := self._training_logger()) is not None:
                self.agent.set_logger(logger)
            self.agent.learn(
                self.agent_config.learner_steps(
                    settings.training.steps(initial=iteration < len(self.initial))
                ),
                callback=[episodes, probe],
                reset_num_timesteps=False,
                tb_log_name="dual_sac",
                progress_bar=settings.training.progress_bar,
            )
        watch.move(probe.probing_s, "training", "gait_probes")
        with watch.part("gait_probes"):
            kept = probe.kept_row()
        with watch.part("evaluation"):
            # one copy of pi_pop for the body and the search: the workers receive it once
            pi_pop = ActorPolicy(self.agent.pop_policy, phases_from_actions)
            evaluation = self.evaluator.evaluate(pi_pop, [xi])[0]
        n_init = len(self.initial)
        searching = n_init - 1 <= iteration < self.total - 1
        xi_new = self._search(iteration, watch, pi_pop) if searching else xi
        candidates = self._candidate_rows(iteration) if searching else []
        row = {
            "iteration": iteration,
            "phase": "init" if iteration < n_init else "search",
            **_xi_columns(xi),
            **evaluation.to_row(
                (
                    "fitness",
                    "episode_return",
                    "distance",
                    "energy",
                    "mechanical_energy",
                    "cost_of_transport",
                )
            ),
            "training_return": float(np.mean(episodes.returns)) if episodes.returns else math.nan,
            "training_episodes": len(episodes.returns),
            **{name: kept[name] for name in PHASE_NAMES},
            "gait_distance": kept["distance"],
            "gait_distance_sd": kept["distance_sd"],
            "gait_validation_distance": kept.get("validation_distance", math.nan),
            "gait_rl_steps": kept["rl_steps"],
            "candidates": len(candidates),
            "best_candidate_fitness": max((c["fitness"] for c in candidates), default=math.nan),
            "timesteps": self.agent.num_timesteps,
        }
        probes = [
            {"iteration": iteration, **{k: p.get(k, "") for k in PROBE_COLUMNS[1:]}}
            for p in probe.rows
        ]
        return row, candidates, probes, xi_new

    def run(self) -> list[dict]:
        """Run (or continue) the co-optimisation; returns the iteration rows."""
        try:
            with self.folder.lock(), self._stop_on_signals():
                self._claim()
                if self.settings.torch_threads is not None:
                    th.set_num_threads(self.settings.torch_threads)
                self.agent = self._make_agent()
                try:
                    return self._run()
                finally:
                    self.evaluator.close()
                    self.agent.env.close()
                    if self._sb3_logger is not None:
                        self._sb3_logger.close()
        finally:
            self.tracker.close()

    def _run(self) -> list[dict]:
        start, rows, candidates, probes, xi_new = self._restore()
        wall_before = float(rows[-1]["wall_time"]) if rows else 0.0
        started = time.monotonic()
        watch = Stopwatch()
        for iteration in range(start, self.total):
            xi = self.initial[iteration] if iteration < len(self.initial) else xi_new
            row, new_candidates, new_probes, xi_new = self._iteration(iteration, xi, watch)
            with self._writing_checkpoint():
                with watch.part("checkpoint"):
                    self._save_state(iteration, [*rows, row])
                row.update(watch.lap())
                row["wall_time"] = wall_before + time.monotonic() - started
                rows.append(row)
                candidates.extend(new_candidates)
                probes.extend(new_probes)
                with watch.part("tracking"):
                    self._commit(iteration, rows, candidates, probes, xi_new)
            with watch.part("tracking"):
                self.tracker.log_iteration(row, xi_new)
                elapsed = time.monotonic() - started
                done = iteration + 1 - start
                self.log(progress_line(row, rows, xi_new, self.total, elapsed, done))
        return rows

    # ------------------------------------------------------------------ persistence
    @contextlib.contextmanager
    def _writing_checkpoint(self) -> Iterator[None]:
        """A stop signal arriving in here takes effect once the checkpoint is committed."""
        self._writing = True
        try:
            yield
        finally:
            self._writing = False
        if self._pending is not None:
            self._stop(self._pending)

    def _save_state(self, iteration: int, rows: list[dict]) -> None:
        """The costly part of a checkpoint: model, the buffers' new rows, gait.json."""
        folder = self.folder.checkpoint_dir(iteration)
        folder.mkdir(parents=True, exist_ok=True)
        self.agent.save(folder / "model.zip")
        self.agent.save_replay_buffers(folder, self.folder.replay_log)
        best = max(rows, key=lambda r: float(r["fitness"]))
        GaitRecord.create(
            Morphology.from_array([float(best[c]) for c in XI_COLUMNS], bounds=self.bounds),
            [float(best[c]) for c in PHASE_NAMES],
            cpg=self.evaluator.env_kwargs["cpg"],
            name=f"coopt_iteration_{best['iteration']}",
            metrics={
                k: float(best[k])
                for k in ("fitness", "distance", "energy", "gait_distance", "gait_distance_sd")
            },
        ).save(folder / self.folder.gait_json.name)

    def _commit(
        self,
        iteration: int,
        rows: list[dict],
        candidates: list[dict],
        probes: list[dict],
        xi_new: Morphology,
    ) -> None:
        """Write the tables and publish the iteration's checkpoint as the last completed one."""
        folder = self.folder.checkpoint_dir(iteration)
        self.folder.write_tables(folder, rows, candidates, probes)
        self.folder.commit_checkpoint(
            iteration,
            {
                "completed_iterations": iteration + 1,
                "total_iterations": self.total,
                "xi_new": xi_new.to_array().tolist(),
                "searcher": self.searcher.state_dict(),
            },
        )
        self._latest = self.folder.latest_checkpoint()

    def _restore(self) -> tuple[int, list[dict], list[dict], list[dict], Morphology]:
        latest = self._latest
        if latest is None:
            return 0, [], [], [], self.initial[0]
        folder, state = latest
        completed = int(state["completed_iterations"])
        env = self.agent.get_env()
        self.agent = DualSAC.load(
            folder / "model.zip",
            env=env,
            device=self.agent_config.torch_device,
            trust=self.settings.trust,
            train_freq=self.agent_config.train_freq,
        )
        self.agent.load_replay_buffers(folder)
        self.searcher.load_state_dict(state["searcher"])
        rows, candidates, probes = self.folder.read_tables(folder)
        self.log(
            f"resuming {self.run_dir} after iteration {completed - 1} "
            f"({completed}/{self.total} done)"
        )
        return (
            completed,
            rows,
            candidates,
            probes,
            Morphology.from_array(state["xi_new"], bounds=self.bounds),
        )


def _xi_columns(morphology: Morphology) -> dict[str, float]:
    return dict(zip(XI_COLUMNS, morphology.to_array().tolist(), strict=True))

"""The keys of ``cpgquad-coopt`` besides the shared groups (``conf/coopt.yaml``), checked."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from cpgquad.errors import ConfigError, require_whole

DEFAULT_INITIAL_MORPHOLOGIES = [
    [1.0, 1.0, 1.0, 1.0, 1.0, 1.0],  # nominal
    [1.0, 1.0, 0.9, 1.0, 1.1, 1.0],  # hind legs longer
    [1.0, 1.0, 1.1, 1.0, 0.9, 1.0],  # front legs longer
    [0.9, 0.9, 1.0, 1.1, 1.0, 1.1],  # small body, thick legs
    [1.1, 1.1, 1.0, 0.9, 1.0, 0.9],  # large body, thin legs
]


@dataclass
class TrainingConfig:
    """Lower level: how long DualSAC trains on each morphology."""

    steps_per_morphology: int = 1000  # RL steps (CPG cycles) collected on each xi
    initial_steps_per_morphology: int | None = None  # on each hand-set xi; null: the same
    episode_steps: int = 1000  # horizon of a training episode (Table I)
    progress_bar: bool = False

    def __post_init__(self) -> None:
        require_whole("training.steps_per_morphology", self.steps_per_morphology)
        require_whole(
            "training.initial_steps_per_morphology",
            self.initial_steps_per_morphology,
            allow_none=True,
        )

    def steps(self, initial: bool) -> int:
        """RL steps on a hand-set body (``initial``) or on a searched one."""
        if initial and self.initial_steps_per_morphology is not None:
            return self.initial_steps_per_morphology
        return self.steps_per_morphology
        require_whole("training.episode_steps", self.episode_steps)


@dataclass
class EvaluationConfig:
    """Fitness of a candidate: one deterministic pi_pop rollout (eq 30), reset with the first
    evaluation seed of :class:`~cpgquad.rollouts.EvaluationProtocol` (never a training seed);
    and each body's learned gait, the one its training keeps (:mod:`cpgquad.gaits.probe`).

    The gait of pi_ind is read off every ``probe_every`` RL steps of a body's training and at
    its end, scored on ``validation_seeds`` rollouts, and the best by them is the body's gait
    (``phase_*``, ``gait.json``), scored once more on the 5 evaluation seeds
    (``gait_distance``). ``validation_seeds`` 0 gives the gait of the body's final policy.
    ``horizon``, ``discount`` and ``workers`` are checked by the
    :class:`~cpgquad.rollouts.CandidateEvaluator` they configure.
    """

    horizon: int = 1000  # RL steps per rollout (Table I's horizon)
    discount: float = 0.99  # gamma of eq 30; 1.0 for the plain return
    workers: int = 2  # processes stepping candidate envs (0: in this process)
    gait_steps: int = 20  # RL steps of pi_ind whose circular mean is the learned gait
    gait_rollout_steps: int = 100  # RL steps of each rollout scoring a learned gait
    probe_every: int = 250  # RL steps of a body's training between probes (0: at its end only)
    validation_seeds: int = 3  # rollouts (seeds 20000..) that choose the kept probe

    def __post_init__(self) -> None:
        require_whole("evaluation.gait_steps", self.gait_steps)
        require_whole("evaluation.gait_rollout_steps", self.gait_rollout_steps)
        require_whole("evaluation.probe_every", self.probe_every, 0)
        require_whole("evaluation.validation_seeds", self.validation_seeds, 0)


@dataclass
class CoOptSettings:
    """Seed, outer iterations, hand-set bodies, training and evaluation budgets of one run."""

    seed: int = 0
    iterations: int = 30  # outer iterations after the initial morphologies
    initial_morphologies: list[Any] = field(  # 6 factors each, checked by Morphology
        default_factory=lambda: [list(m) for m in DEFAULT_INITIAL_MORPHOLOGIES]
    )
    training: TrainingConfig = field(default_factory=TrainingConfig)
    evaluation: EvaluationConfig = field(default_factory=EvaluationConfig)
    torch_threads: int | None = 1  # intra-op threads of the networks; null: torch's default
    trust: bool = False  # resume from a model.zip whose pickled entries would run code

    def __post_init__(self) -> None:
        require_whole("iterations", self.iterations)
        require_whole("torch_threads", self.torch_threads, allow_none=True)
        if not self.initial_morphologies:
            raise ConfigError("initial_morphologies is empty: give at least one hand-set body")

"""The co-optimisation (Algorithm 1): the loop, its settings, the run folder and the trackers.

Plain Python: ``CoOptimization(CoOptSettings(iterations=2), {"bounds": bounds}, DualSACConfig(),
create_searcher("bo", bounds), run_dir).run()``; ``cpgquad-coopt`` builds the same from its
config (:func:`cpgquad.config.make_coopt`).
"""

from cpgquad.coopt.job import RESUME_OVERRIDES
from cpgquad.coopt.loop import CoOptimization
from cpgquad.coopt.requeue import is_slurm_requeue
from cpgquad.coopt.run_folder import CANDIDATE_COLUMNS, ITERATION_COLUMNS, RunFolder
from cpgquad.coopt.settings import CoOptSettings, EvaluationConfig, TrainingConfig
from cpgquad.coopt.tracking import LoggerConfig, NullTracker, TensorBoardTracker, WandbTracker

__all__ = [
    "CANDIDATE_COLUMNS",
    "ITERATION_COLUMNS",
    "RESUME_OVERRIDES",
    "CoOptSettings",
    "CoOptimization",
    "EvaluationConfig",
    "LoggerConfig",
    "NullTracker",
    "RunFolder",
    "TensorBoardTracker",
    "TrainingConfig",
    "WandbTracker",
    "is_slurm_requeue",
]

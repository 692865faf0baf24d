"""The sweeper's settings, stored as ``hydra/sweeper=cpgquad_optuna``."""

# No `from __future__ import annotations`: Hydra's plugin scan runs this module outside
# sys.modules, where dataclasses cannot resolve string annotations.
from dataclasses import dataclass, field

from hydra.core.config_store import ConfigStore


@dataclass
class CpgquadOptunaSweeperConf:
    """``hydra.sweeper.*`` of ``hydra/sweeper=cpgquad_optuna``."""

    _target_: str = "hydra_plugins.cpgquad_sweeper.sweeper.CpgquadOptunaSweeper"
    direction: str = "maximize"  # maximize | minimize the jobs' return values
    n_trials: int = 20  # jobs in all
    n_jobs: int = 1  # jobs asked for and launched together (the launcher may run them at once)
    sampler: str = "tpe"  # tpe (Optuna's default) | random
    seed: int | None = None  # the sampler's seed; null: random
    storage: str | None = None  # an Optuna journal file to keep the study in; null: memory
    study_name: str | None = None  # the study's name in the journal; null: Optuna's default
    params: dict[str, str] = field(default_factory=dict)  # key: sweep, as on the command line


ConfigStore.instance().store(
    group="hydra/sweeper", name="cpgquad_optuna", node=CpgquadOptunaSweeperConf, provider="cpgquad"
)

"""``cpgquad-coopt``: co-optimise morphology and gait (Algorithm 1), e.g.

cpgquad-coopt experiment=quick
cpgquad-coopt -m optimizer=bo seed=0,1,2,3,4 hydra/launcher=joblib
cpgquad-coopt resume=outputs/coopt/2026-12-14_22-00-00
"""

from __future__ import annotations

from pathlib import Path

import hydra
from hydra import compose
from hydra.core.config_store import ConfigStore
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from cpgquad.agents.config import register_agent_configs
from cpgquad.apps.errors import report_bad_input
from cpgquad.config import register_configs
from cpgquad.coopt import CoOptConfig, CoOptimization
from cpgquad.search.registry import register_optimizer_configs
from cpgquad.tracking import make_tracker, register_logger_configs

register_configs()
register_agent_configs()
register_optimizer_configs()
register_logger_configs()
ConfigStore.instance().store(name="coopt_schema", node=CoOptConfig)


def resumed_config(folder: str) -> tuple[DictConfig, Path]:
    """The config a run folder was started with, composed again from its saved overrides.

    Composing (rather than reading ``.hydra/config.yaml`` back) restores the typed schemas;
    the result must equal the saved config, so a run never resumes under changed defaults.
    """
    run_dir = Path(folder).expanduser().resolve()
    hydra_dir = run_dir / ".hydra"
    if not (hydra_dir / "config.yaml").is_file() or not (run_dir / "checkpoints").is_dir():
        raise ValueError(
            f"resume={folder!r} is not a cpgquad-coopt run folder (it needs .hydra/config.yaml "
            "and checkpoints/); give the folder a previous run printed at its start"
        )
    overrides = [
        o for o in OmegaConf.load(hydra_dir / "overrides.yaml") if not str(o).startswith("resume=")
    ]
    cfg = compose(config_name="coopt", overrides=[*overrides, f"resume={run_dir}"])
    saved = OmegaConf.to_container(OmegaConf.load(hydra_dir / "config.yaml"), resolve=True)
    now = OmegaConf.to_container(cfg, resolve=True)
    changed = sorted(
        k for k in set(saved) | set(now) if k != "resume" and saved.get(k) != now.get(k)
    )  # type: ignore[union-attr]
    if changed:
        raise ValueError(
            f"resume={folder!r}: the configuration differs from the one the run started with "
            f"(keys {changed}); resume with the cpgquad version and configs that started it"
        )
    return cfg, run_dir


@hydra.main(version_base="1.3", config_path="../conf", config_name="coopt")
@report_bad_input("cpgquad-coopt")
def main(cfg: DictConfig) -> Path:
    if cfg.resume:
        cfg, run_dir = resumed_config(cfg.resume)
    else:
        run_dir = Path(HydraConfig.get().runtime.output_dir)
    run = CoOptimization(cfg, run_dir)  # validates everything before any work starts
    print(f"cpgquad-coopt: run folder {run_dir}")
    run.tracker = make_tracker(cfg, run_dir)
    try:
        run.run()
    finally:
        run.tracker.close()
    return run_dir


if __name__ == "__main__":
    main()

"""``cpgquad-export``: write a gait as an Arduino sketch, e.g.

cpgquad-export source=runs/best mode=cpg out=arduino [logger=wandb]

With ``logger=wandb``, or when the source's run folder logged to W&B (it holds ``wandb/``) and
``logger`` is not set, the sketch folder becomes a W&B artifact (type ``sketch``) of a W&B run
of job type ``export`` kept in that run folder's ``wandb/``, beside the run that made the gait,
so ``wandb sync <run>/wandb/offline-run-*`` uploads both; ``logger=none`` logs nothing.
"""

from __future__ import annotations

import sys
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from cpgquad.apps.errors import report_bad_input, report_bad_overrides
from cpgquad.config import export_from_config, make_wandb_run, register_all
from cpgquad.coopt import LoggerConfig

register_all()


@report_bad_overrides("cpgquad-export")
@hydra.main(version_base="1.3", config_path="../conf", config_name="export")
@report_bad_input("cpgquad-export")
def main(cfg: DictConfig) -> Path:
    """Write the sketch, print its path, log it to W&B if asked (or the source run did)."""
    sketch = export_from_config(cfg)
    print(sketch)
    source = Path(cfg.source).expanduser()
    run_folder = source if source.is_dir() else source.parent
    wandb_run = make_wandb_run(cfg, run_folder, "export", _logger(cfg, run_folder))
    if wandb_run is not None:
        try:
            wandb_run.log_files(sorted(p for p in sketch.parent.iterdir()), kind="sketch")
        finally:
            wandb_run.finish()
        print(f"cpgquad-export: sketch logged to W&B ({run_folder / 'wandb'})", file=sys.stderr)
    return sketch


def _logger(cfg: DictConfig, run_folder: Path) -> LoggerConfig:
    """``cfg.logger``; if ``logger`` was not given and the run folder logged to W&B, W&B."""
    given = any(o.lstrip("+~").split("=")[0] == "logger" for o in HydraConfig.get().overrides.task)
    if not given and (run_folder / "wandb").is_dir():
        return LoggerConfig(kind="wandb")
    return OmegaConf.to_object(cfg.logger)  # type: ignore[return-value]


if __name__ == "__main__":
    main()

"""``cpgquad-coopt``: co-optimise morphology and gait (Algorithm 1), e.g.

cpgquad-coopt experiment=quick
cpgquad-coopt -m optimizer=bo seed=0,1,2,3,4 hydra/launcher=joblib
cpgquad-coopt resume=outputs/coopt/2026-12-14_22-00-00
"""

from __future__ import annotations

from pathlib import Path

import hydra
from omegaconf import DictConfig

from cpgquad.apps import output_dir
from cpgquad.apps.errors import report_bad_input
from cpgquad.config import make_coopt, register_all, resumed_config

register_all()


@hydra.main(version_base="1.3", config_path="../conf", config_name="coopt")
@report_bad_input("cpgquad-coopt")
def main(cfg: DictConfig) -> Path:
    cfg, run_dir = resumed_config(cfg.resume) if cfg.resume else (cfg, output_dir())
    run = make_coopt(cfg, run_dir)  # checks everything before any work starts
    print(f"cpgquad-coopt: run folder {run_dir}, device {run.agent_config.torch_device}")
    run.run()
    return run_dir


if __name__ == "__main__":
    main()

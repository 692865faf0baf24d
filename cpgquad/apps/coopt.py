"""``cpgquad-coopt``: co-optimise morphology and gait (Algorithm 1), e.g.

cpgquad-coopt experiment=quick
cpgquad-coopt -m optimizer=bo seed=0,1,2,3,4 hydra/launcher=joblib
cpgquad-coopt resume=outputs/coopt/2026-12-14_22-00-00
"""

from __future__ import annotations

import logging
from pathlib import Path

import hydra
from omegaconf import DictConfig, OmegaConf

from cpgquad.apps import output_dir
from cpgquad.apps.errors import report_bad_input
from cpgquad.config import make_coopt, register_all, resumed_config
from cpgquad.coopt.progress import summary_lines

register_all()


def _cpg_choice(run_dir: Path) -> str | None:
    """The ``cpg`` config the run was composed with (also after a resume), from Hydra's record."""
    hydra_yaml = run_dir / ".hydra" / "hydra.yaml"
    if not hydra_yaml.is_file():
        return None
    return OmegaConf.load(hydra_yaml).hydra.runtime.choices.get("cpg")


@hydra.main(version_base="1.3", config_path="../conf", config_name="coopt")
@report_bad_input("cpgquad-coopt")
def main(cfg: DictConfig) -> float:
    """Run (or resume) one co-optimisation; returns the best fitness, for optimising sweepers."""
    cfg, run_dir = resumed_config(cfg.resume) if cfg.resume else (cfg, output_dir())
    run = make_coopt(cfg, run_dir)  # checks everything before any work starts
    print(f"cpgquad-coopt: run folder {run_dir}")
    rows = run.run()
    log = logging.getLogger("cpgquad.coopt")
    for line in summary_lines(rows, run_dir, _cpg_choice(run_dir)):
        log.info(line)
    return max(float(r["fitness"]) for r in rows)


if __name__ == "__main__":
    main()

"""``cpgquad-coopt``: co-optimise morphology and gait (Algorithm 1), e.g.

cpgquad-coopt experiment=quick
cpgquad-coopt -m optimizer=bo seed=0,1,2,3,4 hydra/launcher=joblib
cpgquad-coopt resume=outputs/coopt/2026-12-14_22-00-00 [iterations=40 evaluation.workers=4]

``resume=`` continues a run in its own folder: Hydra's output folder becomes the run's (so the
log goes on in its ``coopt.log`` and nothing new appears under ``outputs/``) and the run's
``.hydra/`` is left as it started. A fresh start in a folder that holds a run is refused, and
that folder's ``.hydra/`` (which Hydra rewrites before any check can run) is put back.
"""

from __future__ import annotations

import logging
import sys
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from cpgquad.apps import output_dir
from cpgquad.apps.errors import report_bad_input, report_bad_overrides
from cpgquad.config import make_coopt, register_all, resumed_config
from cpgquad.config.factories import hydra_files, restore_hydra_files
from cpgquad.coopt.progress import summary_lines

register_all()


def _cpg_choice(run_dir: Path) -> str | None:
    """The ``cpg`` config the run was composed with (also after a resume), from Hydra's record."""
    hydra_yaml = run_dir / ".hydra" / "hydra.yaml"
    if not hydra_yaml.is_file():
        return None
    return OmegaConf.load(hydra_yaml).hydra.runtime.choices.get("cpg")


@report_bad_overrides("cpgquad-coopt")
@hydra.main(version_base="1.3", config_path="../conf", config_name="coopt")
@report_bad_input("cpgquad-coopt")
def task(cfg: DictConfig) -> float:
    """Compose, check, run (or resume) one co-optimisation; one line per iteration, a summary at
    the end. Returns the best fitness, for optimising sweepers."""
    overrides = list(HydraConfig.get().overrides.task)
    if cfg.resume:
        cfg, run_dir = resumed_config(cfg.resume, overrides)
        run = make_coopt(cfg, run_dir, resume=True)
    else:
        run_dir = output_dir()
        record = {"overrides": overrides, "hydra": hydra_files(run_dir)}
        run = make_coopt(cfg, run_dir, job_extra=record)  # checks everything before any work
    print(f"cpgquad-coopt: run folder {run_dir}, device {run.agent_config.torch_device}")
    try:
        rows = run.run()
    except BaseException:
        if not cfg.resume:
            restore_hydra_files(run_dir)
        raise
    log = logging.getLogger("cpgquad.coopt")
    for line in summary_lines(rows, run_dir, _cpg_choice(run_dir)):
        log.info(line)
    return max(float(r["fitness"]) for r in rows)


def in_place(args: list[str]) -> list[str]:
    """``args`` with, for ``resume=<existing folder>``, Hydra's output folder set to it and
    Hydra's config copy switched off (the run keeps the ``.hydra/`` it started with)."""
    folders = [a.split("=", 1)[1] for a in args if a.startswith("resume=")]
    given = any(a.startswith(("hydra.run.dir=", "hydra.output_subdir=")) for a in args)
    if len(folders) != 1 or not Path(folders[0]).expanduser().is_dir() or given or "-m" in args:
        return args
    folder = Path(folders[0]).expanduser().resolve()
    return [*args, f"hydra.run.dir={folder}", "hydra.output_subdir=null"]


def main() -> None:
    """The console script."""
    sys.argv[1:] = in_place(sys.argv[1:])
    task()


if __name__ == "__main__":
    main()

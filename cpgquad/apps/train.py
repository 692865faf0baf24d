"""``cpgquad-train``: train DualSAC or SB3 SAC on one morphology (the runs of Fig. 7), e.g.

cpgquad-train agent=sac env=vanilla morphology.hind_leg_length=1.2 total_timesteps=200000 seed=1

The run folder receives ``model.zip``, ``episodes.csv``, ``tensorboard/`` and, with
``eval_freq``/``save_freq``, ``eval/`` and ``checkpoints/`` (:mod:`cpgquad.training`); with
``logger=wandb`` also ``wandb/``: a W&B run syncing ``tensorboard/``, named from the overrides,
with the resolved config and an artifact of ``model.zip`` and ``gait.json``.
"""

from __future__ import annotations

import logging

import hydra
from omegaconf import DictConfig

from cpgquad.apps import output_dir
from cpgquad.apps.errors import report_bad_input, report_bad_overrides
from cpgquad.config import make_training, make_wandb_run, register_all

register_all()


@report_bad_overrides("cpgquad-train")
@hydra.main(version_base="1.3", config_path="../conf", config_name="train")
@report_bad_input("cpgquad-train")
def main(cfg: DictConfig) -> float:
    """Train; returns the mean return of the last 10 episodes, for optimising sweepers."""
    run_dir, log = output_dir(), logging.getLogger("cpgquad.train")
    training = make_training(cfg)  # checks everything before any work starts
    log.info(f"cpgquad-train: run folder {run_dir}, device {training.agent.torch_device}")
    wandb_run = make_wandb_run(cfg, run_dir, "train")  # before SB3 opens its TensorBoard writer
    try:
        objective = training.run(run_dir)
        if wandb_run is not None:
            wandb_run.log_files([run_dir / "model.zip", run_dir / "gait.json"])
    finally:
        if wandb_run is not None:
            wandb_run.finish()
    log.info(f"cpgquad-train: done, mean return of the last episodes {objective:.3f} ({run_dir})")
    return objective


if __name__ == "__main__":
    main()

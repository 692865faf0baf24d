"""``cpgquad-train``: train DualSAC or SB3 SAC on one morphology (the runs of Fig. 7), e.g.

cpgquad-train agent=sac env=vanilla morphology.hind_leg_length=1.2 total_timesteps=200000 seed=1

The run folder receives ``model.zip``, ``episodes.csv`` and ``tensorboard/``
(:mod:`cpgquad.training`).
"""

from __future__ import annotations

from pathlib import Path

import hydra
from omegaconf import DictConfig

from cpgquad.apps import output_dir
from cpgquad.apps.errors import report_bad_input
from cpgquad.config import make_training, register_all

register_all()


@hydra.main(version_base="1.3", config_path="../conf", config_name="train")
@report_bad_input("cpgquad-train")
def main(cfg: DictConfig) -> Path:
    training = make_training(cfg)
    run_dir = output_dir()
    print(f"cpgquad-train: run folder {run_dir}, device {training.agent.torch_device}")
    return training.run(run_dir)


if __name__ == "__main__":
    main()

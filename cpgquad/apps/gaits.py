"""``cpgquad-gaits``: gaits on one morphology (paper §V-C, Tables II-III, Fig. 8), e.g.

cpgquad-gaits mode=classical morphology.front_leg_length=0.9 morphology.hind_leg_length=1.1
cpgquad-gaits mode=pso pso.particles=30 pso.iterations=100 workers=2
cpgquad-gaits mode=policy policy.path=outputs/train/dual_sac_cpg/<date>/model.zip

What the run folder receives: :mod:`cpgquad.gaits.experiment`.
"""

from __future__ import annotations

import logging

import hydra
from omegaconf import DictConfig

from cpgquad.apps import output_dir
from cpgquad.apps.errors import report_bad_input, report_bad_overrides
from cpgquad.config import make_gait_experiment, make_wandb_run, register_all

register_all()


@report_bad_overrides("cpgquad-gaits")
@hydra.main(version_base="1.3", config_path="../conf", config_name="gaits")
@report_bad_input("cpgquad-gaits")
def main(cfg: DictConfig) -> float:
    """Run the gait experiment; returns the best mean distance (m), for optimising sweepers."""
    run_dir, log = output_dir(), logging.getLogger("cpgquad.gaits")
    experiment = make_gait_experiment(cfg)  # checks everything before any work starts
    log.info(f"cpgquad-gaits: run folder {run_dir}")
    wandb_run = make_wandb_run(cfg, run_dir, "gaits")
    try:
        rows = experiment.run(run_dir)
        if wandb_run is not None:  # the results and the recorded videos (record=true)
            results = [run_dir / "gait.json", run_dir / "gaits.csv", run_dir / "contacts.csv"]
            videos = sorted(run_dir.glob("*.gif"))
            wandb_run.log_videos(videos)
            wandb_run.log_files([*results, *videos], kind="gaits")
    finally:
        if wandb_run is not None:
            wandb_run.finish()
    for row in rows:
        fell = f", {row['fell']} fell" if row["fell"] else ""
        log.info(
            f"{row['gait']:>8}: distance {row['distance']:+.3f} +- {row['distance_sd']:.3f} m, "
            f"energy {row['energy']:.1f}, return {row['return']:.1f} (means of {row['seeds']} "
            f"evaluation rollouts of {row['steps']} steps{fell})"
        )
    return max(float(row["distance"]) for row in rows)


if __name__ == "__main__":
    main()

# cpgquad-train: train one learner on one morphology (the runs behind Fig. 7), e.g.
#   cpgquad-train agent=sac env=vanilla morphology.front_leg_length=1.2 total_timesteps=200000
defaults:
  - train_schema
  - robot: mg90s_pla
  - cpg: paper
  - sim: pybullet
  - env: cpg
  - morphology: nominal
  - calibrated: null   # a cpgquad-calibrate fit (conf/calibrated/, or --config-dir <run> calibrated=fit)
  - agent: dual_sac
  - _self_

total_timesteps: 100000  # env steps (RL steps of the chosen env)
seed: 0
progress_bar: false
verbose: 0
log_interval: 4          # episodes between SB3 log dumps (TensorBoard, stdout if verbose)
torch_threads: 1         # intra-op threads; 1 avoids thread contention on shared machines and
                         # in parallel multiruns (null: torch's default, one per core)

hydra:
  run:
    dir: outputs/train/${agent.name}_${env.kind}/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: multirun/train/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}

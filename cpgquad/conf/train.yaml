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
  - logger: none       # tensorboard/ is always written; wandb: also a W&B run syncing it
  - _self_

total_timesteps: 100000  # env steps (RL steps of the chosen env)
seed: 0
progress_bar: false      # SB3's tqdm bar; off so that logs and multirun output stay readable
verbose: 1               # SB3's progress rows (rollout/, train/) every log_interval episodes
log_interval: 4          # episodes between SB3 log dumps (TensorBoard, stdout if verbose)
eval_freq: 10000         # env steps between EvalCallback runs (eval/: evaluations.npz,
                         # best_model.zip), as rl-zoo's --eval-freq; 0: no evaluation
eval_episodes: 3         # deterministic episodes per evaluation (the reset seed varies the CPG start)
save_freq: 0             # env steps between CheckpointCallback saves into checkpoints/ (rl-zoo's
                         # --save-freq); 0: only the final model.zip
torch_threads: 1         # intra-op threads; 1 avoids thread contention on shared machines and
                         # in parallel multiruns (null: torch's default, one per core)
evaluation_steps: 100    # env=cpg: RL steps of each of the 5 evaluation rollouts of the learned
                         # gait (10 s at cpg=paper, as the gait tables; evaluation.csv)
gait_steps: 20           # RL steps whose circular mean of phases is the learned gait (as coopt)
probe_every: 10000       # env=cpg: RL steps between probes of the learned gait (probes.csv), as
                         # eval_freq; 0: at the end only. A probe is ~820 RL steps of rollouts
                         # (5 x 100 evaluation, 3 x 100 validation, 20 read-out): ~2 % of 10000
validation_seeds: 3      # env=cpg: seeds (20000..) each probed gait is also scored on; the run keeps
                         # the best probe by them (gait.json, evaluation.csv, kept_model.zip): the
                         # learned gait swings by metres between probes. 0: the final policy's gait

hydra:
  help:  # --help: this app's own description and groups (Hydra's default lists every group)
    app_name: cpgquad-train
    template: |-
      cpgquad-train: train one learner on one body (the runs of Fig. 7): DualSAC or SB3's SAC, on
      the CPG env (4 phases per cycle) or the vanilla env (4 joint targets per mini-step). The
      run folder receives model.zip, episodes.csv, tensorboard/ and, with eval_freq and save_freq,
      eval/ and checkpoints/; logger=wandb adds a W&B run (wandb/) with the model and gait.json.

      Config groups (group=option): agent (dual_sac, dual_sac_paper, sac, sac_paper), env (cpg,
      vanilla), logger (none, tensorboard, wandb), cpg (paper, mg90s), morphology (nominal), sim
      (pybullet, pybullet_fast), robot (mg90s_pla), hydra/launcher (joblib, submitit_local, slurm),
      calibrated () (no option ships: a cpgquad-calibrate fit, --config-dir <run folder>
      calibrated=fit)

      Set any key as key=value; -m runs a sweep (-m hydra/sweeper=cpgquad_optuna optimises the
      returned objective). The composed config:

      $CONFIG
      Hydra's own options: --hydra-help
  run:
    dir: outputs/train/${agent.name}_${env.kind}/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: multirun/train/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}

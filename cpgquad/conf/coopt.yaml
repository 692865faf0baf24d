# cpgquad-coopt: Algorithm 1 (co-optimisation of morphology and gait). Examples:
#   cpgquad-coopt experiment=quick
#   cpgquad-coopt -m optimizer=bo seed=0,1,2 hydra/launcher=joblib
#   cpgquad-coopt resume=outputs/coopt/2026-12-14_22-00-00
defaults:
  - coopt_schema
  - _self_
  - robot: mg90s_pla
  - cpg: paper
  - sim: pybullet
  - env: cpg
  - morphology: nominal
  - agent: dual_sac
  - optimizer: bo
  - logger: none
  - calibrated: null   # a cpgquad-calibrate fit (conf/calibrated/, or --config-dir <run> calibrated=fit)
  - experiment: null   # quick | smoke | paper: overrides everything above

seed: 0
iterations: 30              # outer iterations after the initial (hand-set) morphologies
initial_morphologies:       # the paper's five hand-set bodies that initialise the dual networks
  - [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]   # nominal
  - [1.0, 1.0, 0.9, 1.0, 1.1, 1.0]   # hind legs longer
  - [1.0, 1.0, 1.1, 1.0, 0.9, 1.0]   # front legs longer
  - [0.9, 0.9, 1.0, 1.1, 1.0, 1.1]   # small body, thick legs
  - [1.1, 1.1, 1.0, 0.9, 1.0, 0.9]   # large body, thin legs
training:
  steps_per_morphology: 1000  # RL steps on each body: one Table-I episode (our reading of Alg. 1)
  initial_steps_per_morphology: null  # RL steps on each hand-set body; null: steps_per_morphology
  episode_steps: 1000         # horizon (Table I)
  progress_bar: false
evaluation:
  horizon: 1000               # RL steps of a candidate's pi_pop rollout (Table I's horizon)
  discount: 0.99              # gamma of eq 30
  workers: 2                  # processes stepping candidates (0: in the main process)
  gait_steps: 20              # RL steps of pi_ind whose circular mean of phases is the learned gait
  gait_rollout_steps: 100     # RL steps of each rollout scoring a learned gait (as cpgquad-train)
  probe_every: 250            # RL steps of a body's training between probes of pi_ind's gait (0: end)
  validation_seeds: 3         # rollouts (seeds 20000..) scoring each probe; the body keeps the best
                              # (phase_*, gait.json; the gait swings by metres between probes) and
                              # scores it on the 5 evaluation seeds (gait_distance). 0: final gait
torch_threads: 1
trust: false                # true only for a run folder from a trusted source: lets the pickled
                            # entries of its model.zip run (never needed for folders cpgquad wrote)
resume: null                # a run folder to continue

hydra:
  help:  # --help: this app's own description and groups (Hydra's default lists every group)
    app_name: cpgquad-coopt
    template: |-
      cpgquad-coopt: co-optimise the body (six scale factors) and the gait (four CPG phases) of
      the four-servo quadruped, Algorithm 1 of Chen et al.: DualSAC trains on each body, a
      searcher (GP-UCB by default) proposes the next body from pi_pop rollouts, and the run folder
      collects iterations.csv, candidates.csv, gait.json, optuna.journal and checkpoints.
      resume=<run folder> continues a stopped run.

      Config groups (group=option): experiment (smoke, quick, paper), optimizer (bo, uniform, pso,
      coadapt), logger (none, tensorboard, wandb), agent (dual_sac, dual_sac_paper), cpg (paper,
      mg90s), env (cpg), morphology (nominal), sim (pybullet, pybullet_fast), robot (mg90s_pla),
      hydra/launcher (joblib, submitit_local, slurm), calibrated () (no option ships: a
      cpgquad-calibrate fit, --config-dir <run folder> calibrated=fit)

      Set any key as key=value; -m runs a sweep (-m hydra/sweeper=cpgquad_optuna optimises the
      returned objective). The composed config:

      $CONFIG
      Hydra's own options: --hydra-help
  run:
    dir: outputs/coopt/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: multirun/coopt/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}

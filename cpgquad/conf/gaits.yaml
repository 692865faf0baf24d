# cpgquad-gaits: gaits on one morphology (§V-C, Tables II-III), e.g.
#   cpgquad-gaits mode=classical morphology.hind_leg_length=1.2
#   cpgquad-gaits mode=pso pso.particles=30 pso.iterations=100
#   cpgquad-gaits mode=policy policy.path=outputs/train/.../model.zip
# Writes gaits.csv (one row per evaluated gait: distance, energy and return are means over the
# evaluation seeds 10000, 10001, ..., with their sd), contacts.csv (stance per leg and mini-step),
# gait.json (the gait with the best mean distance) and, with record=true, <gait>.gif into the
# Hydra run folder.
defaults:
  - gaits_schema
  - robot: mg90s_pla
  - cpg: paper
  - sim: pybullet
  - env: cpg
  - morphology: nominal
  - calibrated: null   # a cpgquad-calibrate fit (conf/calibrated/, or --config-dir <run> calibrated=fit)
  - logger: none       # wandb: a W&B run: the GIFs as videos, them and the tables as an artifact
  - _self_

mode: classical      # classical | pso | policy
gait: all            # classical mode: walk | trot | pace | all
steps: 100           # RL steps (CPG cycles, 0.1 s each) per rollout
seed: 0              # reset seed of the PSO search's rollouts (one each), contacts.csv and the
                     # GIFs (the CPG's initial phases follow from it); not an evaluation seed
evaluation_seeds: 5  # gaits.csv's rollouts per gait (>= 5), reset with seeds 10000, 10001, ...
workers: 2           # rollout worker processes (0: in this process)
pso:
  particles: 30
  iterations: 100
  seed: 0
  seed_classical: true  # put walk, trot and pace on the first particles of generation 0
  validation_seeds: 0   # > 0: also a row pso_validated, the best of the search's validation_top
  validation_top: 10    # best gaits on that many seeds 20000, 20001, ... (the search's best on
                        # its one rollout seed can be a gait that seed favours: see REPRODUCTION)
  validation_separation: 0.3  # rad: each of those gaits this far from the others on some leg
                              # (a converged swarm's best trials are one gait)
policy:
  path: null         # model.zip (DualSAC or SAC trained on env=cpg) or gait.json
  network: individual  # DualSAC network: individual | population
  gait_steps: 20     # RL steps whose circular mean of phases is the learned gait (as coopt's)
  trust: false       # true only for a zip from a trusted source: lets its pickled entries run
contact_cycles: 4    # cycles of foot contacts written to contacts.csv per gait
contact_warmup: 10   # cycles played before they are recorded
record: false        # write <gait>.gif of each gait, rendered headless
record_steps: 20     # RL steps in the video
record_every: 8      # mini-steps per frame: N / 8 = 3 frames per cycle, 30 fps at 10 Hz
torch_threads: 1     # mode=policy: intra-op threads of the network (1 suits shared machines)

hydra:
  help:  # --help: this app's own description and groups (Hydra's default lists every group)
    app_name: cpgquad-gaits
    template: |-
      cpgquad-gaits: evaluate gaits on one body (Tables II-III, Fig. 8): the classical walk, trot
      and pace, a PSO search over the four phases (mode=pso), or a trained policy or gait.json
      (mode=policy). The run folder receives gaits.csv (each gait's distance, energy and return:
      means and sd over evaluation_seeds rollouts reset with seeds 10000 on), contacts.csv,
      gait.json (the best mean distance) and, with record=true, a GIF per gait; logger=wandb
      uploads them as a W&B artifact.

      Config groups (group=option): cpg (paper, mg90s), env (cpg), morphology (nominal), sim
      (pybullet, pybullet_fast), robot (mg90s_pla), logger (none, tensorboard, wandb),
      hydra/launcher (joblib, submitit_local, slurm), calibrated () (no option ships: a
      cpgquad-calibrate fit, --config-dir <run folder> calibrated=fit)

      Set any key as key=value; -m runs a sweep (-m hydra/sweeper=cpgquad_optuna optimises the
      returned objective). The composed config:

      $CONFIG
      Hydra's own options: --hydra-help
  run:
    dir: outputs/gaits/${mode}/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: multirun/gaits/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}

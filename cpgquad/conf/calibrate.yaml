# cpgquad-calibrate: fit uncertain model parameters to a real robot's measured gait speeds, e.g.
#   cpgquad-calibrate                                   # the paper's robot (conf/calibration/)
#   cpgquad-calibrate target=my_robot.yaml trials=100 '+parameters.cpg.R={low: 0.3, high: 0.5}'
# Writes optuna.journal, trials.csv, fit.csv and calibrated/fit.yaml into the run folder; the
# other apps then take the fit: cpgquad-gaits --config-dir <run folder> calibrated=fit
defaults:
  - calibrate_schema
  - robot: mg90s_pla   # the start model; each measurement sets its own cpg.f
  - cpg: paper
  - sim: pybullet
  - env: cpg
  - morphology: nominal
  - calibrated: null   # a cpgquad-calibrate fit (conf/calibrated/, or --config-dir <run> calibrated=fit)
  - _self_

target: paper_robot  # a YAML file of measurements, or a shipped one: conf/calibration/<name>.yaml
parameters:          # {group: {field: {low, high, log}}} of robot, sim or cpg: the uncertain ones
  sim:               # (add one: '+parameters.robot.servo_max_velocity={low: 5, high: 12}',
                     #  drop one: '~parameters.cpg')
    lateral_friction: {low: 0.2, high: 1.2}  # foot-floor Coulomb friction: PLA on floors from
                                              # polished tile (~0.2) to a rubber mat (~1)
  cpg:
    X: {low: -0.1, high: 0.1}  # rad; the offset the legs really hang at: a servo horn's spline
                               # steps 360/20 = 18 deg, so a leg can sit up to ~0.1 rad off
trials: 40           # Optuna trials; each simulates every measurement once (~12 s for the 9 of
                     # paper_robot on a loaded core): a 2-3 parameter TPE fit settles by ~30
sampler: tpe         # tpe | gp | random, all seeded: TPE suits a few parameters and tens of trials
seed: 0              # sampler seed and every rollout's reset seed
seconds: 5.0         # s simulated per measurement (50 cycles at 10 Hz): the start transient
                     # (~1 s) is a small part of it
speed_floor: 1.0     # cm/s; speed errors are relative to max(|measured|, this): slow gaits count
                     # in absolute terms instead of blowing up relative errors of ~0.2 cm/s
pitch_scale: 5.0     # deg; a 5 deg pitch error weighs like a 100 % speed error
workers: 0           # rollout worker processes (0: in this process; start-up costs ~1 s each)
timeout: null        # s of wall time after which no new trial starts (null: all trials); for
                     # shared machines, where a trial's wall time is anyone's guess

hydra:
  help:  # --help: this app's own description and groups (Hydra's default lists every group)
    app_name: cpgquad-calibrate
    template: |-
      cpgquad-calibrate: fit a few uncertain model parameters (by default foot-floor friction and
      the CPG offset X) to the gait speeds measured on a real robot, with Optuna. target= names
      the measurements (a YAML file; the default is the paper's robot); parameters= declares what
      is fitted and in which range. The run folder receives optuna.journal, trials.csv, fit.csv
      and calibrated/fit.yaml, which the other apps take: --config-dir <run folder> calibrated=fit.

      Config groups (group=option): robot (mg90s_pla), cpg (paper, mg90s), sim (pybullet,
      pybullet_fast), env (cpg), morphology (nominal), hydra/launcher (joblib, submitit_local,
      slurm), calibrated () (no option ships: a cpgquad-calibrate fit, --config-dir <run folder>
      calibrated=fit)

      Set any key as key=value. The composed config:

      $CONFIG
      Hydra's own options: --hydra-help
  run:
    dir: outputs/calibrate/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: multirun/calibrate/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}

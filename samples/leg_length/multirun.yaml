hydra:
  run:
    dir: outputs/gaits/${mode}/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: /work/runs/s16/leg_length_fine
    subdir: ${hydra.job.num}
  launcher:
    _target_: hydra._internal.core_plugins.basic_launcher.BasicLauncher
  sweeper:
    _target_: hydra._internal.core_plugins.basic_sweeper.BasicSweeper
    max_batch_size: null
    params: null
  help:
    app_name: cpgquad-gaits
    header: '${hydra.help.app_name} is powered by Hydra.

      '
    footer: 'Powered by Hydra (https://hydra.cc)

      Use --hydra-help to view Hydra specific help

      '
    template: 'cpgquad-gaits: evaluate gaits on one body (Tables II-III, Fig. 8):
      the classical walk, trot

      and pace, a PSO search over the four phases (mode=pso), or a trained policy
      or gait.json

      (mode=policy). The run folder receives gaits.csv (each gait''s distance, energy
      and return:

      means and sd over evaluation_seeds rollouts reset with seeds 10000 on), contacts.csv,

      gait.json (the best mean distance) and, with record=true, a GIF per gait; logger=wandb

      uploads them as a W&B artifact.


      Config groups (group=option): cpg (paper, mg90s), env (cpg), morphology (nominal),
      sim

      (pybullet), robot (mg90s_pla), logger (none, tensorboard, wandb), hydra/launcher
      (joblib,

      submitit_local, slurm), calibrated () (no option ships: a cpgquad-calibrate
      fit,

      --config-dir <run folder> calibrated=fit)


      Set any key as key=value; -m runs a sweep (-m hydra/sweeper=cpgquad_optuna optimises
      the

      returned objective). The composed config:


      $CONFIG

      Hydra''s own options: --hydra-help'
  hydra_help:
    template: 'Hydra (${hydra.runtime.version})

      See https://hydra.cc for more info.


      == Flags ==

      $FLAGS_HELP


      == Configuration groups ==

      Compose your configuration from those groups (For example, append hydra/job_logging=disabled
      to command line)


      $HYDRA_CONFIG_GROUPS


      Use ''--cfg hydra'' to Show the Hydra config.

      '
    hydra_help: ???
  hydra_logging:
    version: 1
    formatters:
      simple:
        format: '[%(asctime)s][HYDRA] %(message)s'
    handlers:
      console:
        class: logging.StreamHandler
        formatter: simple
        stream: ext://sys.stdout
    root:
      level: INFO
      handlers:
      - console
    loggers:
      logging_example:
        level: DEBUG
    disable_existing_loggers: false
  job_logging:
    version: 1
    formatters:
      simple:
        format: '[%(asctime)s][%(name)s][%(levelname)s] - %(message)s'
    handlers:
      console:
        class: logging.StreamHandler
        formatter: simple
        stream: ext://sys.stdout
      file:
        class: logging.FileHandler
        formatter: simple
        filename: ${hydra.runtime.output_dir}/${hydra.job.name}.log
    root:
      level: INFO
      handlers:
      - console
      - file
    disable_existing_loggers: false
  env: {}
  mode: MULTIRUN
  searchpath: []
  callbacks: {}
  output_subdir: .hydra
  overrides:
    hydra:
    - hydra.sweep.dir=/work/runs/s16/leg_length_fine
    - hydra.mode=MULTIRUN
    task:
    - mode=classical
    - workers=0
    - steps=100
    - evaluation_seeds=10
    - contact_cycles=1
    - contact_warmup=0
    - sim=pybullet_fine
    - morphology.front_leg_length=0.8,0.9,1.0,1.1,1.2
    - morphology.hind_leg_length=0.8,0.9,1.0,1.1,1.2
  job:
    name: gaits
    chdir: null
    override_dirname: contact_cycles=1,contact_warmup=0,evaluation_seeds=10,mode=classical,morphology.front_leg_length=0.8,0.9,1.0,1.1,1.2,morphology.hind_leg_length=0.8,0.9,1.0,1.1,1.2,sim=pybullet_fine,steps=100,workers=0
    id: ???
    num: ???
    config_name: gaits
    env_set: {}
    env_copy: []
    config:
      override_dirname:
        kv_sep: '='
        item_sep: ','
        exclude_keys: []
  runtime:
    version: 1.3.8
    version_base: '1.3'
    cwd: /work/wt/s16
    config_sources:
    - path: hydra.conf
      schema: pkg
      provider: hydra
    - path: cpgquad.conf
      schema: pkg
      provider: main
    - path: ''
      schema: structured
      provider: schema
    output_dir: ???
    choices:
      logger: none
      calibrated: null
      morphology: nominal
      env: cpg
      sim: pybullet_fine
      cpg: paper
      robot: mg90s_pla
      hydra/env: default
      hydra/callbacks: null
      hydra/job_logging: default
      hydra/hydra_logging: default
      hydra/hydra_help: default
      hydra/help: default
      hydra/sweeper: basic
      hydra/launcher: basic
      hydra/output: default
  verbose: false
robot:
  body_length: 0.11
  body_width: 0.07
  body_height: 0.035
  body_density: 408.0
  leg_length: 0.05
  leg_radius: 0.005
  leg_density: 1240.0
  edge_offset: 0.01
  foot: flat
  servo: hobby
  servo_max_torque: 0.176
  servo_max_velocity: 10.47
  servo_lag: 0.01
  servo_deadband: 0.0079
  servo_frame_period_us: 20000
  joint_lower: -1.5707963267948966
  joint_upper: 1.5707963267948966
cpg:
  f: 10.0
  R: 0.4
  X: 0.04
  a_r: 20.0
  a_x: 20.0
  mu: 20.0
  dt: ${sim.dt}
sim:
  dt: 0.004166666666666667
  substeps: 20
  solver_iterations: 50
  gravity: -9.81
  lateral_friction: 0.5
  spinning_friction: 0.0
  rolling_friction: 0.0
  restitution: 0.0
  contact_erp: 0.2
  global_cfm: 0.0
  linear_damping: 0.0
  angular_damping: 0.0
  position_gain: 0.3
  velocity_gain: 1.0
  alpha1: 0.001
  alpha2: 0.05
  alive_bonus: 0.05
  max_tilt: 1.0
  min_height: 0.02
  settle_steps: 24
  spawn_clearance: 0.002
env:
  kind: cpg
  max_episode_steps: null
morphology:
  body_width: 1.0
  body_length: 1.0
  front_leg_length: 1.0
  front_leg_radius: 1.0
  hind_leg_length: 1.0
  hind_leg_radius: 1.0
  bounds:
    body_width:
    - 0.8
    - 1.2
    body_length:
    - 0.8
    - 1.2
    front_leg_length:
    - 0.8
    - 1.2
    front_leg_radius:
    - 0.8
    - 1.2
    hind_leg_length:
    - 0.8
    - 1.2
    hind_leg_radius:
    - 0.8
    - 1.2
logger:
  kind: none
  project: cpgquad
  entity: null
  group: null
  mode: null
mode: classical
gait: all
steps: 100
seed: 0
evaluation_seeds: 10
workers: 0
pso:
  particles: 30
  iterations: 100
  seed: 0
  seed_classical: true
  validation_seeds: 0
  validation_top: 10
  validation_separation: 0.3
policy:
  path: null
  network: individual
  gait_steps: 20
  trust: false
contact_cycles: 1
contact_warmup: 0
record: false
record_steps: 20
record_every: 8
torch_threads: 1

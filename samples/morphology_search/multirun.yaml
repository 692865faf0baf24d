hydra:
  run:
    dir: outputs/coopt/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: /work/runs/cmp5
    subdir: ${hydra.job.num}
  launcher:
    _target_: hydra_plugins.hydra_joblib_launcher.joblib_launcher.JoblibLauncher
    n_jobs: 2
    backend: null
    prefer: processes
    require: null
    verbose: 0
    timeout: null
    pre_dispatch: 2*n_jobs
    batch_size: auto
    temp_folder: null
    max_nbytes: null
    mmap_mode: r
  sweeper:
    _target_: hydra._internal.core_plugins.basic_sweeper.BasicSweeper
    max_batch_size: null
    params: null
  help:
    app_name: ${hydra.job.name}
    header: '${hydra.help.app_name} is powered by Hydra.

      '
    footer: 'Powered by Hydra (https://hydra.cc)

      Use --hydra-help to view Hydra specific help

      '
    template: '${hydra.help.header}

      == Configuration groups ==

      Compose your configuration from those groups (group=option)


      $APP_CONFIG_GROUPS


      == Config ==

      Override anything in the config (foo.bar=value)


      $CONFIG


      ${hydra.help.footer}

      '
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
    - hydra/launcher=joblib
    - hydra.launcher.n_jobs=2
    - hydra.sweep.dir=/work/runs/cmp5
    - hydra.mode=MULTIRUN
    task:
    - experiment=quick
    - optimizer=bo,uniform,pso,coadapt
    - seed=1,2,3,4
    - evaluation.workers=1
  job:
    name: coopt
    chdir: null
    override_dirname: evaluation.workers=1,experiment=quick,optimizer=bo,uniform,pso,coadapt,seed=1,2,3,4
    id: ???
    num: ???
    config_name: coopt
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
    cwd: /work/runs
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
      experiment: quick
      logger: none
      optimizer: bo
      experiment/optimizer@optimizer: quick/bo
      agent: dual_sac
      morphology: nominal
      env: cpg
      sim: pybullet
      cpg: paper
      robot: mg90s_pla
      hydra/env: default
      hydra/callbacks: null
      hydra/job_logging: default
      hydra/hydra_logging: default
      hydra/hydra_help: default
      hydra/help: default
      hydra/sweeper: basic
      hydra/launcher: joblib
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
  servo_max_torque: 0.2
  servo_max_velocity: 10.47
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
  gravity: -9.81
  lateral_friction: 0.8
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
agent:
  name: dual_sac
  learning_rate: 0.0003
  buffer_size: 100000
  learning_starts: 200
  batch_size: 256
  tau: 0.005
  gamma: 0.99
  train_freq: 1
  gradient_steps: 1
  target_update_interval: 1
  ent_coef: auto
  net_arch:
  - 256
  - 256
  xi_features: null
  device: cpu
  pop_buffer_size: 1000000
  ind_pop_fraction: 0.0
optimizer:
  name: bo
  random_steps: 10
  bo_steps: 10
  beta: 6.635776
  batch_size: 2
logger:
  kind: none
  project: cpgquad
  entity: null
  group: null
  mode: null
seed: 0
iterations: 10
initial_morphologies:
- - 1.0
  - 1.0
  - 1.0
  - 1.0
  - 1.0
  - 1.0
- - 1.0
  - 1.0
  - 0.9
  - 1.0
  - 1.1
  - 1.0
- - 1.0
  - 1.0
  - 1.1
  - 1.0
  - 0.9
  - 1.0
- - 0.9
  - 0.9
  - 1.0
  - 1.1
  - 1.0
  - 1.1
- - 1.1
  - 1.1
  - 1.0
  - 0.9
  - 1.0
  - 0.9
training:
  steps_per_morphology: 1000
  episode_steps: 200
  progress_bar: false
evaluation:
  horizon: 100
  discount: 0.99
  workers: 1
  gait_steps: 20
torch_threads: 1
resume: null

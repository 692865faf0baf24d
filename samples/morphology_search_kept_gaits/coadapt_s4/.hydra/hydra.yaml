hydra:
  run:
    dir: outputs/coopt/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: /work/runs/fig5_s4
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
    app_name: cpgquad-coopt
    header: '${hydra.help.app_name} is powered by Hydra.

      '
    footer: 'Powered by Hydra (https://hydra.cc)

      Use --hydra-help to view Hydra specific help

      '
    template: 'cpgquad-coopt: co-optimise the body (six scale factors) and the gait
      (four CPG phases) of

      the four-servo quadruped, Algorithm 1 of Chen et al.: DualSAC trains on each
      body, a

      searcher (GP-UCB by default) proposes the next body from pi_pop rollouts, and
      the run folder

      collects iterations.csv, candidates.csv, gait.json, optuna.journal and checkpoints.

      resume=<run folder> continues a stopped run.


      Config groups (group=option): experiment (smoke, quick, paper), optimizer (bo,
      uniform,

      pso, coadapt), logger (none, tensorboard, wandb), agent (dual_sac), cpg (paper,
      mg90s),

      env (cpg), morphology (nominal), sim (pybullet), robot (mg90s_pla), hydra/launcher

      (joblib, submitit_local, slurm), calibrated () (no option ships: a cpgquad-calibrate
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
    - hydra/launcher=joblib
    - hydra.launcher.n_jobs=2
    - hydra.sweep.dir=/work/runs/fig5_s4
    - hydra.mode=MULTIRUN
    task:
    - experiment=quick
    - optimizer=coadapt
    - seed=4
    - evaluation.workers=1
  job:
    name: coopt
    chdir: null
    override_dirname: evaluation.workers=1,experiment=quick,optimizer=coadapt,seed=4
    id: coopt_3
    num: 3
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
    output_dir: /work/runs/fig5_s4/3
    choices:
      experiment: quick
      calibrated: null
      logger: none
      optimizer: coadapt
      experiment/optimizer@optimizer: quick/coadapt
      agent: dual_sac
      morphology: nominal
      env: cpg
      sim: pybullet
      cpg: mg90s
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

# cpgquad-urdf: write the URDF of one morphology into `out` and print its path.
defaults:
  - robot: mg90s_pla
  - sim: pybullet
  - morphology: nominal
  - calibrated: null   # a cpgquad-calibrate fit (conf/calibrated/, or --config-dir <run> calibrated=fit)
  - override hydra/job_logging: stdout
  - _self_

out: .

hydra:
  run:
    dir: .
  output_subdir: null
  job:
    chdir: false

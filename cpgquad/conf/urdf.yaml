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
  help:  # --help: this app's own description and groups (Hydra's default lists every group)
    app_name: cpgquad-urdf
    template: |-
      cpgquad-urdf: write the URDF of one body (six morphology scale factors applied to the
      nominal robot, eqs 1-10 of the paper) into out=<folder>; the file name depends on the body.

      Config groups (group=option): morphology (nominal), sim (pybullet, pybullet_fast), robot
      (mg90s_pla), calibrated () (no option ships: a cpgquad-calibrate fit, --config-dir <run
      folder> calibrated=fit)

      Set any key as key=value. The composed config:

      $CONFIG
      Hydra's own options: --hydra-help
  run:
    dir: .
  output_subdir: null
  job:
    chdir: false

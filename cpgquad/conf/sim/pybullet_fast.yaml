# PyBullet at a 1/1200 s physics step: conf/sim/pybullet.yaml with 5 physics steps per mini-step
# (a 20 ms servo frame is 24 of them): the default before 1/4800 s, at which most committed
# samples (searches, training runs, calibration) were made. An RL step costs about a third of the
# default's. On means over 80 rollout seeds only 4 of 9 (body, gait) distances are within 5 % of
# 1/2400 s (walk and pace up to 33 % off; studies/timestep_convergence.md section 4g), but every
# one of Table II's verdicts is the same as at the default (REPRODUCTION.md): use it to search
# and train fast, and the default for distances and close calls.
defaults:
  - pybullet
  - _self_

substeps: 5

# PyBullet at a 1/4800 s physics step: conf/sim/pybullet.yaml with 20 physics steps per mini-step.
# On means over 80 rollout seeds, 8 of 9 (body, gait) distances are within 5 % of 1/9600 s
# (large-body walk -7 %); at the default 1/1200 s only 4 of 9 are within 5 % of 1/2400 s
# (studies/timestep_convergence.md section 4g). An RL step costs 3.5x the default's: use it for
# a result's absolute distances and close calls, not to search or train.
defaults:
  - pybullet
  - _self_

substeps: 20

# PyBullet at a 1/4800 s physics step: conf/sim/pybullet.yaml with 20 physics steps per mini-step.
# On means over 40 rollout seeds, 8 of 9 (body, gait) distances are within 5 % of 1/9600 s
# (large-body walk -6.5 %); at the default 1/1200 s only 4 of 9 are within 5 % of 1/2400 s
# (studies/timestep_convergence.md section 4e). Every rollout and training step costs 4x the
# default's: use it to check a result's absolute distances, not to search or train.
defaults:
  - pybullet
  - _self_

substeps: 20

# @package _global_
# Seconds: the whole pipeline end to end on a toy budget (tests use it).
# Each optimizer's toy sizes are in experiment/optimizer/smoke/<optimizer>.yaml (optimizers
# have different option names; the optimizer's own file merges them in).
defaults:
  - override /sim: pybullet_fast  # 1/1200 s: a smoke run checks the pipeline, not the physics
iterations: 2
initial_morphologies:
  - [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
  - [1.0, 1.0, 0.9, 1.0, 1.1, 1.0]
training:
  steps_per_morphology: 24
  episode_steps: 12
evaluation:
  horizon: 4
  workers: 0
  gait_steps: 2
  gait_rollout_steps: 4
  probe_every: 12
agent:
  learning_starts: 8
  batch_size: 8
  buffer_size: 1000
  pop_buffer_size: 10000
  net_arch: [16, 16]

# @package _global_
# The README's main job: a real, small co-optimisation (about 10 minutes on 2 cores).
iterations: 10
training:
  steps_per_morphology: 1000   # RL steps on each body (5 hand-set + 10 searched = 15 bodies)
  episode_steps: 200           # 20 s episodes
evaluation:
  horizon: 100                 # 10 s pi_pop rollouts per candidate
  workers: 2
# search sizes per optimizer: experiment/optimizer/quick/<optimizer>.yaml
agent:
  learning_starts: 200
  buffer_size: 100000
  pop_buffer_size: 1000000

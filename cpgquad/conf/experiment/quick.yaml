# @package _global_
# The README's main job: a real, small co-optimisation (about 10 minutes on 2 cores).
defaults:
  # The servo-feasible CPG (4 Hz), so that the main job's gait.json goes straight to
  # cpgquad-export and the robot; the library's and the other apps' default stays the paper's.
  - override /cpg: mg90s
iterations: 10
training:
  steps_per_morphology: 1000   # RL steps on each body (5 hand-set + 10 searched = 15 bodies)
  episode_steps: 80            # 20 s episodes (one RL step = one 4 Hz cycle = 0.25 s)
evaluation:
  horizon: 40                  # 10 s pi_pop rollouts per candidate
  workers: 2
# search sizes per optimizer: experiment/optimizer/quick/<optimizer>.yaml
agent:
  learning_starts: 200
  buffer_size: 100000
  pop_buffer_size: 1000000

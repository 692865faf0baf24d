# @package _global_
# Table I: horizon 1000, D_ind 1e6, D_pop 1e7, 30 random + 30 BO steps, batch 256, [256, 256].
iterations: 100
training:
  steps_per_morphology: 1000   # one Table-I episode per body (our reading of Alg. 1); Coadaptation
                               # uses 100 episodes x 1000 steps (300 for the initial designs),
                               # ~3.5 h per body at the ~0.125 s of CPU per DualSAC RL step here
                               # at 1/1200 s (at the default 1/4800 s a searched body's
                               # iteration takes 1.4-1.6x as long: README, paper-scale study)
  initial_steps_per_morphology: null  # the same as later bodies (measured at quick scale only)
  episode_steps: 1000
evaluation:
  horizon: 1000
# the optimizers' own defaults are the paper's (BO: 30 random + 30 GP-UCB steps)
agent:
  buffer_size: 1000000
  pop_buffer_size: 10000000

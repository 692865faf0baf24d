# @package _global_
# The README's main job: a real, small co-optimisation (about 25 minutes on 2 quiet cores).
defaults:
  # The servo-feasible CPG (4 Hz), so that the main job's gait.json goes straight to
  # cpgquad-export and the robot; the library's and the other apps' default stays the paper's.
  - override /cpg: mg90s
  # 1/1200 s instead of the default 1/4800 s: at 4 Hz an RL step is 60 mini-steps, whose
  # physics costs 32.6 ms at 1/4800 s against 9.1 ms on a quiet machine (3.6x, python -m
  # benchmarks.step_cost --cpg-hz 4). At 4 Hz, 1/1200 s keeps every sign and each body's order
  # of the gaits, not every distance to 5 % (studies/timestep_convergence.md section 4f): check
  # a distance of the run's gait.json at the default with
  #   cpgquad-gaits mode=policy policy.path=<run>/gait.json cpg=mg90s
  - override /sim: pybullet_fast
iterations: 10
training:
  steps_per_morphology: 1000   # RL steps on each body (5 hand-set + 10 searched = 15 bodies);
                               # the kept gait (best probe by validation seeds) gains from 2000:
                               # 3.28 -> 3.61 m nominal, 3.70 -> 5.08 m on xi* (5 seeds,
                               # samples/learning_curves/curves_validation.csv), at twice the
                               # main job's time; Coadaptation trains 100 x 1000 steps per
                               # design: ~3.5 h here
  initial_steps_per_morphology: null  # same as later bodies: their pi_ind starts from pi_pop
                                      # and is ahead at the first probe, but still improves
                                      # to the last (REPRODUCTION.md, Fig. 5), so they get
                                      # no smaller budget
  episode_steps: 80            # 20 s episodes (one RL step = one 4 Hz cycle = 0.25 s)
evaluation:
  horizon: 40                  # 10 s pi_pop rollouts per candidate
  workers: 2
# search sizes per optimizer: experiment/optimizer/quick/<optimizer>.yaml
agent:
  learning_starts: 200
  buffer_size: 100000
  pop_buffer_size: 1000000

# Plain SB3 SAC with the paper's settings throughout (Fig. 7's CPG-SAC as published);
# agent=sac adds the measured learner set-up on the CPG env.
defaults:
  - sac_schema
  - _self_

name: sac_paper
learning_rate: 3.0e-4
buffer_size: 1000000
learning_starts: 100
batch_size: 256
tau: 0.005
gamma: 0.99
train_freq: 1
gradient_steps: 1
target_update_interval: 1
net_arch: [256, 256]
xi_features: null
device: auto              # CUDA when torch finds one, else CPU; or cpu, cuda, cuda:<index>

# The paper's set-up: learned entropy coefficient, the raw observation, SB3's i.i.d. warm-up,
# the env's box [-pi, pi], one decision per RL step.
ent_coef: auto
mask_position: false
warmup_hold: 1
phase_range: 1.0
relative_phases: false
decision_steps: 1

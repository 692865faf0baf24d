# DualSAC with the paper's settings throughout (Table I, SB3's SAC defaults), for reproduction;
# agent=dual_sac adds the measured learner set-up on the CPG env.
defaults:
  - dual_sac_schema
  - _self_

name: dual_sac_paper
learning_rate: 3.0e-4     # actor and critic
buffer_size: 1000000      # D_ind
pop_buffer_size: 10000000 # D_pop
ind_pop_fraction: 0.0     # share of D_pop in individual batches (ksluck/Coadaptation: 0.1)
learning_starts: 100      # uniform-random steps before the first update (not in the paper)
batch_size: 256
tau: 0.005                # target update weight
gamma: 0.99
train_freq: 1             # policy update every env step
gradient_steps: 1
target_update_interval: 1
net_arch: [256, 256]      # ReLU MLP of actor and critic (Fig. 4)
xi_features: null         # xi FC width; null: half of e_t, so e_t : xi = 2 : 1
device: auto              # CUDA when torch finds one, else CPU; or cpu, cuda, cuda:<index>

# The paper's set-up: learned entropy coefficient, the raw observation, SB3's i.i.d. warm-up,
# the env's box [-pi, pi], one decision per RL step.
ent_coef: auto
mask_position: false
warmup_hold: 1
phase_range: 1.0
relative_phases: false
decision_steps: 1

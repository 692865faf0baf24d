# Plain SB3 SAC with the same networks (Fig. 4 encoder + MLP): the single-network baseline.
defaults:
  - sac_schema
  - _self_

name: sac
learning_rate: 3.0e-4
buffer_size: 1000000
learning_starts: 100
batch_size: 256
tau: 0.005
gamma: 0.99
train_freq: 1
gradient_steps: 1
target_update_interval: 1
ent_coef: auto
net_arch: [256, 256]
xi_features: null
device: auto              # CUDA when torch finds one, else CPU; or cpu, cuda, cuda:<index>

# DualSAC (paper §IV-B): population + individual networks and buffers; Table I values.
defaults:
  - dual_sac_schema
  - _self_

name: dual_sac
learning_rate: 3.0e-4     # actor and critic
buffer_size: 1000000      # D_ind
pop_buffer_size: 10000000 # D_pop
ind_pop_fraction: 0.0     # share of D_pop in individual batches (ksluck/Coadaptation: 0.1)
learning_starts: 100      # uniform-random steps before the first update (not in the paper)
batch_size: 256
tau: 0.005                # target update weight
gamma: 0.99               # 0 and 0.5 were no better (kept gait, 3 seeds x 2 bodies:
                          # samples/learning_curves/curves_gamma.csv)
train_freq: 1             # policy update every env step
gradient_steps: 1         # per RL step; 4 were no better (kept gait, 3 seeds x 2 bodies) at
                          # twice the cost: samples/learning_curves/curves_validation.csv
target_update_interval: 1
net_arch: [256, 256]      # ReLU MLP of actor and critic (Fig. 4)
xi_features: null         # xi FC width; null: half of e_t, so e_t : xi = 2 : 1
device: auto              # CUDA when torch finds one, else CPU; or cpu, cuda, cuda:<index>

# The learner's set-up on the CPG env (agent=dual_sac_paper / sac_paper switch it off).
# Chosen on the nominal body (old physics, 100-step distance over 5 evaluation seeds): with
# the paper's set-up the learned phases stay at the initial mean [0, 0, 0, 0]. On the current
# physics (samples/learning_curves/, 3 seeds x 4 bodies, 2000 RL steps) the paper's set-up still
# stays there; this one leaves it and is level with pace on the nominal body, behind PSO everywhere.
ent_coef: "0.01"          # fixed, ksluck/Coadaptation's value; SB3's learned coefficient
                          # (init 1.0) was still 0.24-0.30 after 5k steps, keeping the policy
                          # wide and the critic flat across gaits. Kept gait at 2000 RL steps on
                          # xi* and nominal (curves_entropy.csv): 0.003 level, 0.03 and 0.1 worse
                          # on both bodies, learned from 0.01 (auto_0.01) better on one, worse on
                          # the other, neither significant
mask_position: true       # x, y grow with the distance walked: values training never saw
warmup_hold: 10           # each random warm-up gait held 10 RL steps: the reward settles 2-5
                          # steps after a gait change, so i.i.d. draws fill the buffer with
                          # transients only
phase_range: 1.5          # actor box [-1.5 pi, 1.5 pi] wrapped onto the circle: trot and pace
                          # need +-pi, the edge of the paper's box where tanh saturates
relative_phases: false    # 4 absolute phases; 3 relative to FL were no better (kept gait, 3 seeds
                          # x 2 bodies: samples/learning_curves/curves_options.csv)
decision_steps: 1         # one learner action per RL step (k > 1: held k steps, gamma**k); 2 (same
                          # runs) and 5 (curves_held.csv) were no better

# Co-adaptation (Luck et al. 2019): PSO over xi on the learned surrogate
# mean_s min(Q1, Q2)_pop(s_xi, mu_pop(s_xi)), start states s from D_pop; no rollouts.
defaults:
  - coadapt_schema
  - _self_
  - optional /experiment/optimizer@_here_: ${experiment}/coadapt  # experiment-specific sizes

name: coadapt
particles: 100        # original 700; 100 x 30 measured 42 s per outer iteration on 2 busy cores
generations: 30       # original 250; 700 x 250 takes hours here (PSOSampler rescans trials per ask)
start_states: 32      # as the original: states per particle, drawn from D_pop each iteration
w: 0.7298             # inertia: Clerc & Kennedy's constriction constant
c1: 1.49618           # pull to the particle's best (Clerc & Kennedy)
c2: 1.49618           # pull to the swarm's best (Clerc & Kennedy)
velocity_clamp: 0.5   # vmax = half of each factor's range (Eberhart & Shi 2000)

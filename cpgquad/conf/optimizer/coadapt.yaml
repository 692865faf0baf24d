# Co-adaptation (Luck et al. 2019): PSO over xi on the learned surrogate
# mean_s min(Q1, Q2)_pop(s_xi, mu_pop(s_xi)), start states s from D_pop; no rollouts.
defaults:
  - coadapt_schema
  - _self_
  - optional /experiment/optimizer@_here_: ${experiment}/coadapt  # experiment-specific sizes

name: coadapt
particles: 100        # original 700: on trained critics 50 x 20 already finds the value 700 x 250
generations: 30       # finds (both at a box corner), in 1/40 of the time; benchmarks/coadapt_tradeoff.py
start_states: 32      # as the original: states per particle, drawn from D_pop each iteration
w: 0.7298             # inertia: Clerc & Kennedy's constriction constant
c1: 1.49618           # pull to the particle's best (Clerc & Kennedy)
c2: 1.49618           # pull to the swarm's best (Clerc & Kennedy)
velocity_clamp: 0.5   # vmax = half of each factor's range (Eberhart & Shi 2000)

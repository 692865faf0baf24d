# Bayesian optimisation with GP-UCB (eq 31); a fresh GP every outer iteration.
defaults:
  - bo_schema
  - _self_
  - optional /experiment/optimizer@_here_: ${experiment}/bo  # experiment-specific sizes

name: bo
random_steps: 30   # Table I: random exploration steps
bo_steps: 30       # Table I: Bayesian optimisation steps
beta: 6.635776     # eq 31's beta; beta^(1/2) = 2.576 (bayes_opt's default kappa)
batch_size: 2      # BO points proposed per round (constant liar) so both cores evaluate
# The acquisition's maximum (bayes_opt's n_random, n_smart): the best of acquisition_samples
# uniform points, then L-BFGS-B from the acquisition_restarts best of them. bayes_opt's
# defaults (10000, 10) put most of a suggestion into the ten restarts and the searcher at
# 0.18 of a quick search; with 2 restarts a GP-UCB pair costs 0.27 s instead of 0.95 s (share
# 0.06) and the searches find as good maxima: Hartmann-6 regret, paired over 10 seeds, quick
# -0.03 +- 0.08, paper +0.007 +- 0.006 (python -m benchmarks.gp_cost).
acquisition_samples: 10000
acquisition_restarts: 2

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

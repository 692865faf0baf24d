# One morphology drawn uniformly per outer iteration (Optuna RandomSampler), never evaluated:
# the paper's lower bound (§V-B). No options.
defaults:
  - uniform_schema
  - _self_
  - optional /experiment/optimizer@_here_: ${experiment}/uniform  # experiment-specific sizes

name: uniform

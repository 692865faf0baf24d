# cpgquad/QuadrupedCPG-v0: action = 4 oscillator phases; one step = one CPG cycle (eq 24).
defaults:
  - env_schema
  - _self_

kind: cpg
max_episode_steps: null  # null: the paper's horizon of 1000 RL steps (Table I)

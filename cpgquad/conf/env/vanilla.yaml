# cpgquad/Quadruped-v0: action = 4 joint targets per physics step (the "vanilla DRL" ablation).
defaults:
  - env_schema
  - _self_

kind: vanilla
max_episode_steps: null  # null: 1000 N physics steps, so both envs send the robot as many commands

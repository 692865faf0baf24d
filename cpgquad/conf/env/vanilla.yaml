# cpgquad/Quadruped-v0: action = 4 joint targets per mini-step of sim.dt (the "vanilla DRL"
# ablation; each mini-step is sim.substeps physics steps).
defaults:
  - env_schema
  - _self_

kind: vanilla
max_episode_steps: null  # null: 1000 N mini-steps, so both envs send the robot as many commands

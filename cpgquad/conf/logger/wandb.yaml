# Weights & Biases: offline unless WANDB_MODE (or logger.mode) says otherwise; sync later with
# `wandb sync <run folder>/wandb/offline-run-*`. One W&B run per job, also in a multirun.
defaults:
  - logger_schema
  - _self_
kind: wandb
project: cpgquad
entity: null
group: null
mode: null

# TensorBoard: `tensorboard --logdir <run folder>/tensorboard`
defaults:
  - logger_schema
  - _self_
kind: tensorboard

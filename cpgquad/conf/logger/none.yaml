defaults:
  - logger_schema
  - _self_
kind: none

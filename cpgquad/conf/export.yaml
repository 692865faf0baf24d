# cpgquad-export: turn a gait into an Arduino sketch folder <out>/<name>/<name>.ino, e.g.
#   cpgquad-export source=runs/best/gait.json mode=cpg out=arduino
defaults:
  - export_schema
  - hardware: mg90s        # servo pins and calibration, conf/hardware/
  - robot: mg90s_pla       # the joint range and servo speed the gait must stay within
  - override hydra/job_logging: stdout
  - _self_

source: ???      # a gait.json, or a run folder that holds one
mode: playback   # playback: the recorded cycle as a table | cpg: eq 22 integrated on the board
out: arduino     # parent folder of the sketch folder
name: null       # sketch name; null: the gait's name

hydra:
  run:
    dir: .
  output_subdir: null
  job:
    chdir: false

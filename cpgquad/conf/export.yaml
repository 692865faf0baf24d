# cpgquad-export: turn a gait into an Arduino sketch folder <out>/<name>/<name>.ino, e.g.
#   cpgquad-export source=runs/best/gait.json mode=cpg out=arduino
defaults:
  - export_schema
  - hardware: mg90s        # servo pins and calibration, conf/hardware/
  - robot: mg90s_pla       # the joint range and servo speed the gait must stay within
  - logger: none           # wandb: the sketch as a W&B artifact (see the help text)
  - override hydra/job_logging: stdout
  - _self_

source: ???      # a gait.json, or a run folder that holds one
mode: playback   # playback: the recorded cycle as a table | cpg: eq 22 integrated on the board
out: arduino     # parent folder of the sketch folder
name: null       # sketch name; null: the gait's name

hydra:
  help:  # --help: this app's own description and groups (Hydra's default lists every group)
    app_name: cpgquad-export
    template: |-
      cpgquad-export: turn a gait (a gait.json, or a run folder holding one) into an Arduino
      sketch for the ATmega328P and four MG90S servos: <out>/<name>/<name>.ino with its headers.
      mode=playback loops the recorded cycle, mode=cpg runs the oscillators on the board. Gaits
      the servos cannot follow are refused before anything is written. logger=wandb logs the
      sketch folder as a W&B artifact (type sketch) from a W&B run of job type export, kept in
      the source's run folder (<run>/wandb/, synced with the run's own); a source run folder
      that logged to W&B gets it without logger=wandb (logger=none: not).

      Config groups (group=option): hardware (mg90s), robot (mg90s_pla), logger (none,
      tensorboard, wandb)

      Set any key as key=value. The composed config:

      $CONFIG
      Hydra's own options: --hydra-help
  run:
    dir: .
  output_subdir: null
  job:
    chdir: false

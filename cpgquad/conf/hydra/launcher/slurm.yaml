# SLURM through submitit: `cpgquad-coopt -m hydra/launcher=slurm hydra.launcher.partition=gpu ...`
# Set at least the partition; one job per multirun point, `array_parallelism` at once.
# Each job is one run folder (<sweep dir>/<job number>). If SLURM requeues a job (pre-emption,
# `scontrol requeue`, a time limit with max_num_timeout left), it starts again in that same
# folder and resumes from its last completed iteration, ending with the rows of an
# uninterrupted run (tests/test_slurm.py does this on a real cluster).
defaults:
  - submitit_slurm

partition: null          # your cluster's partition (sinfo lists them)
timeout_min: 720         # wall-time limit of each job, minutes
cpus_per_task: 3         # evaluation.workers + 1: the default 2 rollout workers and the learner
mem_gb: 8
gpus_per_node: 0         # the networks are small; CPU is enough
tasks_per_node: 1
array_parallelism: 32    # jobs of one multirun running at the same time
# A job that reaches timeout_min is requeued (submitit signals it signal_delay_s before the
# limit) and resumes; this many times per job, then it ends as timed out. submitit's default
# 0 would end it at the first limit. Pre-empted jobs are requeued whatever this says.
max_num_timeout: 3
setup: []                # shell lines run before each job, e.g. ["source ~/venvs/cpgquad/bin/activate"]

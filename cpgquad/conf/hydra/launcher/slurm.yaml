# SLURM through submitit: `cpgquad-coopt -m hydra/launcher=slurm hydra.launcher.partition=gpu ...`
# Set at least the partition; one job per multirun point, `array_parallelism` at once.
defaults:
  - submitit_slurm

partition: null          # your cluster's partition (sinfo lists them)
timeout_min: 720         # wall-time limit of each job, minutes
cpus_per_task: 4         # cores per job: evaluation.workers + 1 is a good fit
mem_gb: 8
gpus_per_node: 0         # the networks are small; CPU is enough
tasks_per_node: 1
array_parallelism: 32    # jobs of one multirun running at the same time
max_num_timeout: 3       # requeues of a job that hit its time limit or was pre-empted (submitit's
                         # checkpoint hook; 0 would drop it). The requeued job runs in the same
                         # job folder and continues from its last completed iteration.
setup: []                # shell lines run before each job, e.g. ["source ~/venvs/cpgquad/bin/activate"]

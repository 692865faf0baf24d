"""SLURM requeue: the one case where a fresh start in a folder holding a run continues it.

A requeued SLURM job (preemption, node failure, ``scontrol requeue``) runs its batch script
again from the top, with the same ``SLURM_JOB_ID`` and ``SLURM_RESTART_COUNT`` raised by one.
The command line carries no ``resume=``, so without this check the one-run-per-folder rule
would refuse the job that started the run. The run folder's ``job.json`` records the job id
the run started under (:data:`JOB_ID_KEY`).
"""

from __future__ import annotations

import json
import os
from pathlib import Path

JOB_FILE = "job.json"
JOB_ID_KEY = "slurm_job_id"


def slurm_job_id() -> str | None:
    """The SLURM job id of this process (``SLURM_JOB_ID``), or None outside SLURM."""
    return os.environ.get("SLURM_JOB_ID") or None


def is_slurm_requeue(run_folder: str | os.PathLike) -> bool:
    """True when this process is a requeued run of the SLURM job that started ``run_folder``.

    That is: ``SLURM_RESTART_COUNT`` > 0 and ``SLURM_JOB_ID`` equals the job id recorded in the
    folder's ``job.json``. Any other case (no SLURM, first start, another job, no or unreadable
    ``job.json``) is False.
    """
    try:
        restarts = int(os.environ.get("SLURM_RESTART_COUNT", "0"))
    except ValueError:
        return False
    job = slurm_job_id()
    if restarts <= 0 or job is None:
        return False
    try:
        recorded = json.loads((Path(run_folder) / JOB_FILE).read_text()).get(JOB_ID_KEY)
    except (OSError, ValueError, AttributeError):
        return False
    return recorded is not None and str(recorded) == job

"""Every benchmark runs end to end on its smallest sizes and prints its ratio last.

The numbers at these sizes mean nothing; what is checked is that a benchmark still runs against
the package as it is (a benchmark that breaks unnoticed cannot show a target) and that its last
line is ``<what> = <ratio>`` (or ``<what>: <ratio>``), as the README says of each of them.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SMALLEST = {
    "checkpoint_cost": "--rows 20 --iterations 2 --rounds 1",
    "env_throughput": "--cycles 2 --rounds 1",
    "learner_cost": "--steps 2 --rounds 1 --batch-size 8",
    "pso_sampler": "--particles 6 --generations 5 --window 2",
    "search_throughput": "--candidates 2 --horizon 2 --rounds 1 --workers 1",
    "step_cost": "--steps 2 --rounds 1 --settings 1x10",
    "gp_cost": "--horizon 2 --workers 1 --seeds 1 --profiles quick",
    "coopt_floor": "--experiment smoke --grad-steps 2",
    "time_to_gait": "--steps 3 --budget 4 --every 2 --episode-steps 4 --particles 2 --iterations 1",
}
"""Arguments of each benchmark that make it run in seconds."""
RATIO_LINE = re.compile(r"[=:] -?\d+(\.\d+)?(e[-+]?\d+)?$")


def test_every_benchmark_is_smoke_run():
    names = {p.stem for p in (ROOT / "benchmarks").glob("*.py")} - {"__init__"}
    # coadapt_tradeoff reads a trained run's checkpoint and prints a table, not a speed ratio
    assert names - {"coadapt_tradeoff"} == set(SMALLEST)


@pytest.mark.parametrize("name", sorted(SMALLEST))
def test_benchmark_runs_and_prints_its_ratio_last(name):
    done = subprocess.run(
        [sys.executable, "-m", f"benchmarks.{name}", *SMALLEST[name].split()],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    last = done.stdout.strip().splitlines()[-1]
    assert RATIO_LINE.search(last), last

"""hydra/sweeper=cpgquad_optuna: an optimising Hydra sweep over an app's returned objective."""

from __future__ import annotations

import csv
import math
import shutil
import subprocess
from pathlib import Path

import pytest
import yaml
from hydra.core.override_parser.overrides_parser import OverridesParser
from optuna.distributions import CategoricalDistribution, FloatDistribution, IntDistribution

from hydra_plugins.cpgquad_sweeper.sweeper import _objective, distribution


def test_an_optimising_sweep_of_three_trials_drives_cpgquad_gaits(tmp_path: Path):
    sweep = tmp_path / "sweep"
    command = [
        shutil.which("cpgquad-gaits"), "-m", "hydra/sweeper=cpgquad_optuna",
        "hydra.sweeper.n_trials=3", "hydra.sweeper.seed=0", "cpg.X=interval(-0.05,0.05)",
        "gait=trot", "steps=5", "workers=0", "contact_cycles=1", "contact_warmup=0",
        f"hydra.sweep.dir={sweep}",
    ]  # fmt: skip
    run = subprocess.run(command, cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    results = yaml.safe_load((sweep / "optimization_results.yaml").read_text())
    trials = results["trials"]
    assert [t["number"] for t in trials] == [0, 1, 2]
    for job, trial in enumerate(trials):
        folder = sweep / str(job)
        with (folder / "gaits.csv").open() as handle:
            (row,) = list(csv.DictReader(handle))
        # the value told to Optuna is the float the app returned: its best distance
        assert isinstance(trial["value"], float)
        assert trial["value"] == pytest.approx(float(row["distance"]), abs=1e-12)
        x = trial["params"]["cpg.X"]
        assert -0.05 <= x <= 0.05
        assert f"cpg.X={x}" in yaml.safe_load((folder / ".hydra" / "overrides.yaml").read_text())
        assert f"run folder {folder}" in (folder / "gaits.log").read_text()
    best = max(trials, key=lambda t: t["value"])
    assert results["best_value"] == best["value"] and results["best_params"] == best["params"]


@pytest.mark.parametrize(
    ("override", "expected"),
    [
        ("cpg.X=interval(-0.05,0.05)", FloatDistribution(-0.05, 0.05)),
        ("steps=tag(int,interval(5,50))", IntDistribution(5, 50)),
        (
            "agent.learning_rate=tag(log,interval(1e-4,1e-2))",
            FloatDistribution(1e-4, 1e-2, log=True),
        ),
        ("gait=choice(trot,pace)", CategoricalDistribution(["trot", "pace"])),
        ("seed=range(0,10,3)", IntDistribution(0, 9, step=3)),
    ],
)
def test_hydra_sweep_syntax_becomes_the_optuna_distribution(override, expected):
    (parsed,) = OverridesParser.create().parse_overrides([override])
    assert distribution(parsed) == expected


def test_a_job_that_returns_no_number_stops_the_sweep_with_its_params():
    with pytest.raises(ValueError, match=r"returned '/tmp/run'; an optimising sweep needs a"):
        _objective("/tmp/run", {"cpg.X": 0.01})
    with pytest.raises(ValueError, match="returned NaN"):
        _objective(math.nan, {"cpg.X": 0.01})
    assert _objective(3, {}) == 3.0

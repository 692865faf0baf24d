"""The time-step study script: its paired confidence interval, its resumable rollout file.

``studies/timestep_convergence.py`` decides the default physics step in the project's docs, so
the interval it prints is checked against the t-interval written out by hand, and a resumed run
against an unbroken one on real (short) rollouts.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.stats import t

SCRIPT = Path(__file__).resolve().parents[1] / "studies" / "timestep_convergence.py"
COARSE, FINE = (5, 50, False, 0.2), (10, 50, False, 0.2)


@pytest.fixture(scope="module")
def study():
    spec = importlib.util.spec_from_file_location("timestep_convergence_script", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # its dataclass looks its module up there
    spec.loader.exec_module(module)
    yield module
    del sys.modules[spec.name]


def test_the_difference_is_the_paired_t_interval_in_percent_of_the_reference(study) -> None:
    coarse, fine = np.array([1.1, 1.2, 0.9, 1.3]), np.array([1.0, 1.0, 1.0, 1.2])
    diffs = [0.1, 0.2, -0.1, 0.1]  # mean 0.075, sd 0.1258; t(0.975, 3) = 3.182
    mean, sd = sum(diffs) / 4, np.sqrt(sum((d - 0.075) ** 2 for d in diffs) / 3)
    half = t.ppf(0.975, 3) * sd / 2  # sqrt(4) seeds
    scale = 100 / 1.05  # the reference's mean
    expected = f"{mean * scale:+.1f} % [{(mean - half) * scale:+.1f}, {(mean + half) * scale:+.1f}]"
    assert study.difference(coarse, fine) == expected == "+7.1 % [-11.9, +26.2]"


def test_cells_compare_settings_on_the_seeds_both_have(study) -> None:
    rollouts = {("paper", COARSE, "nominal", "walk", seed): 0.1 * seed for seed in range(4)}
    rollouts |= {("paper", FINE, "nominal", "walk", seed): 1.0 + seed for seed in (1, 3, 5)}
    cells = study.distances(rollouts, [COARSE, FINE])
    assert list(cells) == [("paper", "nominal", "walk")]
    row = cells[("paper", "nominal", "walk")]
    np.testing.assert_array_equal(row[COARSE], [0.1, 0.30000000000000004])
    np.testing.assert_array_equal(row[FINE], [2.0, 4.0])


def test_a_resumed_run_redoes_only_the_missing_rollouts_and_equals_an_unbroken_one(
    study, tmp_path
) -> None:
    raw, short = tmp_path / "rollouts.csv", study.Conditions(steps=2)
    unbroken: dict = {}
    study.simulate(short, "paper", [COARSE], [0, 1], unbroken, raw, batch=1)
    assert len(unbroken) == 3 * 3 * 2  # bodies x gaits x seeds
    assert study.read_raw([raw], short) == unbroken  # every digit kept

    resumed = study.read_raw([raw], short)
    del resumed[("paper", COARSE, "hind legs longer", "pace", 1)]
    kept = ("paper", COARSE, "nominal", "trot", 0)
    resumed[kept] = 99.0  # a rollout the resumed run must not redo
    study.simulate(short, "paper", [COARSE], [0, 1], resumed, raw, batch=1)
    assert resumed.pop(kept) == 99.0
    assert resumed == {key: d for key, d in unbroken.items() if key != kept}


def test_a_run_of_some_bodies_and_gaits_simulates_only_those(study) -> None:
    rollouts: dict = {}
    short = study.Conditions(steps=2)
    study.simulate(short, "paper", [COARSE], [0, 1], rollouts, bodies=["nominal"], gaits=["walk"])
    assert sorted(rollouts) == [("paper", COARSE, "nominal", "walk", seed) for seed in (0, 1)]


def test_a_rollout_file_of_other_steps_servo_foot_or_engine_is_refused(study, tmp_path) -> None:
    raw, conditions = tmp_path / "rollouts.csv", study.Conditions
    study.write_raw(raw, {("paper", COARSE, "nominal", "walk", 0): 0.5}, conditions())
    held = "holds 100-step rollouts on pybullet, servo hobby, foot flat; this run is of"
    with pytest.raises(SystemExit, match=f"{held} 50-step rollouts on pybullet, servo hobby"):
        study.read_raw([raw], conditions(steps=50))
    with pytest.raises(SystemExit, match=f"{held} 100-step rollouts on pybullet, servo ideal"):
        study.read_raw([raw], conditions(servo="ideal"))
    with pytest.raises(SystemExit, match=f"{held} .*, foot round"):
        study.read_raw([raw], conditions(foot="round"))
    with pytest.raises(SystemExit, match=f"{held} 100-step rollouts on mujoco, servo hobby"):
        study.read_raw([raw], conditions(engine="mujoco"))


def test_a_rollout_file_without_the_engine_column_is_pybullets(study, tmp_path) -> None:
    old = tmp_path / "old.csv"  # the header the study wrote before it had an engine column
    old.write_text(
        "steps,servo,foot,cpg,substeps,iterations,perturbed,contact_erp,body,gait,seed,distance\n"
        "100,hobby,flat,paper,5,50,0,0.2,nominal,walk,0,0.5\n"
    )
    expected = {("paper", COARSE, "nominal", "walk", 0): 0.5}
    assert study.read_raw([old], study.Conditions()) == expected
    with pytest.raises(SystemExit, match=r"on pybullet.*this run is of .* on mujoco"):
        study.read_raw([old], study.Conditions(engine="mujoco"))


def test_a_setting_names_its_physics_step_iterations_erp_and_perturbation(study) -> None:
    assert study.parse("5x50") == (5, 50, False, 0.2)  # sim.contact_erp's default
    assert study.parse("10x50e0.1+") == (10, 50, True, 0.1)
    assert study.name(study.parse("10x50e0.1+")) == "1/2400 s, 50 it, ERP 0.1, +1e-6 rad"
    assert study.reference(FINE, [COARSE, (10, 50, False, 0.1), FINE]) is None
    assert study.reference(COARSE, [COARSE, (10, 50, False, 0.1)]) == (10, 50, False, 0.1)


def test_settings_without_a_reference_print_their_distances_only(study) -> None:
    stiff, soft = (20, 100, False, 0.001), (20, 100, False, 0.005)  # one step, two contacts
    results = {
        ("paper", "nominal", "trot"): {stiff: np.array([0.5, 0.7]), soft: np.array([0.1, 0.1])}
    }
    text = study.table(results, [stiff, soft])
    assert "| paper | nominal | trot | 0.600 +- 0.141 | 0.100 +- 0.000 |" in text
    assert "compared with" not in text and "95 % CI" not in text

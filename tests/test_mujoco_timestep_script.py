"""The MuJoCo cross-check of the time-step study: the same robot, CPG seed and servo response.

``studies/mujoco_timestep.py`` is only worth its table if MuJoCo runs the robot PyBullet runs:
the servo step response is checked against the hobby-servo law worked out by hand, the model
against the URDF's masses and the configured friction, the CPG's start against the PyBullet
env's for the same seed, and the rollout file against a resumed run.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

from cpgquad.cpg import CPGParams
from cpgquad.envs import SimParams
from cpgquad.envs.factory import make_cpg_env
from cpgquad.morphology import Morphology, RobotSpec

STUDIES = Path(__file__).resolve().parents[1] / "studies"
SIM = SimParams(substeps=5)  # 1/1200 s (sim=pybullet_fast), the step the tolerances are for
ROBOT = RobotSpec()  # hobby servo, flat foot


@pytest.fixture(scope="module")
def script():
    sys.path.insert(0, str(STUDIES))  # it imports its sibling timestep_convergence
    spec = importlib.util.spec_from_file_location(
        "mujoco_timestep_script", STUDIES / "mujoco_timestep.py"
    )
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    yield module
    del sys.modules[spec.name]
    sys.modules.pop("timestep_convergence", None)
    sys.path.remove(str(STUDIES))


def rollout(script):
    return script.MujocoRollout(ROBOT, SIM, CPGParams(f=10.0, dt=SIM.dt), script.CONTACT_TIME)


def test_a_leg_in_free_fall_follows_the_hobby_servo_law_worked_out_by_hand(script) -> None:
    """No contact and a 5 g leg: the torque never limits, so each physics step the joint speed
    is the servo's target, min(error / lag, no-load speed), and the angle moves by h times it
    until the error is inside the deadband (PyBullet's velocity motor does the same)."""
    runner = rollout(script)
    runner.load(Morphology.nominal())
    runner.data.qpos[2] = 1.0  # 1 m up: 0.1 s of free fall is 5 cm
    runner.servos.reset()
    h, target, no_load = SIM.physics_dt, 0.3, ROBOT.servo_max_velocity
    expected, q = [], 0.0
    for _ in range(24 * SIM.substeps):  # 0.1 s: five 20 ms servo frames of the same setpoint
        error = target - q
        if abs(error) > ROBOT.servo_deadband:
            q += h * float(np.clip(error / ROBOT.servo_lag, -no_load, no_load))
        expected.append(q)
    angles = []
    for _ in range(24):
        runner.mini_step([target, 0.0, 0.0, 0.0])
        angles.append(runner.data.qpos[runner.angles[0]])
    simulated = np.array(angles)
    # the torques come from a one-step linear response measured at the step's start: the first
    # step from rest misses by 3e-6 rad (3e-4 of its 0.0087 rad), and no angle by more
    assert simulated[0] == pytest.approx(SIM.substeps * h * no_load, abs=1e-5)
    np.testing.assert_allclose(
        simulated, np.array(expected)[SIM.substeps - 1 :: SIM.substeps], atol=1e-5
    )
    assert target - ROBOT.servo_deadband <= simulated[-1] < target
    others = runner.data.qpos[runner.angles[1:]]
    np.testing.assert_allclose(others, 0.0, atol=1e-6)  # held at 0 against the reaction


def test_the_model_has_the_urdf_masses_the_friction_and_a_free_body(script) -> None:
    runner = rollout(script)
    runner.load(Morphology(1.0, 1.0, 0.9, 1.0, 1.1, 1.0))
    env = make_cpg_env(sim=SIM, cpg=CPGParams(f=10.0, dt=SIM.dt), robot=ROBOT)
    env.reset(seed=0, options={"morphology": Morphology(1.0, 1.0, 0.9, 1.0, 1.1, 1.0)})
    model = runner.model
    assert model.body_mass.sum() == pytest.approx(env.get_wrapper_attr("mass"), rel=1e-9)
    assert model.nq == 7 + 4 and model.nu == 4  # a free body and four hinge motors
    np.testing.assert_allclose(model.geom_friction[:, 0], SIM.lateral_friction)
    np.testing.assert_allclose(model.geom_friction[:, 1:], 0.0)  # no spinning, no rolling
    env.close()


def test_it_stands_on_its_legs_after_the_reset(script) -> None:
    runner = rollout(script)
    runner.reset(Morphology.nominal(), seed=0)
    standing = ROBOT.body_height / 2 + ROBOT.leg_length
    assert runner.data.qpos[2] == pytest.approx(standing, abs=2e-4)  # soft contact: < 0.2 mm in
    np.testing.assert_allclose(runner.data.qpos[3:7], [1, 0, 0, 0], atol=1e-3)  # level


def test_a_seed_starts_the_cpg_where_the_pybullet_env_starts_it(script) -> None:
    runner = rollout(script)
    env = make_cpg_env(sim=SIM, cpg=CPGParams(f=10.0, dt=SIM.dt), robot=ROBOT)
    starts = []
    for seed in (0, 7):
        env.reset(seed=seed)
        runner.reset(Morphology.nominal(), seed=seed)
        np.testing.assert_array_equal(runner.cpg.phase, env.get_wrapper_attr("cpg").phase)
        starts.append(runner.cpg.phase.copy())
    assert not np.array_equal(*starts)  # the seed matters
    env.close()


def test_a_resumed_run_redoes_only_the_missing_rollouts(script, tmp_path) -> None:
    study = sys.modules["timestep_convergence"]
    conditions = study.Conditions(steps=1, engine=script.ENGINE)
    raw = tmp_path / "rollouts.csv"
    whole: dict = {}
    settings = [script.setting(5, script.CONTACT_TIME)]
    script.simulate(conditions, settings, [0, 1], whole, raw, bodies=["nominal"])
    assert len(whole) == 2 * 3 and study.read_raw([raw], conditions) == whole  # 2 seeds x 3 gaits
    resumed = study.read_raw([raw], conditions)
    dropped = ("paper", script.setting(5, script.CONTACT_TIME), "nominal", "pace", 1)
    del resumed[dropped]
    script.simulate(conditions, settings, [0, 1], resumed, None, bodies=["nominal"])
    assert resumed == whole


def test_a_contact_time_shorter_than_two_physics_steps_is_refused(
    script, monkeypatch, capsys
) -> None:
    monkeypatch.setattr(
        sys, "argv", ["mujoco_timestep.py", "--contact-time", "0.001", "--substeps", "5"]
    )
    with pytest.raises(SystemExit):
        script.main()
    message = capsys.readouterr().err
    assert "--contact-time 0.001" in message and "0.00167" in message


def test_contact_times_and_physics_steps_are_not_both_swept(script, monkeypatch, capsys) -> None:
    argv = ["mujoco_timestep.py", "--contact-time", "0.002", "0.005", "--substeps", "10", "20"]
    monkeypatch.setattr(sys, "argv", argv)
    with pytest.raises(SystemExit):
        script.main()
    assert "--contact-time [0.002, 0.005] with --substeps [10, 20]" in capsys.readouterr().err

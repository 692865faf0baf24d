"""The simulated robot's physics against hand-computed facts: friction, servos, frames, mass.

- Friction: a robot sliding on the floor feels tangential/normal force = the configured mu, and
  slows down at mu g (Bullet multiplies both bodies' coefficients; the floor gets 1.0).
- Hobby servo: the step response of a leg in the air (delay to the next frame, slope at the
  no-load speed, the first-order tail, the final value one deadband short) equals the model's
  recurrence worked out here; targets between two frames never reach PyBullet; the frame period
  is the exporter's.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pybullet as pb
import pytest

from cpgquad.cpg import CPGParams
from cpgquad.envs import QuadrupedEnv, SimParams
from cpgquad.envs.servo import ServoBank
from cpgquad.errors import ConfigError
from cpgquad.export import ExportError
from cpgquad.export.sketch import render_sketch
from cpgquad.gaits import CLASSICAL_GAITS, GaitRecord
from cpgquad.morphology import Morphology, RobotSpec

H = 1.0 / 1200.0  # s; a physics step of sim=pybullet_fast, dt / substeps = (1/240) / 5
G = 9.81


def _hang(env: QuadrupedEnv) -> None:
    """Hold the body 0.5 m above the floor so the legs swing freely."""
    c, body = env.client, env.robot_id
    pb.resetBasePositionAndOrientation(body, (0, 0, 0.5), (0, 0, 0, 1), physicsClientId=c)
    pb.createConstraint(
        body, -1, -1, -1, pb.JOINT_FIXED, (0, 0, 0), (0, 0, 0), (0, 0, 0.5), physicsClientId=c
    )


@pytest.mark.parametrize(
    ("mu", "foot"), [(0.3, "flat"), (0.5, "flat"), (0.8, "flat"), (0.5, "round")]
)
def test_friction_is_the_configured_coefficient(mu: float, foot: str):
    env = QuadrupedEnv(sim=SimParams(lateral_friction=mu), robot=RobotSpec(foot=foot))
    env.reset(seed=0)
    c, body = env.client, env.robot_id
    pb.resetBaseVelocity(body, (0.6, 0, 0), (0, 0, 0), physicsClientId=c)
    ratios, speeds = [], []
    for _ in range(40):
        env.advance([0.0] * 4)
        (vx, _, _), _ = pb.getBaseVelocity(body, physicsClientId=c)
        points = pb.getContactPoints(body, physicsClientId=c)
        normal = sum(p[9] for p in points)
        tangential = sum(p[10] * np.array(p[11]) + p[12] * np.array(p[13]) for p in points)
        if vx > 0.05 and normal > 0:  # still sliding
            ratios.append(np.linalg.norm(tangential) / normal)
            speeds.append(vx)
    env.close()
    assert len(ratios) >= 10
    np.testing.assert_allclose(ratios, mu, rtol=0.05)
    deceleration = -np.diff(speeds) / env.sim.dt
    np.testing.assert_allclose(deceleration, mu * G, rtol=0.05)


def _standing_height(foot: str) -> float:
    env = QuadrupedEnv(robot=RobotSpec(foot=foot))
    env.reset(seed=0)
    for _ in range(120):
        env.advance([0.0] * 4)
    (_, _, z), _ = pb.getBasePositionAndOrientation(env.robot_id, physicsClientId=env.client)
    env.close()
    return z


def test_feet_stand_at_the_leg_length_plus_the_meshes_collision_margin():
    """Legs hanging straight down, both feet end 50 mm below the joints, so the body's centre
    settles 17.5 mm (half the body) + 50 mm above the floor. PyBullet loads the flat foot's
    cylinder as a convex mesh, which carries its 1 mm collision margin outside the shape; the
    round foot's sphere keeps its margin inside its radius."""
    assert _standing_height("round") == pytest.approx(0.0675, abs=2e-4)
    assert _standing_height("flat") == pytest.approx(0.0675 + 0.001, abs=2e-4)


def _step_response(robot: RobotSpec, command_step: int, steps: int, amplitude: float):
    """Joint angle of FL after each physics step; the target jumps to ``amplitude`` at
    ``command_step`` (physics steps after the reset, which ends on a frame boundary)."""
    env = QuadrupedEnv(robot=robot, sim=SimParams(dt=H, substeps=1, settle_steps=240))
    env.reset(seed=0)
    _hang(env)
    angles = []
    for step in range(steps):
        values, _, _ = env.advance([amplitude if step >= command_step else 0.0, 0.0, 0.0, 0.0])
        angles.append(values[12])  # FL joint position
    env.close()
    return np.array(angles)


def test_hobby_servo_step_response_matches_the_model_by_hand():
    robot = RobotSpec()
    frame = round(robot.servo_frame_period_us * 1e-6 / H)  # 24 physics steps per frame
    amplitude, command_step = 0.5, 10
    angles = _step_response(robot, command_step, 180, amplitude)
    # By hand: the pulse carrying the new angle leaves at the next frame (physics step 24);
    # then speed = min(no-load speed, error / lag) until the error is inside the deadband.
    rest = angles[0]  # where the settled leg stopped, inside the deadband around 0
    expected, q = np.zeros(len(angles)), rest
    for step in range(len(angles)):
        if step >= frame:
            error = amplitude - q
            if abs(error) > robot.servo_deadband:
                q += H * min(robot.servo_max_velocity, error / robot.servo_lag)
        expected[step] = q
    assert frame == 24 and abs(rest) <= robot.servo_deadband
    np.testing.assert_array_equal(angles[:frame], rest)  # delay: nothing before the frame
    assert angles[frame] > rest
    ramp = (angles > 0.05) & (angles < amplitude - robot.servo_max_velocity * robot.servo_lag)
    slope = np.diff(angles)[ramp[1:] & ramp[:-1]] / H
    np.testing.assert_allclose(slope, robot.servo_max_velocity, rtol=0.02)
    final = amplitude - robot.servo_deadband
    assert final <= angles[-1] < final + H * robot.servo_deadband / robot.servo_lag
    np.testing.assert_allclose(angles, expected, atol=2e-3)
    # then it holds (creeping < 1 mrad/s under the leg's weight, well inside the deadband)
    assert np.abs(np.diff(angles[-40:])).max() < 1e-6


def test_ideal_servo_acts_at_once_and_reaches_the_target():
    robot = RobotSpec(servo="ideal")
    angles = _step_response(robot, 10, 120, 0.5)
    np.testing.assert_allclose(angles[:10], 0.0, atol=1e-4)
    # gain position_gain / dt = 360 rad/s per rad: the speed cap holds until 0.029 rad short
    assert angles[10] - angles[9] == pytest.approx(robot.servo_max_velocity * H, rel=0.02)
    assert angles[-1] == pytest.approx(0.5, abs=1e-3)


def test_servo_bank_holds_each_frame_s_first_target():
    """Targets change every physics step; what goes to PyBullet changes only at frame starts."""
    robot = RobotSpec()
    servos = ServoBank(robot, 1 / 240, H, 0.3, 1.0)
    rng = np.random.default_rng(0)
    zeros = [0.0] * 4
    for frame in range(3):
        first = rng.uniform(-1, 1, 4)
        expected = np.clip(first / robot.servo_lag, -10.47, 10.47)
        for step in range(24):
            targets = first if step == 0 else rng.uniform(-1, 1, 4)
            speeds, torques = servos.command(targets.tolist(), zeros, zeros)
            np.testing.assert_array_equal(speeds, expected, err_msg=f"frame {frame} step {step}")
            np.testing.assert_array_equal(torques, robot.servo_max_torque)


def test_targets_between_frames_never_reach_pybullet():
    """Two rollouts that agree only on the mini-steps in which a frame starts move alike."""
    sim = SimParams()
    per_frame = RobotSpec().servo_frame_period_us * 1e-6 / sim.physics_dt  # 96 physics steps
    first = sim.settle_steps * sim.substeps  # physics steps before the episode's first
    starts_frame = [
        any((first + k * sim.substeps + s) % round(per_frame) == 0 for s in range(sim.substeps))
        for k in range(40)
    ]
    rng = np.random.default_rng(1)
    targets = rng.uniform(-0.6, 0.6, (40, 4))
    others = np.where(np.array(starts_frame)[:, None], targets, -targets)
    runs = []
    for rows in (targets, others):
        env = QuadrupedEnv(sim=sim)
        env.reset(seed=0)
        _hang(env)
        runs.append([env.advance(row.tolist())[0][12:16] for row in rows])
        env.close()
    assert 5 <= sum(starts_frame) <= 10
    np.testing.assert_array_equal(runs[0], runs[1])
    assert np.abs(np.array(runs[0])).max() > 0.3  # the legs did move


def test_sim_frame_period_is_the_exporter_s():
    robot = RobotSpec(servo_frame_period_us=15_000)
    record = GaitRecord.create(
        Morphology.nominal(), CLASSICAL_GAITS["walk"], CPGParams(f=2.0), name="g"
    )
    header = render_sketch(record, "cpg", "g", robot=robot)["calibration.h"]
    frame_us = int(re.search(r"SERVO_FRAME_TICKS (\d+)U\s+// (\d+) us", header).group(2))
    assert frame_us == 15_000
    servos = ServoBank(robot, 1 / 240, H, 0.3, 1.0)
    assert servos.frame_period == pytest.approx(frame_us * 1e-6)
    zeros = [0.0] * 4
    latched = []
    for step in range(40):
        servos.command([float(step)] * 4, zeros, zeros)
        latched.append(servos.setpoint[0])
    assert sorted(set(latched)) == [0.0, 18.0, 36.0]  # 15 ms = 18 physics steps of 1/1200 s


def test_robot_mass_is_the_urdf_s():
    env = QuadrupedEnv()
    env.reset(seed=0)
    robot = RobotSpec()
    body = robot.body_length * robot.body_width * robot.body_height * robot.body_density
    leg = math.pi * robot.leg_radius**2 * robot.leg_length * robot.leg_density
    assert env.mass == pytest.approx(body + 4 * leg, rel=1e-6)
    env.close()


@pytest.mark.parametrize(
    ("kwargs", "fragment"),
    [
        ({"servo": "analog"}, "servo = 'analog'; allowed: hobby, ideal"),
        ({"servo_frame_period_us": 0.02}, "servo_frame_period_us = 0.02 must be a whole number"),
        ({"servo_deadband": -0.01}, "servo_deadband = -0.01 must be >= 0"),
        ({"servo_lag": 0.0}, "servo_lag = 0.0 must be > 0"),
    ],
)
def test_bad_servo_settings_are_refused(kwargs, fragment):
    with pytest.raises(ConfigError, match=re.escape(fragment)):
        RobotSpec(**kwargs)


@pytest.mark.parametrize(
    ("kwargs", "fragment"),
    [
        ({"substeps": 0}, "substeps = 0 must be > 0"),
        ({"substeps": 2.5}, "substeps = 2.5 must be a whole number"),
        ({"solver_iterations": 0}, "solver_iterations = 0 must be > 0"),
        ({"restitution": 1.5}, "restitution = 1.5 must be at most 1"),
        ({"rolling_friction": -1.0}, "rolling_friction = -1.0 must be >= 0"),
    ],
)
def test_bad_physics_settings_are_refused(kwargs, fragment):
    with pytest.raises(ConfigError, match=re.escape(fragment)):
        SimParams(**kwargs)


def test_export_refuses_a_frame_too_short_for_four_pulses():
    record = GaitRecord.create(
        Morphology.nominal(), CLASSICAL_GAITS["walk"], CPGParams(f=2.0), name="g"
    )
    with pytest.raises(ExportError, match=re.escape("robot.servo_frame_period_us = 10000 must")):
        render_sketch(record, "cpg", "g", robot=RobotSpec(servo_frame_period_us=10_000))


def test_mechanical_energy_of_a_swinging_leg_is_its_energy_gain():
    """On the speed-capped ramp the motor lifts the leg and nothing else brakes it:
    sum |tau qd| dt = m g L/2 (cos q0 - cos q1) + I/2 (qd1^2 - qd0^2)."""
    robot = RobotSpec()
    env = QuadrupedEnv(robot=robot, sim=SimParams(dt=H, substeps=1, settle_steps=240))
    env.reset(seed=0)
    _hang(env)
    angles, speeds, work = [], [], []
    for _ in range(80):
        values, terms, _ = env.advance([0.5, 0.0, 0.0, 0.0])
        angles.append(values[12])
        speeds.append(values[24])
        work.append(terms[4])  # mechanical_energy of this mini-step (= one physics step)
    env.close()
    angles, work = np.array(angles), np.array(work)
    ramp = np.flatnonzero((angles > 0.05) & (angles < 0.35))
    first, last = ramp[0], ramp[-1]  # work of steps first+1..last moves the leg between them
    r, length = robot.leg_radius, robot.leg_length
    mass = math.pi * r**2 * length * robot.leg_density
    inertia = mass * (3 * r**2 + length**2) / 12 + mass * (length / 2) ** 2  # about the joint
    lift = mass * G * length / 2 * (math.cos(angles[first]) - math.cos(angles[last]))
    kinetic = inertia / 2 * (speeds[last] ** 2 - speeds[first] ** 2)  # the speed sags a little
    assert work[first + 1 : last + 1].sum() == pytest.approx(lift + kinetic, rel=0.03)


def test_rollout_reports_mechanical_energy_and_cost_of_transport():
    """The evaluator's measures are the env's: work summed over the steps, and E / (m g |d|)."""
    import gymnasium as gym

    import cpgquad
    from cpgquad.gaits.search import evaluate_gaits
    from cpgquad.rollouts import CandidateEvaluator

    with CandidateEvaluator(horizon=5, seed=0) as evaluator:
        (result,) = evaluate_gaits(evaluator, Morphology.nominal(), [CLASSICAL_GAITS["pace"]], 5)
    env = gym.make(cpgquad.CPG_ENV_ID)
    env.reset(seed=0)
    work = 0.0
    for _ in range(5):
        _, _, _, _, info = env.step(CLASSICAL_GAITS["pace"].astype(np.float32))  # as evaluated
        work += info["mechanical_energy"]
    weight = env.unwrapped.mass * G
    env.close()
    assert result.mechanical_energy == pytest.approx(work, rel=1e-9) and work > 0
    assert info["cost_of_transport"] == pytest.approx(work / (weight * abs(info["distance"])))
    assert result.cost_of_transport == pytest.approx(info["cost_of_transport"], rel=1e-9)


def test_the_yaml_defaults_are_the_dataclasses_and_overrides_reach_the_env():
    from hydra import compose, initialize_config_module

    from cpgquad.config import make_env, register_all

    register_all()
    with initialize_config_module(config_module="cpgquad.conf", version_base="1.3"):
        cfg = compose(config_name="urdf", overrides=["+env=cpg", "+cpg=paper"])
        tuned = compose(
            config_name="urdf",
            overrides=["+env=cpg", "+cpg=paper", "robot.servo=ideal", "sim.substeps=10"],
        )
    assert RobotSpec(**cfg.robot) == RobotSpec()
    assert SimParams(**cfg.sim) == SimParams()
    env = make_env(tuned)
    assert env.unwrapped.robot.servo == "ideal"
    assert env.unwrapped.sim.physics_dt == pytest.approx(1 / 2400)
    env.close()

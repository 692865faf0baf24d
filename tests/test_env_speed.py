"""The env's fast paths (issue 15 item 4) give bit-identical numbers to the code they replaced.

The reference is the env as it was on main before that work (commit ``BASELINE``: the servo's
per-joint loop, ``zip(*getJointStates)`` per physics step), loaded from the git history in the
test set-up and run side by side with today's env on the same seeds and actions.
"""

import subprocess
import types
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import cpgquad
from cpgquad.envs import CPGActionWrapper, QuadrupedEnv, SimParams
from cpgquad.envs.servo import ServoBank
from cpgquad.gaits import CLASSICAL_GAITS

BASELINE = "5da9dea8ee35262d074a6e3f4cf63940613f9dd1"
"""main before the env's fast paths."""
ROOT = Path(__file__).resolve().parents[1]
MORPH = [0.9, 1.1, 0.85, 1.0, 1.15, 0.95]
INFO_KEYS = ("reward_forward", "reward_energy", "mechanical_energy", "x_position")


def baseline_module(path: str, name: str) -> types.ModuleType:
    """The module at ``path`` as it was at ``BASELINE`` (skip if the history is not here)."""
    try:
        source = subprocess.run(
            ["git", "-C", str(ROOT), "show", f"{BASELINE}:{path}"],
            capture_output=True,
            text=True,
            check=True,
        ).stdout
    except (OSError, subprocess.CalledProcessError):
        pytest.skip(f"needs the git history with commit {BASELINE}")
    module = types.ModuleType(name)
    exec(compile(source, f"{BASELINE}:{path}", "exec"), module.__dict__)
    return module


@pytest.fixture(scope="module")
def baseline_env_class() -> type[QuadrupedEnv]:
    """The baseline QuadrupedEnv, driving the baseline servo model."""
    servo = baseline_module("cpgquad/envs/servo.py", "baseline_servo")
    quadruped = baseline_module("cpgquad/envs/quadruped.py", "baseline_quadruped")
    quadruped.ServoBank = servo.ServoBank
    return quadruped.QuadrupedEnv


def cpg_rollout(env: gym.Env) -> dict[str, np.ndarray]:
    """Two episodes (the nominal body, then another): trot, then random phases."""
    rng = np.random.default_rng(1)
    obs, rewards, info_rows = [], [], []
    for episode, morphology in enumerate([None, MORPH]):
        first, _ = env.reset(seed=episode, options={"morphology": morphology})
        obs.append(first)
        for t in range(30):
            phases = CLASSICAL_GAITS["trot"] if t < 15 else rng.uniform(-np.pi, np.pi, 4)
            o, reward, terminated, _, info = env.step(np.asarray(phases, dtype=np.float32))
            obs.append(o)
            rewards.append(reward)
            info_rows.append([info[key] for key in INFO_KEYS])
            if terminated:
                break
    env.close()
    return {"obs": np.array(obs), "reward": np.array(rewards), "info": np.array(info_rows)}


def vanilla_rollout(env: gym.Env) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(2)
    obs, rewards = [env.reset(seed=3)[0]], []
    for _ in range(200):
        o, reward, terminated, _, _ = env.step(rng.uniform(-0.5, 0.5, 4).astype(np.float32))
        obs.append(o)
        rewards.append(reward)
        if terminated:
            break
    env.close()
    return {"obs": np.array(obs), "reward": np.array(rewards)}


def assert_bit_identical(today: dict[str, np.ndarray], baseline: dict[str, np.ndarray]) -> None:
    for key, values in baseline.items():
        assert today[key].dtype == values.dtype and today[key].shape == values.shape, key
        assert today[key].tobytes() == values.tobytes(), f"{key} differs from the baseline"


@pytest.mark.parametrize("servo", ["hobby", "ideal"])
def test_rollouts_are_bit_identical_to_the_baseline_env(baseline_env_class, servo):
    robot = cpgquad.RobotSpec(servo=servo)
    baseline = cpg_rollout(CPGActionWrapper(baseline_env_class(robot=robot)))
    today = cpg_rollout(gym.make(cpgquad.CPG_ENV_ID, robot=robot))
    assert len(today["reward"]) > 40  # both episodes ran (a fall would end one early)
    assert_bit_identical(today, baseline)
    assert_bit_identical(
        vanilla_rollout(gym.make(cpgquad.VANILLA_ENV_ID, robot=robot)),
        vanilla_rollout(baseline_env_class(robot=robot)),
    )


@pytest.mark.parametrize("servo", ["hobby", "ideal"])
def test_servo_commands_are_bit_identical_to_the_baseline_model(servo):
    """Random joint states, with the edge cases (deadband, speed cap, braking) drawn often."""
    old_servo = baseline_module("cpgquad/envs/servo.py", "baseline_servo")
    robot, sim = cpgquad.RobotSpec(servo=servo), SimParams()
    args = (robot, sim.dt, sim.physics_dt, sim.position_gain, sim.velocity_gain)
    today, baseline = ServoBank(*args), old_servo.ServoBank(*args)
    rng = np.random.default_rng(0)
    limit, deadband = robot.servo_max_velocity, robot.servo_deadband
    for _ in range(20_000):
        targets = rng.uniform(-1.0, 1.0, 4).tolist()
        near = rng.choice([0.0, deadband, -deadband, 2e-3, 1.0], 4)
        q = (np.asarray(today.setpoint) - near * rng.choice([1.0, rng.uniform()], 4)).tolist()
        qd = rng.choice([0.0, limit, -limit, rng.uniform(-2 * limit, 2 * limit)], 4).tolist()
        assert today.command(targets, q, qd) == baseline.command(targets, q, qd)
    assert today.setpoint == baseline.setpoint

"""The registered envs: API checkers, observation layout, eq 24, bad input, seeding, leaks."""

import math
import shutil
import subprocess
import sys

import gymnasium as gym
import numpy as np
import psutil
import pybullet as pb
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import cpgquad
from cpgquad.envs import CPGActionWrapper, QuadrupedEnv
from cpgquad.gaits import CLASSICAL_GAITS

IDS = [cpgquad.CPG_ENV_ID, cpgquad.VANILLA_ENV_ID]
MORPH = cpgquad.Morphology(0.9, 1.1, 0.85, 1.0, 1.15, 0.95)


@pytest.fixture
def cpg_env():
    env = gym.make(cpgquad.CPG_ENV_ID, morphology=MORPH, max_episode_steps=20)
    yield env
    env.close()


@pytest.mark.parametrize("env_id", IDS)
def test_gymnasium_and_sb3_checkers(env_id):
    env = gym.make(env_id, max_episode_steps=10)
    gym_check_env(env.unwrapped, skip_render_check=True)
    sb3_check_env(env, warn=True)
    env.close()


def test_registration_horizons():
    assert gym.spec(cpgquad.CPG_ENV_ID).max_episode_steps == 1000
    assert gym.spec(cpgquad.VANILLA_ENV_ID).max_episode_steps == 1000 * 24


@pytest.mark.parametrize("env_id", IDS)
def test_observation_ends_with_xi(env_id):
    env = gym.make(env_id, morphology=MORPH.to_array().tolist(), max_episode_steps=5)
    obs, _ = env.reset(seed=1)
    assert obs.shape == (46,) and obs.dtype == np.float32
    np.testing.assert_allclose(obs[-6:], MORPH.to_array(), rtol=1e-6)
    obs, *_ = env.step(env.action_space.sample())
    np.testing.assert_allclose(obs[-6:], MORPH.to_array(), rtol=1e-6)
    other = cpgquad.Morphology(1.2, 0.8, 1.2, 0.8, 0.8, 1.2)
    obs, _ = env.reset(options={"morphology": other})
    np.testing.assert_allclose(obs[-6:], other.to_array(), rtol=1e-6)
    env.close()


def test_one_cpg_step_advances_simulation_by_one_cycle(cpg_env):
    """A free-falling probe ball in the same client gains exactly g N T of speed in one step."""
    cpg_env.reset(seed=0)
    client = cpg_env.unwrapped.client
    probe = pb.createMultiBody(
        0.01,
        pb.createCollisionShape(pb.GEOM_SPHERE, radius=0.01, physicsClientId=client),
        basePosition=(5, 5, 50),
        physicsClientId=client,
    )
    pb.changeDynamics(probe, -1, linearDamping=0.0, physicsClientId=client)  # default is 0.04
    cpg_env.step(CLASSICAL_GAITS["trot"])
    (_, _, vz), _ = pb.getBaseVelocity(probe, physicsClientId=client)
    assert vz == pytest.approx(-9.81 * 24 / 240, rel=1e-6)


def test_cpg_step_is_the_mean_of_its_mini_steps():
    """Eq 24 by hand: run the same N mini-steps on a twin raw env and average them."""
    wrapped = CPGActionWrapper(QuadrupedEnv(MORPH))
    twin = QuadrupedEnv(MORPH)
    wrapped.reset(seed=5)
    twin.reset(seed=5)
    twin_cpg = cpgquad.CPG()
    twin_cpg.state[:] = wrapped.cpg.state
    phases = np.array([0.2, -1.0, 2.0, 0.4])
    for _ in range(3):
        obs, reward, terminated, _, info = wrapped.step(phases)
        rows, rewards, targets = [], [], []
        for sent in info["joint_targets"]:
            target = twin_cpg.step(phases)
            # the twin gets the very targets the wrapper sent (the CPG's one-step and one-cycle
            # updates differ by 1e-16, which contacts amplify), and the mini-step API gives the
            # float64 values step() would round to float32 per row
            o, terms, _ = twin.advance(twin.clip_targets(sent).tolist())
            rows.append(o)
            rewards.append(terms[0] + terms[1] + terms[2])
            targets.append(target)
        expected = np.mean(rows, axis=0).astype(np.float32)
        expected[36:40] = phases  # the previous action of the CPG env is the previous phases
        np.testing.assert_allclose(obs, expected, rtol=1e-5, atol=1e-6)
        assert reward == pytest.approx(np.mean(rewards), rel=1e-9, abs=1e-12)
        np.testing.assert_allclose(info["joint_targets"], targets, atol=1e-10)
        assert info["joint_targets"].shape == (24, 4) and info["mini_steps"] == 24
        assert not terminated
    wrapped.close()
    twin.close()


def test_info_terms(cpg_env):
    cpg_env.reset(seed=0)
    _, reward, _, _, info = cpg_env.step(CLASSICAL_GAITS["walk"])
    for key in (
        "x_position",
        "distance",
        "energy",
        "mechanical_energy",
        "reward_forward",
        "reward_energy",
        "reward_alive",
        "joint_targets",
    ):
        assert key in info
    assert reward == pytest.approx(
        info["reward_forward"] + info["reward_energy"] + info["reward_alive"]
    )
    sim = cpg_env.unwrapped.sim
    theta = info["joint_targets"]
    assert info["energy"] == pytest.approx((theta**2).sum())  # |theta|^2 summed over the cycle
    assert info["reward_energy"] == pytest.approx(-sim.alpha2 * (theta**2).sum(axis=1).mean())
    assert info["reward_alive"] == pytest.approx(sim.alive_bonus)
    assert info["mechanical_energy"] > 0


def test_servo_speed_limit_is_enforced():
    """The paper's CPG asks for ~25 rad/s; the MG90S gives 10.47 rad/s and no more."""
    env = gym.make(cpgquad.CPG_ENV_ID, max_episode_steps=50)
    obs, _ = env.reset(seed=0)
    speeds = []
    for _ in range(10):
        obs, *_ = env.step(CLASSICAL_GAITS["trot"])
        speeds.append(np.abs(obs[24:28]).max())
    assert max(speeds) <= cpgquad.RobotSpec().servo_max_velocity * 1.01
    env.close()


@pytest.mark.parametrize(
    ("action", "fragment"),
    [
        ([0.0, math.nan, 0.0, 0.0], "contains NaN or inf"),
        ([0.0, 0.0, 0.0], "expected (4,)"),
        (np.zeros((2, 4)), "expected (4,)"),
        ("trot", "is not numeric"),
    ],
)
@pytest.mark.parametrize("env_id", IDS)
def test_bad_actions(env_id, action, fragment):
    env = gym.make(env_id, max_episode_steps=5)
    env.reset(seed=0)
    with pytest.raises(ValueError) as err:
        env.step(action)
    assert fragment in str(err.value)
    env.close()


def test_bad_reset_options_and_constructor_arguments(cpg_env):
    with pytest.raises(
        ValueError, match=r"hind_leg_length = 2.0 is outside its bounds \[0.8, 1.2\]"
    ):
        cpg_env.reset(options={"morphology": [1, 1, 1, 1, 2.0, 1]})
    with pytest.raises(ValueError, match=r"unknown options \['gait'\]"):
        cpg_env.reset(options={"gait": "trot"})
    with pytest.raises(ValueError, match=r"render_mode 'ansi' is not supported; allowed: None, 'h"):
        gym.make(cpgquad.CPG_ENV_ID, render_mode="ansi")
    with pytest.raises(
        ValueError, match="Morphology: front_leg_radius = nan must be a finite number"
    ):
        gym.make(cpgquad.CPG_ENV_ID, morphology=[1, 1, 1, math.nan, 1, 1])
    with pytest.raises(ValueError, match="differs from the simulation step"):
        CPGActionWrapper(QuadrupedEnv(), cpgquad.CPGParams(f=5.0, dt=1 / 120))


def rollout(seed: int, steps: int = 15) -> np.ndarray:
    env = gym.make(cpgquad.CPG_ENV_ID, morphology=MORPH, max_episode_steps=100)
    env.action_space.seed(seed)
    obs, _ = env.reset(seed=seed)
    trajectory = [obs]
    for _ in range(steps):
        obs, *_ = env.step(env.action_space.sample())
        trajectory.append(obs)
    env.close()
    return np.array(trajectory)


def test_same_seed_same_trajectory():
    np.testing.assert_array_equal(rollout(3), rollout(3))
    assert not np.array_equal(rollout(3), rollout(4))


def connected_clients() -> int:
    return sum(pb.isConnected(i) for i in range(256))


def test_morphology_changes_do_not_leak(tmp_path):
    """200 bodies in one env: RSS and the number of PyBullet clients stay flat."""
    before_clients = connected_clients()
    env = gym.make(cpgquad.CPG_ENV_ID, urdf_dir=str(tmp_path))
    client = env.unwrapped.client
    rng = np.random.default_rng(0)
    process = psutil.Process()
    bounds = cpgquad.MorphologyBounds()
    rss = []
    for change in range(200):
        env.reset(options={"morphology": bounds.sample(rng)})
        env.step(CLASSICAL_GAITS["trot"])
        if change in (49, 199):
            rss.append(process.memory_info().rss)
    assert env.unwrapped.client == client
    assert pb.getNumBodies(physicsClientId=client) == 2  # the floor and one robot
    assert connected_clients() == before_clients + 1
    growth_mb = (rss[1] - rss[0]) / 2**20
    assert growth_mb < 8, f"RSS grew by {growth_mb:.1f} MiB over 150 morphology changes"
    env.close()
    assert connected_clients() == before_clients


def test_nominal_robot_walks_forward_without_falling():
    distances = {}
    for name, phases in CLASSICAL_GAITS.items():
        env = gym.make(cpgquad.CPG_ENV_ID, max_episode_steps=100)
        env.reset(seed=0)
        for _ in range(100):
            _, _, terminated, _, info = env.step(phases)
            assert not terminated, f"{name} fell over"
        distances[name] = info["distance"]
        env.close()
    assert max(distances.values()) > 0.5, distances


def test_render_human_opens_pybullets_gui_window(tmp_path):
    """render_mode="human" steps in PyBullet's GUI; here on a virtual X display (xvfb-run)."""
    script = (
        "import gymnasium as gym, pybullet as pb, cpgquad\n"
        "from cpgquad.gaits import CLASSICAL_GAITS\n"
        "env = gym.make(cpgquad.CPG_ENV_ID, render_mode='human', max_episode_steps=3)\n"
        "env.reset(seed=0)\n"
        "for _ in range(3): env.step(CLASSICAL_GAITS['trot'])\n"
        "print(pb.getConnectionInfo(env.unwrapped._client)['connectionMethod'] == pb.GUI)\n"
        "env.close()\n"
    )
    xvfb = shutil.which("xvfb-run")
    assert xvfb, "xvfb-run missing: apt-get install $(cat .ci/apt-packages.txt)"
    run = subprocess.run(
        [xvfb, "-a", sys.executable, "-c", script],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert run.returncode == 0, run.stderr[-2000:]
    assert "True" in run.stdout.splitlines()  # PyBullet prints its own lines around it


def test_render_rgb_array_headless():
    env = gym.make(cpgquad.CPG_ENV_ID, render_mode="rgb_array", max_episode_steps=5)
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (240, 320, 3) and frame.dtype == np.uint8
    assert frame.std() > 5  # an image, not a blank
    env.close()

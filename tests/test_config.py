"""Hydra configs compose from the installed package and build the env; the app runs anywhere."""

import shutil
import subprocess
import tomllib
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from hydra import compose, initialize_config_module

import cpgquad
from cpgquad.config import env_kwargs_from_config, make_env, register_all

register_all()


def composed(overrides=(), config_name="urdf"):
    with initialize_config_module(config_module="cpgquad.conf", version_base="1.3"):
        return compose(config_name=config_name, overrides=["+env=cpg", "+cpg=paper", *overrides])


def test_defaults_are_the_papers_and_ours():
    cfg = composed()
    assert cfg.cpg.f == 10.0 and cfg.cpg.R == 0.4 and cfg.cpg.X == 0.04 and cfg.cpg.mu == 20.0
    assert cfg.cpg.dt == cfg.sim.dt == pytest.approx(1 / 240)
    assert cfg.robot.servo_max_velocity == cpgquad.RobotSpec().servo_max_velocity
    assert dict(cfg.morphology.bounds)["hind_leg_length"] == [0.8, 1.2]


def test_the_fast_sim_is_the_default_at_four_times_its_physics_step():
    default, fast = composed(), composed(["sim=pybullet_fast"])
    assert default.sim.substeps == 4 * fast.sim.substeps == 20
    assert {k: v for k, v in fast.sim.items() if k != "substeps"} == {
        k: v for k, v in default.sim.items() if k != "substeps"
    }
    _, kwargs, _ = env_kwargs_from_config(default)
    assert kwargs["sim"].physics_dt == pytest.approx(1 / 4800)
    _, kwargs, _ = env_kwargs_from_config(fast)
    assert kwargs["sim"].physics_dt == pytest.approx(1 / 1200)


def test_the_small_presets_take_the_fast_sim_and_the_paper_s_the_default():
    with initialize_config_module(config_module="cpgquad.conf", version_base="1.3"):
        for experiment, substeps in (("smoke", 5), ("quick", 5), ("paper", 20)):
            cfg = compose(config_name="coopt", overrides=[f"experiment={experiment}"])
            assert cfg.sim.substeps == substeps, experiment


def test_config_builds_the_env_it_describes():
    cfg = composed(["morphology.hind_leg_length=1.2", "env.max_episode_steps=7"])
    env = make_env(cfg)
    obs, _ = env.reset(seed=0)
    assert env.spec.id == cpgquad.CPG_ENV_ID and env.spec.max_episode_steps == 7
    assert obs[-2] == pytest.approx(1.2)
    env.close()
    vanilla = composed(["env=vanilla"])
    env_id, _, horizon = env_kwargs_from_config(vanilla)
    assert (env_id, horizon) == (cpgquad.VANILLA_ENV_ID, 24000)


@pytest.mark.parametrize(
    ("override", "fragment"),
    [
        ("env.kind=legs", "env.kind = 'legs' is not allowed"),
        ("cpg.dt=0.002", "cpg.dt = 0.002 differs from sim.dt"),
        ("morphology.bounds.body_width=[1.2,0.8]", "body_width bounds are inverted"),
        ("env.max_episode_steps=-3", "must be a positive number of steps"),
        ("sim.max_tilt=0", "max_tilt = 0.0 must be > 0"),
    ],
)
def test_bad_values_are_caught_before_the_env_starts(override, fragment):
    cfg = composed([override])
    with pytest.raises(ValueError) as err:
        env_kwargs_from_config(cfg)
    assert fragment in str(err.value)


def run_urdf_app(*args, cwd):
    script = shutil.which("cpgquad-urdf")
    assert script, "the console script cpgquad-urdf is not installed"
    return subprocess.run([script, *args], cwd=cwd, capture_output=True, text=True, timeout=120)


def test_every_config_and_template_ships_in_the_wheel():
    """Each config, URDF template and sketch template matches a package-data glob."""
    package = Path(cpgquad.__file__).parent
    with open(package.parent / "pyproject.toml", "rb") as handle:
        globs = tomllib.load(handle)["tool"]["setuptools"]["package-data"]["cpgquad"]
    shipped = {path for pattern in globs for path in package.glob(pattern)}
    needed = {
        path
        for folder in ("conf", "urdf", "export/templates")
        for path in (package / folder).rglob("*")
        if path.is_file() and path.suffix in (".yaml", ".urdf", ".tmpl")
    }
    assert needed and needed <= shipped, sorted(str(p) for p in needed - shipped)


def test_urdf_app_from_any_folder(tmp_path):
    result = run_urdf_app("morphology.hind_leg_length=1.2", f"out={tmp_path}/robots", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    path = result.stdout.strip().splitlines()[-1]
    with open(path) as handle:
        text = handle.read()
    expected_length = cpgquad.RobotSpec().leg_length * 1.2
    assert f'length="{expected_length!r}"' in text
    assert not (tmp_path / "outputs").exists()


@pytest.mark.parametrize(
    ("override", "fragment"),
    [
        (
            "morphology.hind_leg_length=1.3",
            "hind_leg_length = 1.3 is outside its bounds [0.8, 1.2]",
        ),
        ("robot.leg_radius=-1", "leg_radius = -1.0 must be > 0"),
        ("morphology.tail=1", "morphology.tail is not a config key; allowed here: body_width,"),
    ],
)
def test_urdf_app_bad_input(tmp_path, override, fragment):
    result = run_urdf_app(override, f"out={tmp_path}", cwd=tmp_path)
    assert result.returncode != 0
    assert fragment in result.stderr
    assert "Traceback" not in result.stderr
    assert list(tmp_path.glob("*.urdf")) == []


def test_gym_make_with_module_prefix():
    env = gym.make("cpgquad:cpgquad/QuadrupedCPG-v0", max_episode_steps=2)
    obs, _ = env.reset(seed=0)
    assert np.isfinite(obs).all()
    env.close()

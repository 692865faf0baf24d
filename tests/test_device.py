"""agent.device: auto picks CUDA when present, bad names and absent CUDA are one-line errors."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch as th

from cpgquad import CPG_ENV_ID
from cpgquad.agents import DualSAC, DualSACConfig, MorphologyPolicy
from cpgquad.agents.device import resolve_device
from cpgquad.errors import ConfigError

HAS_CUDA = th.cuda.is_available()


def test_auto_is_cuda_exactly_when_torch_sees_cuda() -> None:
    assert resolve_device("auto").type == ("cuda" if HAS_CUDA else "cpu")
    assert DualSACConfig().device == "auto"
    assert DualSACConfig().torch_device == resolve_device("auto")
    assert resolve_device("cpu") == th.device("cpu")


@pytest.mark.parametrize("name", ["gpu", "CUDA", "cuda:", "cuda:x", "", "mps0"])
def test_unknown_device_names_are_refused_with_the_allowed_ones(name: str) -> None:
    with pytest.raises(ConfigError) as err:
        DualSACConfig(device=name)
    message = str(err.value)
    assert f"agent.device = {name!r} is not allowed" in message
    assert "auto, cpu, cuda or cuda:<index>" in message and "\n" not in message


@pytest.mark.skipif(HAS_CUDA, reason="checks the error on a machine without CUDA")
@pytest.mark.parametrize("name", ["cuda", "cuda:0"])
def test_cuda_without_cuda_is_an_error_not_a_silent_cpu_run(name: str) -> None:
    with pytest.raises(ConfigError, match=f"agent.device = '{name}' but torch finds no CUDA"):
        DualSACConfig(device=name)


def test_cuda_index_beyond_the_devices_is_refused() -> None:
    name = f"cuda:{max(th.cuda.device_count(), 1) + 3}"
    with pytest.raises(ConfigError, match=r"agent\.device"):
        resolve_device(name)


@pytest.mark.cuda
@pytest.mark.skipif(not HAS_CUDA, reason="needs a CUDA device")
def test_dual_sac_trains_saves_and_loads_on_the_gpu(tmp_path) -> None:
    def env() -> gym.Env:
        return gym.make(CPG_ENV_ID, max_episode_steps=10)

    kwargs = {"buffer_size": 200, "pop_buffer_size": 400, "batch_size": 8, "learning_starts": 5}
    model = DualSAC(
        MorphologyPolicy, env(), device="cuda", policy_kwargs={"net_arch": [16, 16]}, **kwargs
    )
    model.learn(30)
    stacked = [*model._twin.leaves(), model.log_ent_coef]
    assert all(t.device.type == "cuda" for t in stacked)
    assert all(p.device.type == "cuda" for p in model.pop_policy.parameters())
    model.save(tmp_path / "model.zip")
    model.save_replay_buffers(tmp_path)
    loaded = DualSAC.load(tmp_path / "model.zip", env=env(), device="cuda")
    loaded.load_replay_buffers(tmp_path)
    obs = model.pop_replay_buffer.observations[:6, 0]
    for network in ("population", "individual"):
        np.testing.assert_array_equal(
            loaded.predict(obs, deterministic=True, network=network)[0],
            model.predict(obs, deterministic=True, network=network)[0],
        )
    loaded.learn(10, reset_num_timesteps=False)  # training continues on the GPU

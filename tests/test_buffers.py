"""Incremental replay-buffer persistence: append-only chunks, a manifest, exact restores."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap

import gymnasium as gym
import numpy as np
import pytest
import torch as th

from cpgquad import CPG_ENV_ID, Morphology
from cpgquad.agents import DualSAC, MorphologyPolicy
from cpgquad.agents.buffers import prune_log, read_manifest
from cpgquad.agents.dual_sac import REPLAY_MANIFEST
from cpgquad.errors import ConfigError

ARRAYS = ("observations", "next_observations", "actions", "rewards", "dones", "timeouts")
SMALL = {
    "policy_kwargs": {"net_arch": [8, 8]},
    "batch_size": 4,
    "learning_starts": 4,
    "device": "cpu",
}


@pytest.fixture(autouse=True, scope="module")
def one_torch_thread():
    threads = th.get_num_threads()
    th.set_num_threads(1)
    yield
    th.set_num_threads(threads)


def make_model(buffer_size: int = 200, pop_buffer_size: int = 400, seed: int = 0) -> DualSAC:
    env = gym.make(CPG_ENV_ID, max_episode_steps=10)
    return DualSAC(
        MorphologyPolicy,
        env,
        buffer_size=buffer_size,
        pop_buffer_size=pop_buffer_size,
        seed=seed,
        **SMALL,
    )


def chunk_files(directory) -> list:
    log = directory / "replay"
    return sorted(p.relative_to(log) for p in log.rglob("*.npz"))


def assert_same_buffers(restored: DualSAC, original: DualSAC) -> None:
    for name in ("pop_replay_buffer", "replay_buffer"):
        a, b = getattr(restored, name), getattr(original, name)
        assert (a.pos, a.full) == (b.pos, b.full), name
        n = b.size()  # the rows sampling can reach (a reset buffer keeps stale rows after it)
        for array in ARRAYS:
            np.testing.assert_array_equal(
                getattr(a, array)[:n], getattr(b, array)[:n], err_msg=name
            )


def test_each_save_appends_only_the_new_rows(tmp_path) -> None:
    model = make_model()
    model.learn(12)
    model.save_replay_buffers(tmp_path)
    first = chunk_files(tmp_path)
    assert [str(p.parent) for p in first] == ["ind", "pop"]
    model.learn(7, reset_num_timesteps=False)
    model.save_replay_buffers(tmp_path)
    second = chunk_files(tmp_path)
    assert set(first) < set(second) and len(second) == 4  # the old chunks are untouched
    model.save_replay_buffers(tmp_path)  # nothing new: no new file
    assert chunk_files(tmp_path) == second
    manifest = json.loads((tmp_path / REPLAY_MANIFEST).read_text())
    pop = manifest["buffers"]["pop"]
    assert [(c["first"], c["rows"]) for c in pop["chunks"]] == [(0, 12), (12, 7)]
    assert all(c["bytes"] == (tmp_path / c["file"]).stat().st_size for c in pop["chunks"])
    restored = make_model(seed=1)
    restored.load_replay_buffers(tmp_path)
    assert_same_buffers(restored, model)


def test_a_wrapped_ring_and_an_emptied_buffer_restore_slot_for_slot(tmp_path) -> None:
    model = make_model(buffer_size=8, pop_buffer_size=10)
    for steps in (6, 5, 9):  # D_pop (10 slots) wraps twice, D_ind (8) once
        model.learn(steps, reset_num_timesteps=False)
        model.save_replay_buffers(tmp_path)
    model.start_morphology(Morphology(hind_leg_length=1.1))  # empties D_ind
    model.learn(3, reset_num_timesteps=False)
    model.save_replay_buffers(tmp_path)
    state = read_manifest(tmp_path / REPLAY_MANIFEST)
    assert state["pop"]["added"] == 23 and state["pop"]["pos"] == 3 and state["pop"]["full"]
    # rows 13..22 are in the ring: the chunk of rows 0..5 is no longer listed
    assert [(c["first"], c["rows"]) for c in state["pop"]["chunks"]] == [(11, 9), (20, 3)]
    assert [(c["first"], c["rows"]) for c in state["ind"]["chunks"]] == [(0, 3)]
    prune_log(tmp_path / "replay", state)
    assert len(chunk_files(tmp_path)) == 3
    restored = make_model(buffer_size=8, pop_buffer_size=10, seed=1)
    restored.load_replay_buffers(tmp_path)
    assert_same_buffers(restored, model)
    # the restored model continues the same log: its next save appends one chunk per buffer
    restored.learn(2, reset_num_timesteps=False)
    restored.save_replay_buffers(tmp_path)
    assert len(chunk_files(tmp_path)) == 5


def test_missing_chunk_or_manifest_is_a_clear_error(tmp_path) -> None:
    model = make_model()
    with pytest.raises(ConfigError, match=r"manifest .* does not exist"):
        model.load_replay_buffers(tmp_path)
    model.learn(6)
    model.save_replay_buffers(tmp_path)
    next((tmp_path / "replay" / "pop").glob("*.npz")).unlink()
    with pytest.raises(ConfigError, match=r"chunk .* is missing"):
        make_model().load_replay_buffers(tmp_path)


KILLED_SAVE = textwrap.dedent(
    """
    import os, signal, sys
    import gymnasium as gym, numpy as np
    import cpgquad.agents.buffers as buffers
    from cpgquad import CPG_ENV_ID
    from cpgquad.agents import DualSAC, MorphologyPolicy

    ARRAYS = ("observations", "next_observations", "actions", "rewards", "dones", "timeouts")
    directory = sys.argv[1]
    model = DualSAC(MorphologyPolicy, gym.make(CPG_ENV_ID, max_episode_steps=10), seed=0,
                    buffer_size=200, pop_buffer_size=400, batch_size=4, learning_starts=4,
                    policy_kwargs={"net_arch": [8, 8]}, device="cpu")
    model.learn(15)
    model.save_replay_buffers(directory)
    # the reference: the whole filled part of both buffers, one file, at the first save
    arrays = {f"{role}.{name}": getattr(buffer, name)
              for role, buffer in (("pop", model.pop_replay_buffer), ("ind", model.replay_buffer))
              for name in ARRAYS}
    np.savez(os.path.join(directory, "whole.npz"), **arrays)
    model.learn(9, reset_num_timesteps=False)
    writes = []
    real = buffers.atomic_write

    def write_then_die(path, content):
        writes.append(path)
        if len(writes) == 2:  # after D_pop's new chunk, before D_ind's and the manifest
            os.kill(os.getpid(), signal.SIGKILL)
        return real(path, content)

    buffers.atomic_write = write_then_die
    model.save_replay_buffers(directory)
    """
)


def test_kill_9_between_two_chunks_restores_the_previous_save_exactly(tmp_path) -> None:
    result = subprocess.run(
        [sys.executable, "-c", KILLED_SAVE, str(tmp_path)], capture_output=True, timeout=120
    )
    assert result.returncode == -signal.SIGKILL, result.stderr.decode()[-2000:]
    assert len(list((tmp_path / "replay" / "pop").glob("*.npz"))) == 2  # the orphan is there
    restored = make_model(seed=3)
    restored.load_replay_buffers(tmp_path)  # the manifest of the first save
    with np.load(tmp_path / "whole.npz") as whole:
        for role, buffer in (("pop", restored.pop_replay_buffer), ("ind", restored.replay_buffer)):
            assert buffer.pos == 15 and not buffer.full
            for name in ARRAYS:
                np.testing.assert_array_equal(getattr(buffer, name), whole[f"{role}.{name}"])
    # saving again from the restored state writes over the orphan and lists it exactly once
    restored.learn(9, reset_num_timesteps=False)
    restored.save_replay_buffers(tmp_path)
    state = read_manifest(tmp_path / REPLAY_MANIFEST)
    assert [(c["first"], c["rows"]) for c in state["pop"]["chunks"]] == [(0, 15), (15, 9)]
    assert not list(tmp_path.rglob(".*.tmp")), os.listdir(tmp_path / "replay" / "pop")

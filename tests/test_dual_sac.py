"""DualSAC (issue 3), in the style of sb3-contrib's test_run.py and test_save_load.py."""

from __future__ import annotations

import copy
import io
import math

import gymnasium as gym
import numpy as np
import psutil
import pytest
import torch as th
from stable_baselines3 import SAC
from stable_baselines3.common.callbacks import BaseCallback, CheckpointCallback
from stable_baselines3.common.logger import Logger
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

from cpgquad import CPG_ENV_ID, VANILLA_ENV_ID, Morphology
from cpgquad.agents import DualSAC, MorphologyEncoder, MorphologyPolicy

HORIZON = 10
SMALL = {
    "policy_kwargs": {"net_arch": [16, 16]},
    "batch_size": 8,
    "buffer_size": 200,
    "learning_starts": 5,
    "device": "cpu",
}
OTHER_BODY = Morphology.from_array([1.1, 0.9, 1.2, 1.0, 0.8, 1.15])
BUFFER_ARRAYS = ("observations", "next_observations", "actions", "rewards", "dones", "timeouts")


def make_env(env_id: str = CPG_ENV_ID) -> gym.Env:
    return gym.make(env_id, max_episode_steps=HORIZON)


def make_model(env_id: str = CPG_ENV_ID, seed: int = 0, **kwargs) -> DualSAC:
    options = {**SMALL, "pop_buffer_size": 400, **kwargs}
    return DualSAC(MorphologyPolicy, make_env(env_id), seed=seed, **options)


def trained_on_two_bodies() -> DualSAC:
    """Trained on the nominal body, then on OTHER_BODY: population and individual differ."""
    model = make_model()
    model.learn(20)
    model.start_morphology(OTHER_BODY)
    model.learn(15, reset_num_timesteps=False)
    return model


def xi_of(observations: np.ndarray) -> np.ndarray:
    return observations[..., -len(OTHER_BODY.to_array()) :]


@pytest.fixture(autouse=True, scope="module")
def one_torch_thread():
    """Tiny nets: intra-op threads only add waiting, badly so on a shared machine."""
    threads = th.get_num_threads()
    th.set_num_threads(1)
    yield
    th.set_num_threads(threads)


class CountSteps(BaseCallback):
    def __init__(self) -> None:
        super().__init__()
        self.calls = 0

    def _on_step(self) -> bool:
        self.calls += 1
        return True


@pytest.mark.parametrize("env_id", [CPG_ENV_ID, VANILLA_ENV_ID])
def test_learning_runs_with_callback_and_progress_bar(env_id: str) -> None:
    model = make_model(env_id)
    callback = CountSteps()
    model.learn(total_timesteps=3 * HORIZON, callback=callback, progress_bar=True)
    assert callback.calls == 3 * HORIZON
    assert model.num_timesteps == 3 * HORIZON
    logged = set(model.logger.name_to_value)
    for network in ("pop", "ind"):
        for key in ("actor_loss", "critic_loss", "ent_coef", "ent_coef_loss"):
            assert f"train/{network}/{key}" in logged


def test_tensorboard_has_separate_population_and_individual_keys(tmp_path) -> None:
    model = make_model(tensorboard_log=str(tmp_path))
    model.learn(2 * HORIZON, log_interval=1)
    (run,) = tmp_path.iterdir()
    tags = EventAccumulator(str(run)).Reload().Tags()["scalars"]
    for key in ("actor_loss", "critic_loss", "ent_coef"):
        assert f"train/pop/{key}" in tags and f"train/ind/{key}" in tags


def test_policy_has_the_fig4_morphology_encoder() -> None:
    model = make_model(policy_kwargs={})  # default sizes
    for policy in (model.policy, model.pop_policy):
        for net in (policy.actor, policy.critic, policy.critic_target):
            encoder = net.features_extractor
            assert isinstance(encoder, MorphologyEncoder)
            fc = encoder.xi_net[0]
            assert (fc.in_features, fc.out_features) == (6, 20)  # e_t : xi = 40 : 20
            assert encoder.features_dim == 60
        hidden = [m.out_features for m in policy.actor.latent_pi if isinstance(m, th.nn.Linear)]
        assert hidden == [256, 256]
        assert any(isinstance(m, th.nn.ReLU) for m in policy.actor.latent_pi)
    # the encoder passes e_t through and feeds only xi to the FC layer
    encoder = model.policy.actor.features_extractor
    obs = th.rand(3, 46)
    features = encoder(obs)
    assert th.equal(features[:, :40], obs[:, :40])
    assert th.allclose(features[:, 40:], th.relu(encoder.xi_net[0](obs[:, 40:])))


def test_table_one_defaults() -> None:
    model = DualSAC("MorphologyPolicy", make_env(), device="cpu")
    assert (model.gamma, model.tau, model.batch_size) == (0.99, 5e-3, 256)
    assert model.learning_rate == 3e-4
    assert model.train_freq.frequency == 1 and model.gradient_steps == 1
    assert model.target_update_interval == 1
    assert model.replay_buffer.buffer_size == 1_000_000
    assert model.pop_replay_buffer.buffer_size == 10_000_000
    assert model.ent_coef_optimizer is not None  # entropy coefficients learned


def test_start_morphology_copies_population_and_empties_individual_buffer() -> None:
    model = make_model()
    model.learn(25)
    pop_size = model.pop_replay_buffer.size()
    assert pop_size == 25
    model.start_morphology(OTHER_BODY)

    ind_state, pop_state = model.policy.state_dict(), model.pop_policy.state_dict()
    assert ind_state.keys() == pop_state.keys()
    assert any("critic_target" in key for key in ind_state)
    for key, value in ind_state.items():
        assert th.equal(value, pop_state[key]), key
    assert model.log_ent_coef[0].item() == model.log_ent_coef[1].item()
    # the optimizers hold both networks' parameters stacked, population rows first: the
    # individual rows of the Adam moments are the population's too
    for optimizer in (model.actor_optimizer, model.critic_optimizer, model.ent_coef_optimizer):
        (group,) = optimizer.param_groups
        for param in group["params"]:
            half = param.shape[0] // 2
            for key in ("exp_avg", "exp_avg_sq"):
                moment = optimizer.state[param][key]
                assert moment.abs().sum() > 0
                assert th.equal(moment[:half], moment[half:])
    assert model.replay_buffer.size() == 0
    assert model.pop_replay_buffer.size() == pop_size

    k = 7
    model.learn(k, reset_num_timesteps=False)
    assert model.replay_buffer.size() == k
    assert model.pop_replay_buffer.size() == pop_size + k
    # the env now simulates the new body: its xi is in every new transition, in both buffers
    new = OTHER_BODY.to_array()
    np.testing.assert_allclose(xi_of(model.replay_buffer.observations[:k, 0]), [new] * k, rtol=1e-6)
    np.testing.assert_allclose(
        xi_of(model.pop_replay_buffer.observations[pop_size : pop_size + k, 0]),
        [new] * k,
        rtol=1e-6,
    )
    np.testing.assert_allclose(xi_of(model.pop_replay_buffer.observations[:pop_size, 0]), 1.0)


def test_start_morphology_rejects_a_bad_body_before_changing_anything() -> None:
    model = make_model()
    model.learn(12)
    with pytest.raises(ValueError, match="body_width"):
        model.start_morphology([5.0, 1, 1, 1, 1, 1])
    assert model.replay_buffer.size() == 12


def test_after_training_population_and_individual_differ() -> None:
    model = trained_on_two_bodies()
    ind_state, pop_state = model.policy.state_dict(), model.pop_policy.state_dict()
    for key, value in ind_state.items():
        assert not th.equal(value, pop_state[key]), key


def test_predict_is_unchanged_by_save_and_load(tmp_path) -> None:
    model = trained_on_two_bodies()
    obs = model.pop_replay_buffer.observations[:6, 0]
    networks = ("population", "individual")
    before = {net: model.predict(obs, deterministic=True, network=net)[0] for net in networks}
    assert not np.allclose(before["population"], before["individual"])

    model.save(tmp_path / "model.zip")
    loaded = DualSAC.load(tmp_path / "model.zip", env=make_env(), device="cpu")
    for net in networks:
        np.testing.assert_array_equal(
            loaded.predict(obs, deterministic=True, network=net)[0], before[net]
        )
    assert th.equal(loaded.log_ent_coef, model.log_ent_coef)
    for name in ("actor_optimizer", "critic_optimizer", "ent_coef_optimizer"):
        saved, restored = getattr(model, name).state_dict(), getattr(loaded, name).state_dict()
        assert saved["state"].keys() == restored["state"].keys()
        for index, state in saved["state"].items():
            for key, value in state.items():
                assert th.equal(value, restored["state"][index][key]), (name, index, key)
    with pytest.raises(ValueError, match="network"):
        loaded.predict(obs, network="both")  # type: ignore[arg-type]


def test_replay_buffers_round_trip_and_store_only_the_filled_part(tmp_path) -> None:
    model = trained_on_two_bodies()
    model.save_replay_buffers(tmp_path)
    fresh = make_model(seed=1)
    fresh.load_replay_buffers(tmp_path)
    for saved, loaded in (
        (model.pop_replay_buffer, fresh.pop_replay_buffer),
        (model.replay_buffer, fresh.replay_buffer),
    ):
        n = saved.size()
        assert n > 0 and loaded.size() == n and loaded.pos == saved.pos
        for name in BUFFER_ARRAYS:
            np.testing.assert_array_equal(getattr(loaded, name)[:n], getattr(saved, name)[:n])
    capacity_bytes = sum(getattr(model.pop_replay_buffer, a).nbytes for a in BUFFER_ARRAYS)
    stored_fraction = model.pop_replay_buffer.size() / model.pop_replay_buffer.buffer_size
    pop_files = list((tmp_path / "replay" / "pop").glob("*.npz"))
    assert sum(f.stat().st_size for f in pop_files) < 2 * stored_fraction * capacity_bytes


def test_sb3_checkpoint_callback_saves_both_buffers_and_load_replay_buffer_restores_them(
    tmp_path,
) -> None:
    """What CheckpointCallback(save_replay_buffer=True) and rl-zoo call keeps D_pop too."""
    model = make_model()
    model.learn(20)
    model.start_morphology(OTHER_BODY)  # D_ind now holds only OTHER_BODY, D_pop both bodies
    checkpoints = CheckpointCallback(15, str(tmp_path), save_replay_buffer=True)
    model.learn(15, callback=checkpoints, reset_num_timesteps=False)
    (saved,) = tmp_path.glob("*replay_buffer*")
    fresh = make_model(seed=1)
    fresh.load_replay_buffer(saved)
    for kept, loaded in (
        (model.pop_replay_buffer, fresh.pop_replay_buffer),
        (model.replay_buffer, fresh.replay_buffer),
    ):
        # SB3 calls the callback after env.step and before storing that step's transition
        n = loaded.size()
        assert n == kept.size() - 1
        for name in BUFFER_ARRAYS:
            np.testing.assert_array_equal(getattr(loaded, name)[:n], getattr(kept, name)[:n])
    assert fresh.pop_replay_buffer.size() == 34 and fresh.replay_buffer.size() == 14
    with pytest.raises(TypeError, match="two replay buffers"):
        model.save_replay_buffer(io.BytesIO())


def test_a_wrapped_ring_buffer_loads_oldest_first_into_a_larger_one(tmp_path) -> None:
    model = make_model(buffer_size=8)
    model.learn(13)  # D_ind wrapped around, D_pop (400) holds all 13 in order
    assert model.replay_buffer.full and model.replay_buffer.pos == 5
    model.save_replay_buffers(tmp_path)
    larger = make_model(buffer_size=20)
    larger.load_replay_buffers(tmp_path)
    assert larger.replay_buffer.size() == 8 and not larger.replay_buffer.full
    for name in BUFFER_ARRAYS:
        np.testing.assert_array_equal(
            getattr(larger.replay_buffer, name)[:8], getattr(model.pop_replay_buffer, name)[5:13]
        )
    smaller = make_model(buffer_size=4)
    with pytest.raises(ValueError, match="holds 8 transitions"):
        smaller.load_replay_buffers(tmp_path)


def test_individual_batches_can_mix_in_population_data() -> None:
    model = make_model(ind_pop_fraction=0.5)
    model.learn(20)
    model.start_morphology(OTHER_BODY)
    model.learn(5, reset_num_timesteps=False)
    batch = model._sample_individual(64)
    xi = xi_of(batch.observations.numpy())
    nominal = np.all(np.isclose(xi, 1.0), axis=1)
    # D_ind holds only OTHER_BODY: every nominal row came from D_pop, which is 80 % nominal
    assert 0 < nominal.sum() <= 32
    assert not nominal[:32].any()


def test_twin_step_equals_two_independent_sb3_sac_steps() -> None:
    """One fused gradient step == SB3 SAC.train on pop (D_pop) then on ind (D_ind)."""
    options = {**SMALL, "learning_starts": 10_000}  # collect only; Adam states start empty
    dual = make_model(**options)
    dual.learn(20)
    dual.start_morphology(OTHER_BODY)
    dual.learn(12, reset_num_timesteps=False)
    refs = {}
    for name, seed, alpha in (("pop", 1, 0.5), ("ind", 2, 0.2)):
        refs[name] = SAC(
            MorphologyPolicy, make_env(), ent_coef=f"auto_{alpha}", seed=seed, **options
        )
        refs[name].set_logger(Logger(folder=None, output_formats=[]))
    # distinct starting points for the two networks, and the same data as the references
    dual.pop_policy.load_state_dict(refs["pop"].policy.state_dict())
    dual.policy.load_state_dict(refs["ind"].policy.state_dict())
    with th.no_grad():
        dual.log_ent_coef.copy_(th.tensor([math.log(0.5), math.log(0.2)]))
    refs["pop"].replay_buffer = copy.deepcopy(dual.pop_replay_buffer)
    refs["ind"].replay_buffer = copy.deepcopy(dual.replay_buffer)
    start = {name: copy.deepcopy(ref.policy.state_dict()) for name, ref in refs.items()}

    steps = 3
    np.random.seed(7)
    th.manual_seed(7)
    dual.train(gradient_steps=steps, batch_size=8)
    np.random.seed(7)
    th.manual_seed(7)
    for _ in range(steps):  # same random stream: pop's batch and noise, then ind's
        refs["pop"].train(gradient_steps=1, batch_size=8)
        refs["ind"].train(gradient_steps=1, batch_size=8)

    for index, (name, policy) in enumerate((("pop", dual.pop_policy), ("ind", dual.policy))):
        expected = refs[name].policy.state_dict()
        for key, value in policy.state_dict().items():
            assert not th.equal(expected[key], start[name][key]), f"{name} {key} did not move"
            th.testing.assert_close(value, expected[key], rtol=1e-5, atol=1e-7)
        th.testing.assert_close(dual.log_ent_coef[index : index + 1], refs[name].log_ent_coef)


def test_paper_capacity_buffers_take_memory_only_for_what_is_stored() -> None:
    process = psutil.Process()
    rss_before = process.memory_info().rss
    model = DualSAC(
        MorphologyPolicy,
        make_env(),
        learning_starts=10_000,
        device="cpu",
        policy_kwargs={"net_arch": [16, 16]},
    )  # Table I capacities, 1e6 and 1e7
    buffers = (model.replay_buffer, model.pop_replay_buffer)
    capacity_bytes = sum(getattr(b, a).nbytes for b in buffers for a in BUFFER_ARRAYS)
    assert capacity_bytes > 4e9
    rss_empty = process.memory_info().rss
    model.learn(100)
    rss_filled = process.memory_info().rss
    assert rss_empty - rss_before < 0.05 * capacity_bytes
    assert rss_filled - rss_empty < 0.01 * capacity_bytes


def test_a_fixed_entropy_coefficient_is_used_by_both_networks(tmp_path) -> None:
    model = make_model(ent_coef=0.1)
    model.learn(2 * HORIZON)
    values = model.logger.name_to_value
    assert values["train/pop/ent_coef"] == pytest.approx(0.1)
    assert values["train/ind/ent_coef"] == pytest.approx(0.1)
    model.save(tmp_path / "fixed.zip")
    assert DualSAC.load(
        tmp_path / "fixed.zip", device="cpu"
    ).ent_coef_tensor.item() == pytest.approx(0.1)

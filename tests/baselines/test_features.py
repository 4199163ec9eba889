"""The error-integral observation feature (baselines.rl.features): its recursion, the training VecEnv wrapper across
episode ends (terminal observations included), and the config key's bad values."""

from __future__ import annotations

import math
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import fuzzy_envs  # noqa: F401 - registers the ids
from baselines.rl.config import preprocess
from baselines.rl.features import ErrorIntegral, vec_error_integral

ENV = "DirectDrive2Track-v0"
KW = {"control_dt": 0.01, "duration": 0.05, "sensor_noise": 1e-3, "random_initial_error": 0.1}


def layout(env: gym.Env) -> dict[str, list[int]]:
    return {k: [s.start, s.stop] for k, s in env.unwrapped.obs_layout.items()}


def test_a_constant_error_integrates_to_tau_times_the_error() -> None:
    feature = ErrorIntegral(0.2, 0.01, [0, 2], [4, 6])
    obs = np.zeros(10)
    obs[4:6] = [0.1, -0.3]  # q_ref - q = (0.1, -0.3) rad
    for _ in range(2000):
        out = feature.augment(obs)
    a = math.exp(-0.01 / 0.2)
    np.testing.assert_allclose(out[10:], 0.01 / (1 - a) * np.array([0.1, -0.3]), rtol=1e-6)
    np.testing.assert_allclose(out[10:], 0.2 * np.array([0.1, -0.3]), rtol=0.03)  # ~ tau * e
    assert out.dtype == np.float32 and np.array_equal(out[:10], obs.astype(np.float32))
    feature.reset()
    np.testing.assert_allclose(feature.augment(obs)[10:], 0.01 * np.array([0.1, -0.3]), rtol=1e-6)


def test_the_vec_wrapper_restarts_each_env_at_its_episode_end() -> None:
    from stable_baselines3.common.vec_env import DummyVecEnv

    probe = gym.make(ENV, **KW)
    lay, dt = layout(probe), probe.unwrapped.control_dt
    probe.close()
    venv = vec_error_integral(DummyVecEnv([lambda: gym.make(ENV, **KW)] * 2), 0.3, dt, lay)
    assert venv.observation_space.shape == (12,)
    venv.seed(3)
    obs = venv.reset()
    a, z = math.exp(-dt / 0.3), dt * (obs[:, 4:6] - obs[:, 0:2]).astype(np.float64)
    np.testing.assert_allclose(obs[:, 10:], z, rtol=1e-6)
    rng, ends = np.random.default_rng(0), 0
    for _ in range(12):
        obs, _, dones, infos = venv.step(rng.uniform(-1, 1, (2, 2)).astype(np.float32))
        for i in range(2):
            raw = obs[i, :10].astype(np.float64)
            if dones[i]:
                ends += 1
                term = infos[i]["terminal_observation"]
                assert term.shape == (12,)
                expected_term = a * z[i] + dt * (term[4:6].astype(np.float64) - term[0:2])
                np.testing.assert_allclose(term[10:], expected_term, rtol=1e-5)
                z[i] = dt * (raw[4:6] - raw[0:2])  # the next episode's first observation
            else:
                z[i] = a * z[i] + dt * (raw[4:6] - raw[0:2])
        np.testing.assert_allclose(obs[:, 10:], z, rtol=1e-5, atol=1e-9)
    venv.close()
    assert ends >= 4  # 5 steps per episode: both envs ended twice


@pytest.mark.parametrize("tau", [0, -1.0, float("nan"), "1", True])
def test_a_bad_time_constant_is_refused_naming_it(tau: object) -> None:
    entry = {"n_timesteps": 10, "policy": "MlpPolicy", "error_integral": tau}
    with pytest.raises(ValueError, match=r"error_integral must be .* > 0, got"):
        preprocess("ppo", ENV, entry)


def test_an_env_without_a_joint_reference_is_refused() -> None:
    with pytest.raises(ValueError, match="needs an observation with 'q' and 'q_ref'"):
        ErrorIntegral.from_layout(0.5, 0.01, {"q": [0, 2], "target": [2, 4]})
    with pytest.raises(ValueError, match="equal length"):
        ErrorIntegral(0.5, 0.01, [0, 2], [2, 5])


def test_a_saved_model_sees_at_deployment_what_it_saw_in_training(tmp_path: Path) -> None:
    """SB3Policy (integral from the metadata, then the saved VecNormalize) gives the model the observation the
    training chain (VecErrorIntegral, then VecNormalize) gives it, step by step over an episode."""
    from stable_baselines3.common.vec_env import DummyVecEnv

    from baselines.rl import SB3Policy, TrainSpec, read_metadata, train

    entry = {"n_timesteps": 2048, "n_envs": 16, "policy": "MlpPolicy", "policy_kwargs": "dict(net_arch=[16, 16])",
             "n_steps": 64, "batch_size": 256, "n_epochs": 1, "normalize": "dict(norm_obs=True, norm_reward=True)",
             "error_integral": 0.3, "env_wrapper": [{"gymnasium.wrappers.RescaleAction":
                                                     {"min_action": -1.0, "max_action": 1.0}}]}  # fmt: skip
    kw = {"control_dt": 0.01, "duration": 0.3, "sensor_noise": 1e-3}
    spec = TrainSpec(algo="ppo", env_id=ENV, out=tmp_path / "run", config=preprocess("ppo", ENV, entry),
                     env_kwargs=kw, progress_bar=False, tensorboard=False, save_freq=0, backend="batched")
    folder, meta = read_metadata(train(spec))
    assert meta["error_integral"] == 0.3
    single = gym.make(ENV, **kw)
    policy = SB3Policy.load(folder, single)
    assert policy.stateful and policy.integral is not None
    venv = vec_error_integral(DummyVecEnv([lambda: gym.make(ENV, **kw)]), 0.3, meta["control_dt"], meta["obs_layout"])
    venv.seed(5)
    aug = venv.reset()
    policy.reset()
    low, high = np.asarray(meta["physical_action_low"]), np.asarray(meta["physical_action_high"])
    ends = 0
    for _ in range(45):  # across an episode end (30 steps)
        u, _ = policy.predict(aug[0, :10])
        a, _ = policy.model.predict(policy.normalizer.normalize_obs(aug), deterministic=True)
        np.testing.assert_allclose(u, low + (np.clip(a[0], -1, 1) + 1) * 0.5 * (high - low), rtol=1e-5, atol=1e-5)
        aug, _, dones, _ = venv.step(u[None, :])
        if dones[0]:
            policy.reset()
            ends += 1
    assert ends == 1
    venv.close()
    single.close()

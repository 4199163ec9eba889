"""stable-baselines3 on the batched envs through fuzzy_envs.vector.sb3.SB3VecEnv."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import VecNormalize

import fuzzy_envs  # noqa: F401
from fuzzy_envs.vector.sb3 import SB3VecEnv, make_sb3_vec_env


class CountSteps(BaseCallback):
    def __init__(self) -> None:
        super().__init__()
        self.calls = 0
        self.rollouts = 0

    def _on_step(self) -> bool:
        self.calls += 1
        return True

    def _on_rollout_end(self) -> None:
        self.rollouts += 1


def test_ppo_learns_on_the_batched_env() -> None:
    venv = VecNormalize(make_sb3_vec_env("Planar2Track-v0", 64, control_dt=0.01, duration=0.5))
    callback = CountSteps()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model = PPO("MlpPolicy", venv, n_steps=32, batch_size=1024, n_epochs=2, seed=0, device="cpu")
        model.learn(4096, callback=callback)
    assert model.num_timesteps == 4096 and callback.calls == 64 and callback.rollouts == 2
    assert len(model.ep_info_buffer) > 0 and model.ep_info_buffer[-1]["l"] == 50  # VecMonitor episodes
    obs = venv.reset()
    action, _ = model.predict(obs, deterministic=True)
    assert action.shape == (64, 2) and np.isfinite(action).all()


def test_sb3_contract_terminal_observation_and_seeds() -> None:
    venv = make_sb3_vec_env("ScaraTrack-v0", 3, monitor=False, duration=0.003, info_keys=("error",))
    venv.seed(9)
    obs = venv.reset()
    ref = gym.make_vec("ScaraTrack-v0", num_envs=3, vectorization_mode="vector_entry_point", duration=0.003)
    assert np.array_equal(obs, ref.reset(seed=9)[0])
    for k in range(3):
        obs, rewards, dones, infos = venv.step(np.zeros((3, 2), dtype=np.float32))
        assert rewards.dtype == np.float32 and len(infos) == 3 and all("error" in i for i in infos)
        if k < 2:
            assert not dones.any() and "terminal_observation" not in infos[0]
    assert dones.all() and all(i["TimeLimit.truncated"] for i in infos)
    for _ in range(4):  # NEXT_STEP: three steps, then the autoreset step gives the first observation
        ref_obs = ref.step(np.zeros((3, 2)))[0]
    assert np.array_equal(obs, ref_obs)
    assert all(i["terminal_observation"].shape == obs.shape[1:] for i in infos)
    assert venv.get_attr("obs_layout")[0] == ref.obs_layout and venv.env_is_wrapped(gym.Wrapper) == [False] * 3


def test_refuses_next_step_autoreset() -> None:
    env = gym.make_vec("ScaraTrack-v0", num_envs=2, vectorization_mode="vector_entry_point")
    with pytest.raises(ValueError, match="SAME_STEP"):
        SB3VecEnv(env)


def test_rescaled_actions_equal_the_single_env_with_rescale_action() -> None:
    from gymnasium.wrappers import RescaleAction

    venv = make_sb3_vec_env("Planar2Track-v0", 2, monitor=False)
    venv.seed(3)
    venv.reset()
    single = RescaleAction(gym.make("Planar2Track-v0"), np.float32(-1.0), np.float32(1.0))
    single.reset(seed=3)
    actions = np.random.default_rng(0).uniform(-1.2, 1.2, (20, 2, 2)).astype(np.float32)
    for a in actions:
        obs = venv.step(a)[0]
        assert np.array_equal(obs[0], single.step(a[0])[0])

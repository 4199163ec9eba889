"""Every policy the scripts know, on every env it applies to: the Policy contract holds."""

from __future__ import annotations

import importlib

import gymnasium as gym
import numpy as np
import pytest

import fuzzy_envs
from fuzzy_envs.controller import Controller
from fuzzy_envs.policy import Policy
from fuzzybench.policies import CANDIDATES, RL_MODELS, available_policies

TRACKING = ["Planar2Track-v0", "DirectDrive2Track-v0", "ScaraTrack-v0"]
CASES = [
    (name, env_id)
    for name, entry in available_policies().items()
    for env_id in (TRACKING if entry.envs is None else entry.envs)
    if env_id in fuzzy_envs.ENV_IDS
]


def test_every_listed_policy_is_available() -> None:
    """Nothing silently drops out of the benchmark: every listed method and shipped model loads."""
    assert set(CANDIDATES) | set(RL_MODELS) <= set(available_policies())


@pytest.mark.parametrize("name", sorted(CANDIDATES))
def test_every_controller_has_the_one_predict(name: str) -> None:
    """The predict scaffolding exists once: every listed controller is a Controller and writes only
    its control law (the SB3 models are adapters, not controllers)."""
    module, cls_name, _ = CANDIDATES[name]
    cls = getattr(importlib.import_module(module), cls_name)
    assert issubclass(cls, Controller)
    assert cls.predict is Controller.predict, f"{cls_name} overrides predict"


@pytest.mark.parametrize(("name", "env_id"), CASES)
def test_policy_contract(name: str, env_id: str) -> None:
    entry = available_policies()[name]
    factory = entry.factory
    env = gym.make(env_id, **entry.env_kwargs)
    policy = factory(env)
    assert isinstance(policy, Policy)
    obs, _ = env.reset(seed=0)
    actions = []
    for _ in range(20):
        action, state = policy.predict(obs, deterministic=True)
        assert state is None
        action = np.asarray(action)
        assert action.shape == env.action_space.shape
        assert np.all(np.isfinite(action))
        assert env.action_space.contains(action.astype(env.action_space.dtype))
        actions.append(action.copy())
        obs, *_ = env.step(action)
    # reset() + the same episode gives the same actions (deterministic, state cleared)
    policy.reset()
    obs, _ = env.reset(seed=0)
    for expected in actions:
        action, _ = policy.predict(obs, deterministic=True)
        np.testing.assert_allclose(action, expected, rtol=1e-6, atol=1e-9)
        obs, *_ = env.step(action)
    env.close()

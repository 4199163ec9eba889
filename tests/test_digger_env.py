"""WireDiggerTrack-v0 / WireDiggerDig-v0: API, determinism, pull-only wires, soil, bad input."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import fuzzy_envs
from fuzzy_envs.tasks.soil import SoilParams

IDS = ["WireDiggerTrack-v0", "WireDiggerDig-v0"]


def _ctc_action(env: gym.Env, obs: np.ndarray, model: object, kp: float = 400.0, kv: float = 40.0) -> np.ndarray:
    lay = env.unwrapped.obs_layout
    q, qd, qr, qdr, qddr = (obs[lay[k]].astype(float) for k in ("q", "qd", "q_ref", "qd_ref", "qdd_ref"))
    v = qddr + kv * (qdr - qd) + kp * (qr - q)
    return model.actuator_inputs(q, model.inverse_dynamics(q, qd, v)).astype(np.float32)  # type: ignore[attr-defined]


def test_ids_are_registered() -> None:
    for env_id in IDS:
        assert env_id in fuzzy_envs.ENV_IDS and env_id in gym.registry


@pytest.mark.parametrize(
    "kwargs", [{}, {"trajectory": "random", "sensor_noise": 1e-4, "velocity_estimate": "difference"}]
)
@pytest.mark.parametrize("env_id", IDS)
def test_check_env_gymnasium_and_sb3(env_id: str, kwargs: dict) -> None:
    if env_id.endswith("Dig-v0"):
        kwargs = {"soil": "compacted", "soil_spread": 0.2} if kwargs else {}
    env = gym.make(env_id, **kwargs)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        check_env(env.unwrapped, skip_render_check=True)
        sb3 = pytest.importorskip("stable_baselines3.common.env_checker")
        sb3.check_env(env, warn=False)
    env.close()
    env.close()  # idempotent


@pytest.mark.parametrize("env_id", IDS)
def test_layout_contract_and_action_bounds(env_id: str) -> None:
    env = gym.make(env_id)
    base = env.unwrapped
    obs, _ = env.reset(seed=0)
    for key in ("q", "qd", "q_ref", "qd_ref", "qdd_ref"):
        assert base.obs_layout[key].stop - base.obs_layout[key].start == 4
    assert max(s.stop for s in base.obs_layout.values()) == obs.shape[0]
    assert base.control_dt == 1e-3 and base.robot_name == "wire_digger"
    assert base.nominal_model().mass_matrix(obs[base.obs_layout["q"]].astype(float)).shape == (4, 4)
    np.testing.assert_allclose(base.action_space.low[2:], 0.0)
    np.testing.assert_allclose(base.action_space.high, [40.64, 40.64, 1.49, 1.49, 4.79], atol=0.01)
    env.close()


@pytest.mark.parametrize(("env_id", "kwargs"), [(IDS[0], {"trajectory": "random"}), (IDS[1], {"soil_spread": 0.3})])
def test_same_seed_same_episode(env_id: str, kwargs: dict) -> None:
    runs = []
    for _ in range(2):
        env = gym.make(env_id, **kwargs)
        obs, _ = env.reset(seed=11)
        rng = np.random.default_rng(0)
        trace = [obs]
        for _ in range(150):
            obs, *_ = env.step(rng.uniform(env.action_space.low, env.action_space.high).astype(np.float32))
            trace.append(obs)
        runs.append(np.array(trace))
        env.close()
    np.testing.assert_array_equal(runs[0], runs[1])
    if env_id == IDS[0]:  # another seed draws another random reference
        env = gym.make(env_id, **kwargs)
        env.reset(seed=11)
        first = env.unwrapped.reference(1.0)[0]
        env.reset(seed=12)
        assert not np.allclose(env.unwrapped.reference(1.0)[0], first)
        env.close()


def test_wires_only_pull_and_negative_inputs_clip_to_zero() -> None:
    env = gym.make("WireDiggerTrack-v0", duration=0.2)
    env.reset(seed=0)
    rng = np.random.default_rng(1)
    slack_seen = False
    for _ in range(200):
        u = rng.uniform(-5, 5, 5).astype(np.float32)
        _, _, term, trunc, info = env.step(u)
        assert np.all(info["tension"] >= 0.0)
        assert np.all(info["applied_input"][2:] >= 0.0)
        slack_seen |= bool(info["slack"].any())
        if term or trunc:
            break
    assert slack_seen
    env.close()


def test_soil_force_zero_above_surface_and_resists_below() -> None:
    env = gym.make("WireDiggerDig-v0", soil="compacted")
    base = env.unwrapped
    env.reset(seed=0)
    q = base.reference(0.0)[0]
    tip, jac = base.kin.tip_jacobian(q)
    assert tip[2] > 0.0
    np.testing.assert_array_equal(base._soil_force(tip, jac, np.ones(4)), 0.0)
    below = tip.copy()
    below[2] = -0.03
    qd = np.array([0.0, 0.3, 0.0, 0.0])
    force = base._soil_force(below, jac, qd)
    assert np.linalg.norm(force) > 0.0 and force @ (jac @ qd) < 0.0  # opposes the tip velocity
    env.close()


def test_dig_cycle_penetrates_and_collects_soil() -> None:
    env = gym.make("WireDiggerDig-v0", duration=6.0)
    model = env.unwrapped.nominal_model()
    obs, _ = env.reset(seed=0)
    peak_force = 0.0
    while True:
        obs, _, term, trunc, info = env.step(_ctc_action(env, obs, model))
        peak_force = max(peak_force, float(np.linalg.norm(info["soil_force"])))
        if term or trunc:
            break
    assert "failure" not in info
    assert info["max_depth"] > 0.02 and info["collected_mass"] > 0.05 and peak_force > 1.0
    assert np.all(info["peak_tension"] > 0.0)
    env.close()


def test_unknown_kwarg_names_the_allowed_ones() -> None:
    with pytest.raises(TypeError, match=r"unknown keyword argument\(s\) \['soil_type'\]; allowed: .*soil"):
        gym.make("WireDiggerDig-v0", soil_type="compacted")


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"soil": "mud"}, "soil preset 'mud'"),
        ({"depth": -0.1}, "depth"),
        ({"control_dt": 1.3e-3}, "whole multiple"),
        ({"payload_kg": float("nan")}, "payload_kg"),
        ({"initial_error": [1.0, 2.0]}, "initial_error"),
        ({"trajectory": "zigzag"}, "trajectory"),
    ],
)
def test_bad_kwargs_raise(kwargs: dict, match: str) -> None:
    env_id = "WireDiggerTrack-v0" if "trajectory" in kwargs else "WireDiggerDig-v0"
    with pytest.raises(ValueError, match=match):
        gym.make(env_id, **kwargs)


@pytest.mark.parametrize("bad", [[np.nan, 0, 0, 0, 0], [0.0, 0.0, 0.0, 0.0]])
def test_bad_actions_raise(bad: list[float]) -> None:
    env = gym.make("WireDiggerTrack-v0")
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"finite|shape"):
        env.step(np.array(bad, np.float32))
    env.close()


def test_soil_params_instance_is_accepted() -> None:
    env = gym.make("WireDiggerDig-v0", soil=SoilParams.preset("compacted"))
    assert env.unwrapped.soil.name == "compacted"
    env.close()

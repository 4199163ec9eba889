"""Bad input to the envs ends in a clear exception naming the value and what is allowed — or, for a
state that overflows, in a terminated episode with ``info["failure"]`` — never in a non-finite
observation, reward or a hang."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import fuzzy_envs

FAMILIES = ["Planar2Track-v0", "Planar2Reach-v0", "WireDiggerTrack-v0"]


@pytest.mark.parametrize(
    ("env_id", "kwargs", "match"),
    [
        ("Planar2Track-v0", {"initial_error": 1e300}, r"initial_error must be .*<= 3\.14159.*got 1e\+300"),
        ("Planar2Track-v0", {"random_initial_error": 1e200}, r"random_initial_error must be .*<= 3\.14159"),
        ("Planar2Track-v0", {"sensor_noise": 1e39}, r"sensor_noise must be .*<= 1 \[rad\], got 1e\+39"),
        ("WireDiggerTrack-v0", {"sensor_noise": 1e39}, r"sensor_noise must be .*<= 1"),
        ("WireDiggerTrack-v0", {"initial_error": [np.nan] * 4}, r"initial_error must be .*finite"),
        ("Planar2Track-v0", {"physics_dt": 1e-12}, r"at most 10000 are allowed"),
        ("Planar2Reach-v0", {"physics_dt": 1e-12}, r"at most 10000 are allowed"),
        ("WireDiggerTrack-v0", {"physics_dt": 1e-12}, r"at most 10000 are allowed"),
        ("Planar2Track-v0", {"payload_kg": -0.1}, r"payload_kg must be a finite number >= 0 \[kg\], got -0\.1"),
        ("WireDiggerTrack-v0", {"payload_kg": float("inf")}, r"payload_kg must be a finite number >= 0"),
        ("Planar2Reach-v0", {"max_increment": 0.0}, r"max_increment must be a finite number > 0 \[rad\]"),
        ("Planar2Track-v0", {"trajectory": "zigzag"}, r"unknown trajectory 'zigzag'.*allowed"),
        ("Planar2Track-v0", {"plant_perturbation": 1.0}, r"plant_perturbation must be .*< 1"),
    ],
)
def test_bad_kwargs_are_refused_quickly(env_id: str, kwargs: dict[str, Any], match: str) -> None:
    with pytest.raises(ValueError, match=match):  # at construction: no step is ever taken (no hang)
        gym.make(env_id, **kwargs)


@pytest.mark.parametrize(
    ("env_id", "options", "match"),
    [
        ("WireDiggerTrack-v0", {"initial_error": [float("nan")] * 4}, r"initial_error must be .*finite"),
        ("Planar2Track-v0", {"initial_error": [1e300, 0.0]}, r"initial_error must be"),
        ("Planar2Reach-v0", {"initial_error": 0.1}, r"option\(s\) \['initial_error'\]; allowed: \['target'\]"),
        ("WireDiggerTrack-v0", {"target": 1}, r"unknown reset option\(s\) \['target'\]; allowed: \['initial_error'\]"),
        ("Planar2Track-v0", {"speed": 1}, r"unknown reset option\(s\) \['speed'\]"),
    ],
)
def test_bad_reset_options_are_refused(env_id: str, options: dict[str, Any], match: str) -> None:
    env = gym.make(env_id)
    with pytest.raises(ValueError, match=match):
        env.reset(seed=0, options=options)
    env.close()


@pytest.mark.parametrize(
    ("env_id", "kwargs"),
    [
        ("Planar2Reach-v0", {"control_dt": np.float64(0.02), "max_increment": np.float32(0.1)}),
        ("WireDiggerTrack-v0", {"control_dt": np.float64(1e-3), "sensor_noise": np.float32(0.0), "duration": 0.1}),
        ("Planar2Track-v0", {"payload_kg": np.float32(0.2), "reference_lookahead": np.int64(2)}),
    ],
)
def test_numpy_scalars_are_numbers(env_id: str, kwargs: dict[str, Any]) -> None:
    env = gym.make(env_id, **kwargs)
    env.reset(seed=0)
    env.close()


@pytest.mark.parametrize("env_id", FAMILIES)
def test_step_before_reset_and_reset_after_close_raise_clearly(env_id: str) -> None:
    raw = gym.make(env_id).unwrapped
    with pytest.raises(RuntimeError, match=r"call reset\(\) before step\(\)"):
        raw.step(np.zeros(raw.action_space.shape, np.float32))
    raw.reset(seed=0)
    raw.close()
    with pytest.raises(RuntimeError, match=r"reset\(\) after close\(\)"):
        raw.reset(seed=0)
    with pytest.raises(RuntimeError, match="close"):
        raw.step(np.zeros(raw.action_space.shape, np.float32))
    raw.close()


@pytest.mark.parametrize("env_id", ["Planar2Track-v0", "ScaraTrack-v0", "DirectDrive2Track-v0"])
def test_an_overflowing_state_ends_the_episode_with_a_failure(env_id: str) -> None:
    env = gym.make(env_id, torque_disturbance=1e30)
    obs, _ = env.reset(seed=0)
    for _ in range(50):
        obs, reward, term, _trunc, info = env.step(np.zeros(env.action_space.shape, np.float32))
        assert np.isfinite(obs).all() and np.isfinite(reward)
        if term:
            assert "failure" in info
            break
    else:
        pytest.fail("a 1e30 N·m disturbance did not end the episode")
    env.close()


@pytest.mark.parametrize("env_id", fuzzy_envs.ENV_IDS)
@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_non_finite_and_misshapen_actions_are_refused(env_id: str, bad: float) -> None:
    env = gym.make(env_id)
    env.reset(seed=0)
    n = env.action_space.shape[0]
    with pytest.raises(ValueError, match="finite"):
        env.step(np.full(n, bad, np.float32))
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(n + 1, np.float32))
    env.close()

"""Every registered env: API checks, determinism, bad input, lifetime of PyBullet clients."""

from __future__ import annotations

import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import pybullet as p
import pytest
from gymnasium.utils.env_checker import check_env

import fuzzy_envs
from fuzzy_envs import ENV_IDS

TRACKING = ["Planar2Track-v0", "DirectDrive2Track-v0", "ScaraTrack-v0"]
NON_DEFAULT = {
    "Planar2Track-v0": {"trajectory": "sinusoid", "payload_kg": 0.205, "reference_lookahead": 3,
                        "sensor_noise": 1e-3, "torque_disturbance": 0.01, "control_dt": 2e-3},
    "DirectDrive2Track-v0": {"trajectory": "random", "payload_kg": 2.0, "realism": "ideal",
                             "plant_perturbation": 0.2, "reference_lookahead": 2},
    "ScaraTrack-v0": {"trajectory": "ramp", "payload_kg": 4.0, "physics_dt": 1e-3,
                      "velocity_estimate": "difference", "encoder_resolution": 1e-5},
}


def _kwargs(env_id: str, variant: str) -> dict:
    return NON_DEFAULT.get(env_id, {}) if variant == "custom" else {}


@pytest.mark.parametrize("variant", ["default", "custom"])
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_gymnasium_check_env(env_id: str, variant: str) -> None:
    env = gym.make(env_id, **_kwargs(env_id, variant))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # physical-unit action boxes are intentionally not [-1, 1]
        check_env(env.unwrapped, skip_render_check=True)
    env.close()


@pytest.mark.parametrize("variant", ["default", "custom"])
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_sb3_check_env(env_id: str, variant: str) -> None:
    sb3_checker = pytest.importorskip("stable_baselines3.common.env_checker")
    env = gym.make(env_id, **_kwargs(env_id, variant))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sb3_checker.check_env(env, warn=False)
    env.close()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_layout_and_contract(env_id: str) -> None:
    env = gym.make(env_id, reference_lookahead=2) if env_id in TRACKING else gym.make(env_id)
    base = env.unwrapped
    obs, _ = env.reset(seed=0)
    layout = base.obs_layout
    if env_id in TRACKING:
        required = ("q", "qd", "q_ref", "qd_ref", "qdd_ref")
    elif "Reach" in env_id or "PathTrack" in env_id:
        required = ("q", "qd", "ee_pos", "ee_ref")
    else:
        required = ("q", "qd")
    for key in required:
        assert key in layout
    stop = max(s.stop for s in layout.values())
    assert stop == obs.shape[0] == base.observation_space.shape[0]
    assert base.control_dt > 0
    model = base.nominal_model()
    q = obs[layout["q"]].astype(float)
    assert model.mass_matrix(q).shape == (base.n_dof, base.n_dof)
    env.close()


def test_truncation_comes_from_time_limit() -> None:
    env = gym.make("ScaraTrack-v0", duration=0.05)
    env.reset(seed=0)
    steps, trunc = 0, False
    while not trunc:
        _, _, term, trunc, _ = env.step(np.zeros(2, np.float32))
        steps += 1
        assert not term
    assert steps == 50
    env.close()


ROLLOUT = """
import hashlib, numpy as np, gymnasium as gym, fuzzy_envs
env = gym.make({env_id!r}, **{kwargs!r})
obs, _ = env.reset(seed=123)
h = hashlib.sha256(obs.tobytes())
rng = np.random.default_rng(7)
for _ in range(1000):
    a = rng.uniform(env.action_space.low, env.action_space.high).astype(np.float32)
    obs, r, term, trunc, info = env.step(a)
    h.update(obs.tobytes()); h.update(np.float64(r).tobytes())
    if term or trunc:
        obs, _ = env.reset()
print(h.hexdigest())
"""


@pytest.mark.parametrize("env_id", TRACKING)
def test_same_seed_same_episode_in_fresh_processes(env_id: str) -> None:
    kwargs = {"trajectory": "random", "sensor_noise": 1e-3, "torque_disturbance": 0.1, "plant_perturbation": 0.1}
    code = ROLLOUT.format(env_id=env_id, kwargs=kwargs)
    runs = [subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True) for _ in range(2)]
    digests = [r.stdout.strip().splitlines()[-1] for r in runs]
    assert digests[0] == digests[1] and len(digests[0]) == 64


def test_different_seeds_differ_for_random_variants() -> None:
    env = gym.make("Planar2Track-v0", trajectory="random")
    env.reset(seed=1)
    env.step(np.zeros(2))
    b = env.unwrapped.reference(1.0)[0]
    env.reset(seed=2)
    c = env.unwrapped.reference(1.0)[0]
    assert not np.allclose(b, c)
    env.close()


@pytest.mark.parametrize("bad", [[np.nan, 0.0], [0.0, np.inf]])
def test_non_finite_action_raises(bad: list[float]) -> None:
    env = gym.make("Planar2Track-v0")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array(bad, np.float32))
    env.close()


def test_wrong_action_shape_raises() -> None:
    env = gym.make("Planar2Track-v0")
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"shape \(2,\)"):
        env.step(np.zeros(3, np.float32))
    env.close()


def test_out_of_range_action_is_clipped_and_reported() -> None:
    env = gym.make("Planar2Track-v0")
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.array([25.0, -3.0], np.float32))
    np.testing.assert_allclose(info["applied_input"], [10.0, -3.0])
    assert info["saturated"].tolist() == [True, False]
    env.close()


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"trajectory": "zigzag"}, "unknown trajectory 'zigzag'.*allowed"),
        ({"payload_kg": -1.0}, r"payload_kg must be a finite number >= 0 \[kg\], got -1.0"),
        ({"payload_kg": float("nan")}, "payload_kg must be a finite"),
        ({"control_dt": 0.0013}, "whole multiple of physics_dt"),
        ({"realism": "hyper"}, "realism must be one of"),
        ({"initial_error": [1.0, 2.0, 3.0]}, "initial_error"),
    ],
)
def test_bad_kwargs_raise_clear_errors(kwargs: dict, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        gym.make("Planar2Track-v0", **kwargs)


def test_unknown_kwarg_names_the_allowed_ones() -> None:
    with pytest.raises(TypeError, match=r"unknown keyword argument\(s\) \['payload'\]; allowed: .*payload_kg"):
        gym.make("Planar2Track-v0", payload=0.2)


def test_physics_failure_terminates_with_info() -> None:
    # an absurd torque disturbance spins the light arm past 10x its velocity limit
    env = gym.make("Planar2Track-v0", torque_disturbance=1e4)
    env.reset(seed=0)
    for _ in range(200):
        obs, _, term, _, info = env.step(np.array([10.0, -10.0], np.float32))
        if term:
            break
    assert term and "failure" in info and np.isfinite(obs).all()
    env.close()


def test_render_rgb_array_headless() -> None:
    env = gym.make("DirectDrive2Track-v0", render_mode="rgb_array")
    env.reset(seed=0)
    img = env.render()
    assert img.shape == (360, 480, 3) and img.dtype == np.uint8 and img.min() < 200
    env.close()


def test_close_twice_and_no_leaked_clients() -> None:
    clients = []
    for i in range(500):
        env = gym.make(ENV_IDS[i % len(ENV_IDS)])
        clients.append(env.unwrapped.sim.client)
        env.close()
        env.close()
    assert not any(p.isConnected(c) for c in clients)
    # freed slots are reused: a new client gets a small id again
    cid = p.connect(p.DIRECT)
    try:
        assert cid < 4
    finally:
        p.disconnect(cid)


def test_env_ids_are_registered() -> None:
    assert set(TRACKING) <= set(fuzzy_envs.ENV_IDS)
    for env_id in fuzzy_envs.ENV_IDS:
        assert env_id in gym.registry


def test_bad_reset_options_and_step_before_reset() -> None:
    env = gym.make("ScaraTrack-v0")
    with pytest.raises(ValueError, match="unknown reset option"):
        env.reset(seed=0, options={"initial_eror": [0.1, 0.1]})
    with pytest.raises(ValueError, match="initial_error"):
        env.reset(seed=0, options={"initial_error": [np.nan, 0.0]})
    env.close()
    raw = gym.make("ScaraTrack-v0").unwrapped
    with pytest.raises(RuntimeError, match="reset"):
        raw.step(np.zeros(2))
    raw.close()


def test_unstable_physics_step_and_robot_swap_are_refused() -> None:
    with pytest.raises(ValueError, match=r"physics_dt=0\.001 s is too large for planar2"):
        gym.make("Planar2Track-v0", physics_dt=1e-3, control_dt=1e-3)
    with pytest.raises(TypeError, match=r"Planar2Track-v0 fixes robot='planar2'"):
        gym.make("Planar2Track-v0", robot="scara")


def test_numpy_scalars_are_accepted_and_huge_actions_clipped() -> None:
    env = gym.make("Planar2Track-v0", payload_kg=np.float32(0.2), reference_lookahead=np.int64(2))
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.array([1e308, -1e308]))
    np.testing.assert_allclose(info["applied_input"], [10.0, -10.0])
    env.close()


def test_perturbed_resets_leave_no_urdf_files() -> None:
    from fuzzy_envs.robots.urdf import urdf_cache_dir

    before = set(urdf_cache_dir().iterdir())
    env = gym.make("ScaraTrack-v0", plant_perturbation=0.2)
    for seed in range(5):
        env.reset(seed=seed)
    env.close()
    assert set(urdf_cache_dir().iterdir()) <= before

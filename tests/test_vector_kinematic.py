"""The batched seed-000 envs (Reach, PathTrack) against the PyBullet env, row by row.

Joint angles must agree to 1e-9 rad; the tool position to 3e-7 m (PyBullet reports link frames in single
precision, see fuzzy_envs.vector.kinematic); observations to float32 rounding of those values.
"""

from __future__ import annotations

import hashlib
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest

import fuzzy_envs  # noqa: F401
from fuzzy_envs.robots.dynamics import RigidBodyModel
from fuzzy_envs.vector import KinematicVectorEnv
from fuzzy_envs.vector.chain import SerialChainBatch, TwoLinkChain, batched_chain
from fuzzy_envs.vector.servo_jit import CompiledServo

KINEMATIC = ["Planar2Reach-v0", "Planar4Reach-v0", "Arm7Reach-v0",
             "Planar2PathTrack-v0", "Planar4PathTrack-v0", "Arm7PathTrack-v0"]  # fmt: skip
TOL_Q, TOL_X = 1e-9, 3e-7


def _flat(obs: object) -> np.ndarray:
    if isinstance(obs, dict):
        return np.concatenate([obs[k] for k in ("observation", "achieved_goal", "desired_goal")], axis=-1)
    return np.asarray(obs)


def side_by_side(env_id: str, steps: int | None = None, n: int = 2, seed: int = 3, scale: float = 0.05, **kw) -> dict:
    vec = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", **kw)
    assert isinstance(vec, KinematicVectorEnv)
    singles = [gym.make(env_id, **kw) for _ in range(n)]
    obs_v, info_v = vec.reset(seed=seed)
    first = [e.reset(seed=seed + i) for i, e in enumerate(singles)]
    worst = {"q": 0.0, "x": 0.0, "reward": 0.0, "obs": 0.0, "near_limit": 0}
    for i, (obs, info) in enumerate(first):
        worst["obs"] = max(worst["obs"], float(np.abs(_flat(obs) - _flat(obs_v)[i]).max()))
        assert np.allclose(info["ee_ref"], info_v["ee_ref"][i], atol=TOL_X)
    rng = np.random.default_rng(seed)
    hi = vec.single_action_space.high.astype(float)
    upper = np.array([j.upper for j in vec.base_spec.joints])
    for _ in range(steps or vec.max_episode_steps):
        act = scale * rng.uniform(-1.0, 1.0, (n, len(hi))) * hi / hi.max() * 4.0
        obs_v, rew_v, term_v, trunc_v, info_v = vec.step(act)
        for i, env in enumerate(singles):
            obs, rew, term, trunc, info = env.step(act[i])
            assert (term, trunc) == (term_v[i], trunc_v[i])
            worst["q"] = max(worst["q"], float(np.abs(info["q"] - info_v["q"][i]).max()))
            worst["x"] = max(worst["x"], float(np.abs(info["ee_pos"] - info_v["ee_pos"][i]).max()))
            worst["reward"] = max(worst["reward"], abs(rew - rew_v[i]))
            scale_obs = np.maximum(1.0, np.abs(_flat(obs)))
            worst["obs"] = max(worst["obs"], float((np.abs(_flat(obs) - _flat(obs_v)[i]) / scale_obs).max()))
            assert np.array_equal(info["saturated"], info_v["saturated"][i])
            assert info["is_success"] == info_v["is_success"][i] or abs(info["cartesian_error"] - 1e-3) < 1e-6
            worst["near_limit"] += int(np.any(np.abs(info["q"]) >= upper - 1e-3))
        if trunc_v.any() or term_v.any():
            break
    return worst


@pytest.mark.parametrize("env_id", KINEMATIC)
def test_equals_pybullet_env(env_id: str) -> None:
    worst = side_by_side(env_id, steps=60)
    assert worst["q"] <= TOL_Q and worst["x"] <= TOL_X and worst["reward"] <= 2 * TOL_X, worst
    assert worst["obs"] <= 1e-6, worst


@pytest.mark.parametrize(
    ("env_id", "kw"),
    [
        ("Planar2Reach-v0", {"target": "random"}),
        ("Arm7Reach-v0", {"target": "random", "goal_conditioned": True}),
        ("Planar4PathTrack-v0", {"path": "random_line", "path_duration": 0.5}),
        ("Arm7PathTrack-v0", {"path": "random_line", "servo": "kinematic", "path_duration": 0.5}),
        ("Planar2PathTrack-v0", {"path_speed": 2.0, "control_dt": 0.01}),
    ],
    ids=["random_target", "goal_random_target", "random_line", "kinematic_servo", "speed_dt"],
)
def test_random_tasks_and_options(env_id: str, kw: dict) -> None:
    worst = side_by_side(env_id, steps=40, **kw)
    assert worst["q"] <= TOL_Q and worst["x"] <= TOL_X and worst["reward"] <= 2 * TOL_X, worst


def test_joint_limits_as_pybullet() -> None:
    """Large increments drive Arm7's joints onto their limits (single limit rows at a time)."""
    worst = side_by_side("Arm7PathTrack-v0", steps=150, n=1, scale=0.3)
    assert worst["near_limit"] > 10 and worst["q"] <= TOL_Q, worst


def test_episodes_autoreset_and_goal_reward() -> None:
    kw = {"target": "random", "goal_conditioned": True, "duration": 0.06}
    vec = gym.make_vec("Planar2Reach-v0", num_envs=2, vectorization_mode="vector_entry_point", **kw)
    single = gym.make("Planar2Reach-v0", **kw)
    obs_v, _ = vec.reset(seed=8)
    episodes = []
    for e in range(2):
        obs, _ = single.reset(seed=8 if e == 0 else None)
        episodes.append(obs["desired_goal"])
        for _ in range(3):
            obs, _rew, _, _trunc, _info = single.step(np.zeros(2))
    assert np.allclose(obs_v["desired_goal"][0], episodes[0], atol=TOL_X)
    for _ in range(3):
        obs_v, rew_v, _, trunc_v, _ = vec.step(np.zeros((2, 2)))
    assert trunc_v.all()
    relabelled = vec.compute_reward(obs_v["achieved_goal"], obs_v["desired_goal"], [{"action_cost": 0.0}] * 2)
    assert np.allclose(relabelled, rew_v, atol=1e-6)
    obs_v, rew_v, _, _, _info_v = vec.step(np.zeros((2, 2)))  # NEXT_STEP autoreset: env 0's second episode
    assert rew_v.tolist() == [0.0, 0.0] and np.allclose(obs_v["desired_goal"][0], episodes[1], atol=TOL_X)


def test_reset_target_option_and_bad_input() -> None:
    vec = gym.make_vec("Planar2Reach-v0", num_envs=3, vectorization_mode="vector_entry_point")
    obs, info = vec.reset(seed=0, options={"target": [1.0, 0.5]})
    assert np.allclose(info["ee_ref"], [1.0, 0.5]) and np.allclose(obs[:, vec.obs_layout["ee_ref"]], [1.0, 0.5])
    obs, info = vec.reset(seed=0)
    assert np.allclose(info["ee_ref"], [0.0, 1.5])  # the option held for one episode
    with pytest.raises(ValueError, match="outside the workspace"):
        vec.reset(options={"target": [5.0, 0.0]})
    with pytest.raises(ValueError, match="shape"):
        vec.step(np.zeros((3, 4)))
    with pytest.raises(ValueError, match="finite"):
        vec.step(np.full((3, 2), np.nan))
    path = gym.make_vec("Planar2PathTrack-v0", num_envs=2, vectorization_mode="vector_entry_point")
    path.reset(seed=0)
    with pytest.raises(ValueError, match="applies to task"):
        path.reset(options={"target": [1.0, 0.5]})


@pytest.mark.parametrize("env_id", ["Planar2Reach-v0", "Planar4Reach-v0", "Arm7Reach-v0"])
def test_batched_chain_equals_rnea_and_pybullet(env_id: str) -> None:
    env = gym.make(env_id)
    u = env.unwrapped
    env.reset(seed=0)
    spec, n = u.base_spec, u.n_dof
    chain, general = batched_chain(spec), SerialChainBatch(spec)
    assert isinstance(chain, TwoLinkChain) == (n == 2)
    rng = np.random.default_rng(1)
    q, qd = rng.uniform(-2.0, 2.0, (6, n)), rng.uniform(-3.0, 3.0, (6, n))
    rnea = RigidBodyModel(spec, include_friction=False)
    models: list = [chain, general]
    if n > 2:  # the compiled per-arm formulas (the 4R / 7-DOF servo)
        models.append(CompiledServo(general, 1.0, 1.0, np.ones(n), -np.ones(n), np.ones(n)))
    for model in models:
        mass, bias = model.dynamics(q, qd)
        assert np.allclose(mass, rnea.mass_matrix(q), rtol=1e-12, atol=1e-12)
        assert np.allclose(bias, rnea.rnea(q, qd, np.zeros_like(q)), rtol=1e-12, atol=1e-12)
    for model in models[1:]:  # the general model and the compiled one against PyBullet itself
        mass, bias = model.dynamics(q, qd)
        for k in range(len(q)):
            assert np.allclose(mass[k], u.sim.mass_matrix(q[k]), rtol=1e-12, atol=1e-12)
            assert np.allclose(bias[k], u.sim.inverse_dynamics(q[k], qd[k], np.zeros(n)), rtol=1e-12, atol=1e-12)


def _servo_rollout(env_id: str, compiled: bool, steps: int, n: int = 4, **kw: object) -> tuple[np.ndarray, ...]:
    """Joint angles, peak servo torques and rewards of ``steps`` random full-increment steps of ``n`` arms (the
    episodes end and autoreset on the way)."""
    vec = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", compiled_servo=compiled, **kw)
    assert (vec._servo is not None) == compiled
    vec.reset(seed=5)
    rng = np.random.default_rng(5)
    hi = vec.single_action_space.high
    qs, peaks, rewards, resets = [], [], [], 0
    for _ in range(steps):
        _, reward, terminated, truncated, info = vec.step(rng.uniform(-1.0, 1.0, (n, len(hi))) * hi)
        qs.append(info["q"])
        peaks.append(info["servo_torque"])
        rewards.append(reward)
        resets += int((terminated | truncated).sum())
    assert resets >= n  # every arm's episode ended and the next one ran
    return np.array(qs), np.array(peaks), np.array(rewards)


@pytest.mark.parametrize("env_id", ["Planar4PathTrack-v0", "Arm7PathTrack-v0"])
def test_compiled_servo_equals_numpy_servo(env_id: str, monkeypatch: pytest.MonkeyPatch) -> None:
    """The numba servo against the numpy one on full increments: joints on their limits (PyBullet's limit rows),
    torques at their limits, autoresets."""
    import fuzzy_envs.vector.kinematic as kinematic

    calls = []

    def counted(*args: object, **kwargs: object) -> np.ndarray:
        calls.append(1)
        return kinematic_limit(*args, **kwargs)

    kinematic_limit = kinematic.joint_limit_impulses
    kw = {"path_duration": 1.5} if env_id.startswith("Arm7") else {}  # 125 / 200 steps (the 4R arm's limits: ±π)
    steps = gym.make(env_id, **kw).unwrapped.max_episode_steps + 30
    q_c, peak_c, rew_c = _servo_rollout(env_id, True, steps, **kw)
    monkeypatch.setattr(kinematic, "joint_limit_impulses", counted)
    q_n, peak_n, rew_n = _servo_rollout(env_id, False, steps, **kw)
    tau_max = np.asarray(gym.make(env_id).unwrapped.base_spec.input_limits, float)
    assert len(calls) >= 5  # physics steps of the numpy servo with a limit row
    assert (peak_n >= tau_max * (1.0 - 1e-9)).any()  # the torque room was exceeded and the acceleration scaled
    assert np.abs(q_c - q_n).max() <= TOL_Q
    assert np.allclose(peak_c, peak_n, rtol=1e-9, atol=1e-9) and np.abs(rew_c - rew_n).max() <= 1e-9


_FRESH_CODE = """
import hashlib, numpy as np, gymnasium as gym, fuzzy_envs
v = gym.make_vec('Arm7PathTrack-v0', num_envs=3, vectorization_mode='vector_entry_point')
v.reset(seed=2); rng = np.random.default_rng(2); h = hashlib.sha256()
for _ in range(40):
    o, r, te, tr, info = v.step(rng.uniform(-1, 1, (3, 7)) * v.single_action_space.high)
    for x in (info['q'], info['servo_torque'], r):
        h.update(np.ascontiguousarray(x, dtype=float).tobytes())
print(h.hexdigest())
"""


def test_compiled_servo_same_floats_in_fresh_processes(tmp_path: object) -> None:
    """The servo compiled in a fresh process, loaded from that process's numba cache in another, and as this
    process has it: the same float64 joint angles, torques and rewards, byte for byte."""
    import os

    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}  # empty: the first child compiles, the second loads
    digests = []
    for _ in range(2):
        out = subprocess.run([sys.executable, "-c", _FRESH_CODE], capture_output=True, text=True, check=True, env=env)
        digests.append(out.stdout.strip().splitlines()[-1])
    assert any(os.scandir(str(tmp_path)))  # the first child wrote its cache there
    local: dict = {}
    exec(_FRESH_CODE.replace("print(h.hexdigest())", "digest = h.hexdigest()"), local)
    assert digests[0] == digests[1] == local["digest"] and len(digests[0]) == len(hashlib.sha256().hexdigest())


def test_compiled_servo_rejects_arrays_it_cannot_write() -> None:
    vec = gym.make_vec("Planar4PathTrack-v0", num_envs=2, vectorization_mode="vector_entry_point")
    servo, q, qd = vec._servo, np.zeros((2, 4)), np.zeros((2, 4))
    with pytest.raises(ValueError, match="q must be a C-contiguous float64 array, got float32"):
        servo.drive(q.astype(np.float32), qd, q, 0.02, 0.001, 20)
    with pytest.raises(ValueError, match="qd must be a C-contiguous"):
        servo.drive(q, np.asfortranarray(np.zeros((2, 4)))[:, ::2], q, 0.02, 0.001, 20)
    with pytest.raises(ValueError, match=r"must be \(N, 4\); got \(2, 3\)"):
        servo.drive(np.zeros((2, 3)), np.zeros((2, 3)), np.zeros((2, 3)), 0.02, 0.001, 20)
    peak = servo.drive(q, qd, np.full((2, 4), 0.01), 0.02, 0.001, 20)
    assert peak.shape == (2, 4) and np.all(q != 0.0)  # moved in place

"""The batched tracking envs (fuzzy_envs.vector) against the PyBullet env, row by row.

Env i of ``gym.make_vec(id, num_envs=N, vectorization_mode="vector_entry_point", **kw)`` reset with seed s must be
``gym.make(id, **kw)`` reset with seed s + i: same observations, rewards, flags and joint angles (≤ 1e-9 rad)
under the same actions, with every random draw (reference, perturbation, initial error, noise) in the single
env's order — also across autoresets.
"""

from __future__ import annotations

import re
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import fuzzy_envs  # noqa: F401 - registers the ids
from fuzzy_envs.registration import VECTOR_ENTRY_POINTS
from fuzzy_envs.robots import ROBOTS
from fuzzy_envs.robots.dynamics import two_link_parameters
from fuzzy_envs.vector import VECTOR_IDS, TrackingVectorEnv
from fuzzy_envs.vector.dynamics import TwoLinkBatch
from fuzzy_envs.vector.streams import NormalStreams

TRACKING = ["Planar2Track-v0", "DirectDrive2Track-v0", "ScaraTrack-v0"]
#: PD gains (K_p, K_d) per id that make the arm track, so the comparison runs over realistic states
GAINS = {
    "Planar2Track-v0": ((40.0, 30.0), (0.5, 0.3)),
    "DirectDrive2Track-v0": ((400.0, 60.0), (40.0, 4.0)),
    "ScaraTrack-v0": ((800.0, 400.0), (60.0, 30.0)),
}
CONDITIONS = {
    "nominal": {},
    "payload": {"payload_kg": {"Planar2Track-v0": 0.205, "DirectDrive2Track-v0": 0.5, "ScaraTrack-v0": 4.0}},
    "perturbed": {"plant_perturbation": 0.2, "random_initial_error": 0.05},
    "random_reference": {"trajectory": "random", "reference_lookahead": 2},
}
TOL_Q = 1e-9  # rad


def _kwargs(env_id: str, condition: str) -> dict:
    return {k: (v[env_id] if isinstance(v, dict) else v) for k, v in CONDITIONS[condition].items()}


def _vec(env_id: str, n: int, **kw) -> TrackingVectorEnv:
    env = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", **kw)
    assert isinstance(env, TrackingVectorEnv)
    return env


def _policy(env: TrackingVectorEnv, obs: np.ndarray, rng: np.random.Generator, explore: float = 0.2) -> np.ndarray:
    """PD on the published layout plus uniform exploration (physical units)."""
    lay, (kp, kd) = env.obs_layout, GAINS[env.env_id]
    u = np.asarray(kp) * (obs[:, lay["q_ref"]] - obs[:, lay["q"]]) + np.asarray(kd) * (
        obs[:, lay["qd_ref"]] - obs[:, lay["qd"]]
    )
    hi = env.single_action_space.high.astype(float)
    return u + explore * hi * rng.uniform(-1.0, 1.0, u.shape)


def run_side_by_side(env_id: str, seconds: float, n: int = 2, seed: int = 7, **kw) -> dict[str, float]:
    """Drive N vector rows and N PyBullet envs with the same actions; return the largest differences."""
    vec = _vec(env_id, n, **kw)
    singles = [gym.make(env_id, **kw) for _ in range(n)]
    obs_v, info_v = vec.reset(seed=seed)
    resets = [e.reset(seed=seed + i) for i, e in enumerate(singles)]
    worst = {"q": 0.0, "obs": float(np.abs(obs_v - np.array([r[0] for r in resets])).max()), "reward": 0.0}
    for i, (_, info) in enumerate(resets):
        assert np.array_equal(info["error"], info_v["error"][i])
        assert np.array_equal(info["link_scale"], info_v["link_scale"][i])
    rng = np.random.default_rng(seed)
    steps = round(seconds / vec.control_dt)
    for _ in range(steps):
        act = _policy(vec, obs_v, rng)
        obs_v, rew_v, term_v, trunc_v, info_v = vec.step(act)
        for i, env in enumerate(singles):
            obs, rew, term, trunc, info = env.step(act[i])
            assert (term, trunc) == (term_v[i], trunc_v[i])
            worst["q"] = max(worst["q"], float(np.abs(info["q"] - info_v["q"][i]).max()))
            worst["obs"] = max(worst["obs"], float(np.abs(obs - obs_v[i]).max()))
            worst["reward"] = max(worst["reward"], abs(rew - rew_v[i]) / max(1.0, abs(rew)))
            for key in ("applied_input", "saturated", "joint_torque", "q_ref"):
                assert np.allclose(info[key], info_v[key][i], rtol=1e-9, atol=1e-9), key
            for key in ("tracking", "effort"):
                assert np.isclose(info["reward_terms"][key], info_v["reward_terms"][key][i], rtol=1e-9, atol=1e-12)
        if trunc_v.any() or term_v.any():
            break
    vec.close()
    for env in singles:
        env.close()
    return worst


@pytest.mark.parametrize("condition", list(CONDITIONS))
@pytest.mark.parametrize("env_id", TRACKING)
def test_equals_pybullet_env_for_2s(env_id: str, condition: str) -> None:
    worst = run_side_by_side(env_id, 2.0, **_kwargs(env_id, condition))
    assert worst["q"] <= TOL_Q, worst
    assert worst["obs"] <= 1e-6, worst  # float32 observations: equal up to the last float32 digit
    assert worst["reward"] <= 1e-9, worst


@pytest.mark.parametrize(
    "kw",
    [
        {"sensor_noise": 1e-3, "torque_disturbance": 0.05, "control_dt": 2e-3},
        {"realism": "paper", "encoder_resolution": 1e-4, "sensor_noise": 1e-4},
        {"velocity_estimate": "difference", "encoder_resolution": 1e-5, "random_initial_error": 0.1},
    ],
    ids=["noise", "paper_noisy", "quantised"],
)
def test_noise_and_sensing_draw_like_the_single_env(kw: dict) -> None:
    for env_id in ("Planar2Track-v0", "ScaraTrack-v0"):
        worst = run_side_by_side(env_id, 0.3, n=2, **kw)
        assert worst["q"] <= TOL_Q and worst["obs"] <= 1e-6, (env_id, worst)


def test_the_wide_random_family_draws_like_the_single_env() -> None:
    worst = run_side_by_side("DirectDrive2Track-v0", 2.0, n=2, trajectory="random_wide", payload_kg=0.5)
    assert worst["q"] <= TOL_Q and worst["obs"] <= 1e-6 and worst["reward"] <= 1e-9, worst


def test_the_step_family_draws_like_the_single_env() -> None:
    """SCARA's ``random_steps`` (targets held after jumps, the arm started where it rests): the batched rows
    follow the PyBullet env, look-ahead included, under randomised plants and initial errors."""
    worst = run_side_by_side("ScaraTrack-v0", 2.0, n=3, trajectory="random_steps", reference_lookahead=3,
                             plant_perturbation=0.2, random_initial_error=0.05)
    assert worst["q"] <= TOL_Q and worst["obs"] <= 1e-6 and worst["reward"] <= 1e-9, worst


def test_step_family_columns_are_the_single_references_floats() -> None:
    """StepsAndSinesBatch gives env i's (q_d, q̇_d, q̈_d) and look-ahead bit for bit as its reference on the
    control grid (every env at its own step, and one step shared by all)."""
    from fuzzy_envs.tasks.joint_tracking import TRACKING_SETTINGS
    from fuzzy_envs.vector.references import StepsAndSinesBatch

    f = TRACKING_SETTINGS["scara"].trajectories["random_steps"].factory
    dt, ahead, n_envs = 0.01, 2, 5
    batch = StepsAndSinesBatch(n_envs, 2, 3, f.n_steps, dt, ahead)
    refs = [f(np.random.default_rng(s)) for s in range(n_envs)]
    for i, ref in enumerate(refs):
        batch.set(i, ref)
    grid = np.arange(260) * dt
    tables = [np.concatenate(ref(grid), axis=1) for ref in refs]
    k = np.array([0, 17, 64, 150, 199])
    col, look = batch.columns(k)
    for i in range(n_envs):
        assert np.array_equal(col[:, i], tables[i][k[i]])
        assert np.array_equal(look[:, i], tables[i][k[i] + 1 : k[i] + 1 + ahead, :2].ravel())
    col, _ = batch.columns(64)
    assert np.array_equal(col, np.stack([t[64] for t in tables], axis=1))
    np.testing.assert_array_equal(batch.start(np.arange(n_envs)), np.stack([r.start_position for r in refs], axis=1))
    with pytest.raises(TypeError, match="StepsAndSinesBatch needs StepsAndSines"):
        batch.set(0, refs[0].sines)  # type: ignore[arg-type]


def test_direct_drive_paper_plant_default() -> None:
    """The default DirectDrive2Track is the 'paper' plant: quantised encoders, differenced velocity, Stribeck."""
    worst = run_side_by_side("DirectDrive2Track-v0", 1.0, n=2, torque_disturbance=0.5)
    assert worst["q"] <= TOL_Q and worst["obs"] <= 1e-6, worst


@pytest.mark.slow
@pytest.mark.parametrize("env_id", TRACKING)
def test_equals_pybullet_env_for_10s(env_id: str) -> None:
    worst = run_side_by_side(env_id, 10.0, trajectory="random", plant_perturbation=0.2, duration=10.0)
    assert worst["q"] <= TOL_Q, worst


@pytest.mark.parametrize("env_id", TRACKING)
def test_joint_limits_as_pybullet(env_id: str) -> None:
    """Bang-bang torques drive both joints into the URDF limits and keep them there (PyBullet's limit rows)."""
    vec = _vec(env_id, 1, realism="ideal") if env_id.startswith("Direct") else _vec(env_id, 1)
    single = gym.make(env_id, **({"realism": "ideal"} if env_id.startswith("Direct") else {}))
    start = {"initial_error": [vec.base_spec.joints[0].upper - 0.2, -(vec.base_spec.joints[1].upper - 0.2)]}
    vec.reset(seed=0, options=start)
    single.reset(seed=0, options=start)
    hi = vec.single_action_space.high.astype(float)
    at_limit, worst = 0, 0.0
    for k in range(round(1.0 / vec.control_dt)):
        sign = 1.0 if (k * vec.control_dt) % 0.5 < 0.25 else -1.0
        act = np.array([sign, -sign]) * hi * (0.4 if env_id == "ScaraTrack-v0" else 1.0)  # below 10x v_max
        _, _, term_v, _, info_v = vec.step(act[None])
        _, _, term, _, info = single.step(act)
        assert not term and not term_v[0]
        worst = max(worst, float(np.abs(info["q"] - info_v["q"][0]).max()))
        at_limit += bool(np.any(np.abs(info["q"]) >= vec.base_spec.joints[0].upper - 1e-3))
    assert at_limit > 20  # the test does reach the limits
    assert worst <= TOL_Q


def test_both_joints_on_their_limits() -> None:
    """Two limit rows at once: the row order of PyBullet's Gauss–Seidel solver is reproduced."""
    vec, single = _vec("ScaraTrack-v0", 1), gym.make("ScaraTrack-v0")
    vec.reset(seed=0, options={"initial_error": [2.45, 2.4]})
    single.reset(seed=0, options={"initial_error": [2.45, 2.4]})
    worst = 0.0
    for k in range(300):
        act = np.array([150.0, 60.0]) * (1.0 if k < 150 else 0.3)
        info_v = vec.step(act[None])[4]
        worst = max(worst, float(np.abs(single.step(act)[4]["q"] - info_v["q"][0]).max()))
    assert np.allclose(info_v["q"][0], [2.5, 2.5], atol=1e-6)
    assert worst <= 1e-12


# --- autoreset, seeding, options -------------------------------------------------------------------------------
def _episodes(env_id: str, kw: dict, n_episodes: int, seed: int) -> list[list[np.ndarray]]:
    """Observations of consecutive episodes of the single env (reset(seed) once, then reset())."""
    env = gym.make(env_id, **kw)
    out = []
    for e in range(n_episodes):
        obs, _ = env.reset(seed=seed if e == 0 else None)
        episode = [obs]
        done = False
        while not done:
            obs, _, term, trunc, _ = env.step(np.zeros(2))
            episode.append(obs)
            done = term or trunc
        out.append(episode)
    return out


AUTORESET_KW = {"duration": 0.01, "trajectory": "random", "plant_perturbation": 0.1, "sensor_noise": 1e-3,
                "random_initial_error": 0.05, "torque_disturbance": 0.1}  # fmt: skip


@pytest.mark.parametrize(
    ("env_id", "extra"),
    [("Planar2Track-v0", {}), ("Planar2Track-v0", {"reference_lookahead": 2}),
     ("ScaraTrack-v0", {"trajectory": "random_steps", "reference_lookahead": 2})],
    ids=["sines", "sines_lookahead", "steps_lookahead"],
)
def test_next_step_autoreset_replays_the_single_envs_episodes(env_id: str, extra: dict) -> None:
    # every env resets on the same step: the reference columns are then asked for no env at all
    n, kw = 2, {**AUTORESET_KW, **extra}
    vec = _vec(env_id, n, **kw)
    assert vec.metadata["autoreset_mode"] is AutoresetMode.NEXT_STEP
    expected = [_episodes(env_id, kw, 3, 5 + i) for i in range(n)]
    obs, _ = vec.reset(seed=5)
    length = vec.max_episode_steps
    for e in range(3):
        for k in range(length + 1):
            for i in range(n):
                assert np.array_equal(obs[i], expected[i][e][k]), (e, k, i)
            if k < length:
                obs, reward, term, trunc, _ = vec.step(np.zeros((n, 2)))
        assert trunc.all() and not term.any()
        obs, reward, term, trunc, info = vec.step(np.ones((n, 2)))  # the autoreset step ignores the action
        assert np.all(reward == 0.0) and not trunc.any() and info["_link_scale"].all() and not info["_q"].any()


def test_same_step_autoreset_final_obs() -> None:
    env_id, n = "ScaraTrack-v0", 2
    vec = _vec(env_id, n, autoreset_mode="SameStep", **AUTORESET_KW)
    assert vec.metadata["autoreset_mode"] is AutoresetMode.SAME_STEP
    expected = [_episodes(env_id, AUTORESET_KW, 2, 11 + i) for i in range(n)]
    obs, _ = vec.reset(seed=11)
    for _ in range(vec.max_episode_steps):
        obs, _, _term, trunc, info = vec.step(np.zeros((n, 2)))
    assert trunc.all() and info["_final_obs"].all()
    for i in range(n):
        assert np.array_equal(info["final_obs"][i], expected[i][0][-1])
        assert np.array_equal(obs[i], expected[i][1][0])
    assert info["final_info"]["_q"].all() and not info["_q"].any()


def test_seeds_masks_and_options() -> None:
    vec = _vec("DirectDrive2Track-v0", 3, trajectory="random")
    a, _ = vec.reset(seed=[4, 5, 6])
    b, _ = vec.reset(seed=4)
    assert np.array_equal(a, b)
    c, info = vec.reset(options={"reset_mask": np.array([False, True, False])})  # continues env 1's generator
    assert info["_t"].tolist() == [False, True, False]
    single = gym.make("DirectDrive2Track-v0", trajectory="random")
    single.reset(seed=5)
    assert np.array_equal(c[1], single.reset()[0])
    _d, info = vec.reset(seed=0, options={"initial_error": [0.1, -0.1]})
    assert np.allclose(info["error"], [-0.1, 0.1])
    with pytest.raises(ValueError, match="initial_error"):
        vec.reset(options={"initial_error": [10.0, 0.0]})
    with pytest.raises(ValueError, match="unknown reset option"):
        vec.reset(options={"target": 1})


def test_payload_range_extension() -> None:
    vec = _vec("ScaraTrack-v0", 4, payload_kg=(0.0, 4.0))
    vec.reset(seed=3)
    payloads = vec.payload_kg.copy()
    assert len(set(payloads.tolist())) == 4 and np.all((payloads >= 0) & (payloads <= 4))
    vec.reset(seed=3)
    assert np.array_equal(payloads, vec.payload_kg)  # drawn from the seed
    assert vec.plant_spec(2).payload_kg == payloads[2]
    single = gym.make("ScaraTrack-v0", payload_kg=float(payloads[2]), trajectory="step")
    single.reset(seed=5)
    for _ in range(200):
        act = np.array([[40.0, -20.0]] * 4)
        q_v = vec.step(act)[4]["q"][2]
        q = single.step(act[2])[4]["q"]
    assert np.abs(q - q_v).max() <= TOL_Q
    with pytest.raises(ValueError, match="payload_kg"):
        _vec("ScaraTrack-v0", 2, payload_kg=(2.0, 1.0))


#: the training randomisation of fuzzybench.rl_suite (DirectDrive2Track-v0), written out so the env test stands alone
_RANDOMISED = {"trajectory": "random", "payload_kg": (0.0, 0.5), "plant_perturbation": 0.2, "torque_disturbance": 1.0,
               "sensor_noise": 1e-3, "random_initial_error": 0.02, "control_dt": 0.01}


def _rollout(vec: TrackingVectorEnv, steps: int) -> tuple[np.ndarray, np.ndarray]:
    """Observations (steps + 1, N, obs) and per-step ``nominal`` flags (steps, N) under PD + exploration
    (NEXT_STEP autoreset, so episodes end and restart inside the run)."""
    rng = np.random.default_rng(7)
    obs, _ = vec.reset(seed=11)
    out, flags = [obs], []
    for _ in range(steps):
        obs = vec.step(_policy(vec, obs, rng))[0]
        out.append(obs)
        flags.append(vec.nominal.copy())
    return np.array(out), np.array(flags)


def test_nominal_fraction_mixes_in_nominal_episodes() -> None:
    """``nominal_fraction``: 0 is bit-identical to leaving it out; an env whose episodes are never nominal is
    bit-identical to ``f = 0``; ``f = 1`` gives the nominal plant on the same references, initial errors and
    draws: bit-identical to the same kwargs with the randomisation amounts at 1e-300 (each draw still made,
    its effect below round-off: payload 0, links × 1 ± 1e-300 = 1, disturbance and noise + ~1e-300)."""
    n, steps = 6, 450  # DirectDrive2Track at 10 ms: 200-step episodes, so two autoresets per env
    base = _rollout(_vec("DirectDrive2Track-v0", n, **_RANDOMISED), steps)[0]
    assert np.array_equal(base, _rollout(_vec("DirectDrive2Track-v0", n, nominal_fraction=0.0, **_RANDOMISED),
                                         steps)[0])
    half_vec = _vec("DirectDrive2Track-v0", n, nominal_fraction=0.5, **_RANDOMISED)
    half, flags = _rollout(half_vec, steps)
    assert 0 < flags.mean() < 1  # a mixture
    for i in range(n):
        assert np.array_equal(half[:, i], base[:, i]) == (not flags[:, i].any())
    tiny = {**_RANDOMISED, "payload_kg": (0.0, 0.0), "plant_perturbation": 1e-300, "torque_disturbance": 1e-300,
            "sensor_noise": 1e-300}
    all_vec = _vec("DirectDrive2Track-v0", n, nominal_fraction=1.0, **_RANDOMISED)
    nominal, flags = _rollout(all_vec, steps)
    assert flags.all() and np.all(all_vec.payload_kg == 0.0) and np.all(all_vec.link_scale == 1.0)
    assert all_vec.plant_spec(0) == _vec("DirectDrive2Track-v0", 1, **tiny).template.plant_spec
    assert np.array_equal(nominal, _rollout(_vec("DirectDrive2Track-v0", n, **tiny), steps)[0])
    assert not np.array_equal(nominal[:, 0], base[:, 0])
    for bad in (-0.1, 1.5, float("nan"), True, "half"):
        with pytest.raises(ValueError, match=r"nominal_fraction .*" + re.escape(repr(bad))):
            _vec("DirectDrive2Track-v0", 1, nominal_fraction=bad)


def test_failure_terminates_like_the_single_env() -> None:
    vec, single = _vec("Planar2Track-v0", 2), gym.make("Planar2Track-v0")
    _obs_v, _ = vec.reset(seed=1)
    obs, _ = single.reset(seed=2)
    fast = np.array([40.0, 0.0])  # above 10x the 3 rad/s velocity limit
    vec.unwrapped._qd[:, 1] = fast
    single.unwrapped.sim.reset_state(single.unwrapped._q, fast)
    single.unwrapped._qd_list = fast.tolist()
    o_v, r_v, term_v, _, info_v = vec.step(np.zeros((2, 2)))
    o, r, term, _, info = single.step(np.zeros(2))
    assert term and term_v.tolist() == [False, True] and r_v[1] == r == -1e3
    assert np.array_equal(o_v[1], obs) and np.array_equal(o, obs)
    assert info_v["_failure"].tolist() == [False, True] and info_v["failure"][0] is None
    assert info_v["failure"][1].startswith("joint velocity [") and info["failure"].endswith("beyond 10x the limit")
    assert info_v["failure"][1].endswith("rad/s beyond 10x the limit")
    assert np.allclose(info_v["q"][1], info["q"])
    o_v, r_v, term_v, _trunc_v, info_v = vec.step(np.zeros((2, 2)))  # NEXT_STEP: env 1 restarts
    assert r_v[1] == 0.0 and not term_v.any() and info_v["_link_scale"].tolist() == [False, True]


# --- construction, spaces, registration ------------------------------------------------------------------------
def test_contract_of_the_single_env() -> None:
    for env_id in TRACKING:
        vec, single = _vec(env_id, 5, reference_lookahead=2), gym.make(env_id, reference_lookahead=2)
        u = single.unwrapped
        assert vec.obs_layout == u.obs_layout
        assert vec.single_observation_space == u.observation_space and vec.single_action_space == u.action_space
        assert vec.observation_space.shape == (5, u.observation_space.shape[0])
        assert vec.action_space.shape == (5, 2) and vec.action_unit == u.action_unit
        assert vec.max_episode_steps == u.max_episode_steps and vec.control_dt == u.control_dt
        assert vec.n_substeps == u.n_substeps and vec.metric_t0 == u.metric_t0
        assert type(vec.nominal_model()) is type(u.nominal_model())
        obs, _ = vec.reset(seed=0)
        assert obs.dtype == np.float32 and obs.shape == vec.observation_space.shape and obs in vec.observation_space


def test_bad_input() -> None:
    vec = _vec("ScaraTrack-v0", 2)
    with pytest.raises(RuntimeError, match="reset"):
        vec.step(np.zeros((2, 2)))
    vec.reset(seed=0)
    with pytest.raises(ValueError, match="shape"):
        vec.step(np.zeros((3, 2)))
    with pytest.raises(ValueError, match="finite"):
        vec.step(np.array([[np.nan, 0.0], [0.0, 0.0]]))
    with pytest.raises(TypeError, match="unknown keyword"):
        _vec("ScaraTrack-v0", 2, payload=1.0)
    with pytest.raises(ValueError, match="render_mode"):
        _vec("ScaraTrack-v0", 2, render_mode="rgb_array")
    with pytest.raises(ValueError, match="num_envs"):
        _vec("ScaraTrack-v0", 0)
    vec.close()
    with pytest.raises(RuntimeError, match="close"):
        vec.reset()


def test_registration_and_default_mode() -> None:
    assert set(VECTOR_IDS) == set(VECTOR_ENTRY_POINTS) and set(TRACKING) <= set(VECTOR_IDS)
    assert not any(env_id.startswith("WireDigger") for env_id in VECTOR_IDS)  # the digger is out of scope
    for env_id in TRACKING:
        assert gym.spec(env_id).vector_entry_point == VECTOR_ENTRY_POINTS[env_id]
        vec = gym.make_vec(env_id, num_envs=2)  # a vector entry point is gymnasium's default mode
        assert isinstance(vec, TrackingVectorEnv) and vec.spec.id == env_id


def test_gymnasium_vector_wrappers() -> None:
    from gymnasium.wrappers.vector import RecordEpisodeStatistics, RescaleAction

    vec = RecordEpisodeStatistics(RescaleAction(_vec("Planar2Track-v0", 3, duration=0.005), -1.0, 1.0))
    vec.reset(seed=0)
    episodes = 0
    for _ in range(6):
        _, _, _, _trunc, info = vec.step(np.zeros((3, 2)))
        episodes += int(info["_episode"].sum()) if "episode" in info else 0
    assert episodes == 3


def test_fuzzy_envs_does_not_import_sb3() -> None:
    code = "import fuzzy_envs, fuzzy_envs.vector, sys; print('stable_baselines3' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip().endswith("False")


# --- building blocks -----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("robot", ["planar2", "direct_drive2", "scara"])
def test_batched_parameters_equal_the_specs(robot: str) -> None:
    base = ROBOTS[robot]()
    rng = np.random.default_rng(0)
    scale, payload = rng.uniform(0.8, 1.2, (5, 2)), np.array([0.0, 0.1, 1.0, 2.5, 0.0])
    batch = TwoLinkBatch.from_spec(base, scale, payload)
    for i in range(5):
        ref = two_link_parameters(base.with_link_scaling(scale[i]).with_payload(float(payload[i])))
        for name in ("a", "b", "d", "e1", "e2"):
            assert np.isclose(getattr(batch, name)[i], getattr(ref, name), rtol=1e-15, atol=0.0), name
        assert batch.g0 == ref.g0


def test_normal_streams_replay_one_generator() -> None:
    rngs = [np.random.default_rng(1), np.random.default_rng(2)]
    twins = [np.random.default_rng(1), np.random.default_rng(2)]
    streams = NormalStreams(rngs, block=7)  # type: ignore[arg-type]
    for k in range(12):
        mask = np.array([True, k % 3 != 0])
        z = streams.take(3, mask)
        for i in np.flatnonzero(mask):
            assert np.array_equal(z[i], twins[i].normal(0.0, 1.0, 3))
    for i in range(2):
        streams.rewind(i)
        assert rngs[i].uniform() == twins[i].uniform()

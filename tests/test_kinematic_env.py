"""Seed-000 kinematic envs (reach / path tracking on the DH arms): API, layout, paths, servo, errors."""

from __future__ import annotations

import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import fuzzy_envs
from fuzzy_envs.metrics import cartesian_metrics
from fuzzy_envs.robots.dh import DHTable
from fuzzy_envs.tasks.cartesian import CirclePath, is_reachable, line_path, paper000_path

REACH = ["Planar2Reach-v0", "Planar4Reach-v0", "Arm7Reach-v0"]
PATH = ["Planar2PathTrack-v0", "Planar4PathTrack-v0", "Arm7PathTrack-v0"]
IDS = REACH + PATH


def _dls(env: gym.Env, obs: np.ndarray, damping: float = 0.05) -> np.ndarray:
    """A damped-least-squares step toward ee_ref (the test's own reference controller)."""
    base = env.unwrapped
    lay = base.obs_layout
    q = obs[lay["q"]].astype(float)
    jac = base.dh_table.jacobian(q)
    err = (obs[lay["ee_ref"]] - obs[lay["ee_pos"]]).astype(float)
    dq = jac.T @ np.linalg.solve(jac @ jac.T + damping**2 * np.eye(len(err)), err)
    return dq.astype(np.float32)


def _rollout(env: gym.Env, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    obs, info = env.reset(seed=seed)
    t, err = [0.0], [info["cartesian_error"]]
    while True:
        obs, _, term, trunc, info = env.step(_dls(env, obs))
        t.append(info["t"])
        err.append(info["cartesian_error"])
        if term or trunc:
            return np.array(t), np.array(err)


def test_ids_registered() -> None:
    assert set(IDS) <= set(fuzzy_envs.ENV_IDS)
    for env_id in IDS:
        assert env_id in gym.registry


@pytest.mark.parametrize("goal", [False, True])
@pytest.mark.parametrize("env_id", IDS)
def test_check_env_gymnasium_and_sb3(env_id: str, goal: bool) -> None:
    if goal and env_id in PATH:
        pytest.skip("the Dict variant exists for reach tasks only")
    sb3_checker = pytest.importorskip("stable_baselines3.common.env_checker")
    kwargs = {"goal_conditioned": True} if goal else {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        env = gym.make(env_id, **kwargs)
        check_env(env.unwrapped, skip_render_check=True)
        sb3_checker.check_env(env.unwrapped, warn=False)  # SB3 calls compute_reward on the env itself
    env.close()


@pytest.mark.parametrize("env_id", IDS)
def test_layout_contract_and_episode_length(env_id: str) -> None:
    env = gym.make(env_id)
    base = env.unwrapped
    obs, _ = env.reset(seed=0)
    assert list(base.obs_layout) == ["q", "qd", "ee_pos", "ee_ref", "ee_ref_vel"]
    assert max(s.stop for s in base.obs_layout.values()) == obs.shape[0]
    assert isinstance(base.dh_table, DHTable) and base.control_dt == 0.02
    assert base.robot_name in ("planar2r_kin", "planar4r_kin", "arm7")
    q = obs[base.obs_layout["q"]].astype(float)
    assert base.nominal_model().mass_matrix(q).shape == (base.n_dof, base.n_dof)
    np.testing.assert_allclose(obs[base.obs_layout["ee_pos"]], base.dh_table.forward_kinematics(q), atol=1e-6)
    expected = {"Planar2PathTrack-v0": 320, "Planar4PathTrack-v0": 170, "Arm7PathTrack-v0": 650}.get(env_id, 50)
    assert env.spec is not None and base.max_episode_steps == expected
    env.close()


def test_reach_defaults_are_the_seed_large_steps() -> None:
    for env_id, start, target in [
        ("Planar2Reach-v0", (1.5, 0.0), (0.0, 1.5)),
        ("Planar4Reach-v0", (1.5, 0.0), (0.0, 1.0)),
        ("Arm7Reach-v0", (0.2, -0.6, 0.6), (0.7, -0.35, -0.15)),
    ]:
        env = gym.make(env_id)
        obs, _ = env.reset(seed=0)
        lay = env.unwrapped.obs_layout
        np.testing.assert_allclose(obs[lay["ee_pos"]], start, atol=1e-6)
        np.testing.assert_allclose(obs[lay["ee_ref"]], target, atol=1e-6)
        env.close()


def test_seed_paths_have_the_seed_lengths_and_durations() -> None:
    cases = [
        ("planar2r_kin", "curved", 3.99, 6.0),
        ("planar4r_kin", "curved", 3.63, 3.0),
        ("arm7", "complex", 5.28, 12.6),
        ("arm7", "curved", 0.3155, 4.0),
        ("arm7", "line", np.sqrt(0.875), 10.0),
    ]
    for robot, name, length, tf in cases:
        path = paper000_path(robot, name)
        assert path.length == pytest.approx(length, rel=1e-9) and path.duration == tf
        t = np.linspace(0.0, tf, 20001)
        x, xd = path(t)
        assert np.sum(np.linalg.norm(np.diff(x, axis=0), axis=1)) == pytest.approx(
            length, rel=1e-3
        )  # chords cut corners
        np.testing.assert_allclose(np.linalg.norm(xd[:-1], axis=1), length / tf, rtol=1e-9)
        np.testing.assert_allclose(path(tf + 1.0)[0], path.end) and np.testing.assert_allclose(path(tf + 1)[1], 0)
    speeds = [paper000_path("arm7", "line", speed=v).duration for v in (0.0935, 0.1871, 0.4677)]
    np.testing.assert_allclose(speeds, [10.0, 5.0, 2.0], rtol=1e-3)
    env = gym.make("Arm7PathTrack-v0", path="line", path_speed=0.4677)
    assert env.unwrapped.max_episode_steps == 120  # (2.0 s + 0.4 s) · 50 Hz
    env.close()


def test_path_velocity_is_the_derivative_of_position() -> None:
    path = CirclePath(center=(0.1, 0.2, 0.3), start_point=(0.1, 0.2, 0.5), duration=2.0, normal=(1.0, 0.0, 0.0))
    t = np.linspace(0.1, 1.9, 50)
    num = (path(t + 1e-6)[0] - path(t - 1e-6)[0]) / 2e-6
    np.testing.assert_allclose(num, path(t)[1], atol=1e-6)
    line = line_path((0, 0), (3, 4), 5.0)
    np.testing.assert_allclose(line(2.5)[0], (1.5, 2.0)) and np.testing.assert_allclose(line(1.0)[1], (0.6, 0.8))


@pytest.mark.parametrize("env_id", PATH)
def test_path_envs_start_on_the_path_and_dls_tracks_it(env_id: str) -> None:
    env = gym.make(env_id)
    t, err = _rollout(env)
    path = env.unwrapped.path
    assert err[0] < 1e-6  # the arm starts on the path
    m = cartesian_metrics(t, err, t_stop=path.duration)
    assert m["e_avg"] < 5e-3 and m["e_ss"] < 1e-3, m  # a plain DLS step with the next data point
    env.close()


@pytest.mark.parametrize("servo", ["pd", "kinematic"])
def test_large_step_2r_converges_within_1mm_in_1s_with_dls(servo: str) -> None:
    env = gym.make("Planar2Reach-v0", servo=servo)
    _, err = _rollout(env)
    assert err[0] > 2.0 and err[-1] < 1e-3
    env.close()


def test_servo_executes_the_increment() -> None:
    dq = np.array([0.05, -0.03, 0.02, 0.04, -0.05, 0.01, 0.03], np.float32)
    for servo, tol in (("kinematic", 1e-12), ("pd", 2e-3)):
        env = gym.make("Arm7Reach-v0", servo=servo)
        env.reset(seed=0)
        _, _, _, _, info = env.step(dq)
        np.testing.assert_allclose(info["q"], dq.astype(float), atol=tol)
        np.testing.assert_allclose(info["ee_pos"], env.unwrapped.dh_table.forward_kinematics(info["q"]), atol=1e-6)
        env.close()


def test_increments_are_clipped_and_reported() -> None:
    env = gym.make("Planar2Reach-v0", max_increment=0.1)
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.array([0.5, -0.05], np.float32))
    np.testing.assert_allclose(info["applied_action"], [0.1, -0.05], atol=1e-7)
    assert info["saturated"].tolist() == [True, False]
    env.close()


def test_same_seed_same_episode_and_random_targets() -> None:
    def episode(seed: int) -> tuple[np.ndarray, np.ndarray]:
        env = gym.make("Arm7Reach-v0", target="random")
        obs, _ = env.reset(seed=seed)
        rng = np.random.default_rng(3)
        rows = [obs]
        for _ in range(10):
            obs, *_ = env.step(rng.uniform(-0.1, 0.1, 7).astype(np.float32))
            rows.append(obs)
        target = env.unwrapped.target.copy()
        env.close()
        return np.array(rows), target

    a, ta = episode(5)
    b, tb = episode(5)
    _, tc = episode(6)
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(ta, tb)
    assert not np.allclose(ta, tc)
    from fuzzy_envs.robots.dh import arm7

    assert is_reachable(arm7(), ta) and is_reachable(arm7(), tc)


def test_same_seed_same_episode_in_fresh_processes() -> None:
    code = (
        "import hashlib, numpy as np, gymnasium as gym, fuzzy_envs\n"
        "env = gym.make('Planar4Reach-v0', target='random'); obs, _ = env.reset(seed=11)\n"
        "h = hashlib.sha256(obs.tobytes()); rng = np.random.default_rng(0)\n"
        "for _ in range(60):\n"
        "    obs, r, te, tr, _ = env.step(rng.uniform(-0.2, 0.2, 4).astype(np.float32)); h.update(obs.tobytes())\n"
        "    if te or tr: obs, _ = env.reset()\n"
        "print(h.hexdigest())\n"
    )
    runs = [subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True) for _ in range(2)]
    assert runs[0].stdout.split()[-1] == runs[1].stdout.split()[-1]


def test_goal_env_compute_reward_matches_step_and_is_vectorised() -> None:
    env = gym.make("Planar2Reach-v0", goal_conditioned=True)
    obs, _ = env.reset(seed=0)
    assert set(obs) == {"observation", "achieved_goal", "desired_goal"}
    obs, r, _, _, info = env.step(np.array([0.1, 0.05], np.float32))
    base = env.unwrapped
    assert base.compute_reward(obs["achieved_goal"], obs["desired_goal"], info) == pytest.approx(r, abs=1e-6)
    ach = np.repeat(obs["achieved_goal"][None], 4, axis=0)
    des = ach + np.array([[0.0, 0.0], [0.3, 0.4], [1.0, 0.0], [0.0, -2.0]])
    rew = base.compute_reward(ach, des, np.array([info] * 4))
    np.testing.assert_allclose(rew, -np.array([0.0, 0.5, 1.0, 2.0]) - 0.01 * info["action_cost"], atol=1e-6)
    assert not hasattr(gym.make("Planar2Reach-v0").unwrapped, "compute_reward")  # SB3 would call it a GoalEnv
    env.close()


@pytest.mark.parametrize(
    ("env_id", "kwargs", "exc", "match"),
    [
        ("Planar2Reach-v0", {"target": (np.nan, 1.0)}, ValueError, "finite coordinates"),
        ("Planar2Reach-v0", {"target": (1.2, 1.2)}, ValueError, "outside the workspace"),
        ("Arm7Reach-v0", {"target": (2.0, 0.0, 0.0)}, ValueError, "outside the workspace"),
        ("Planar2Reach-v0", {"target": "anywhere"}, ValueError, "'random'"),
        ("Planar2Reach-v0", {"target": (1.0, 0.0, 0.0)}, ValueError, "2 finite coordinates"),
        ("Planar2Reach-v0", {"path": "curved"}, ValueError, "task='path' only"),
        ("Planar2PathTrack-v0", {"target": (0.0, 1.0)}, ValueError, "task='reach' only"),
        ("Planar2PathTrack-v0", {"goal_conditioned": True}, ValueError, "needs task='reach'"),
        ("Planar2PathTrack-v0", {"path": "zigzag"}, ValueError, "allowed robot/path pairs"),
        ("Arm7PathTrack-v0", {"path_speed": -1.0}, ValueError, "speed must be a finite number > 0"),
        ("Planar4Reach-v0", {"servo": "magic"}, ValueError, r"servo must be one of \['kinematic', 'pd'\], got 'magic'"),
        ("Planar4Reach-v0", {"control_dt": 0.0155}, ValueError, "whole multiple"),
        ("Planar4Reach-v0", {"start_q": [0.0, 0.0]}, ValueError, "start_q must be 4"),
        (
            "Planar4Reach-v0",
            {"targt": (0.0, 1.0)},
            TypeError,
            r"unknown keyword argument\(s\) \['targt'\]; allowed: .*target",
        ),
    ],
)
def test_bad_input_raises_clearly(env_id: str, kwargs: dict, exc: type, match: str) -> None:
    with pytest.raises(exc, match=match):
        gym.make(env_id, **kwargs)


def test_bad_reset_target_and_actions_raise() -> None:
    env = gym.make("Planar4Reach-v0")
    with pytest.raises(ValueError, match="outside the workspace"):
        env.reset(seed=0, options={"target": (3.0, 0.0)})
    obs, _ = env.reset(seed=0, options={"target": (0.5, 0.5)})
    np.testing.assert_allclose(obs[env.unwrapped.obs_layout["ee_ref"]], (0.5, 0.5))
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([np.nan, 0, 0, 0], np.float32))
    with pytest.raises(ValueError, match=r"shape \(4,\)"):
        env.step(np.zeros(3, np.float32))
    env.close()
    env.close()  # idempotent


def test_reset_option_target_holds_for_one_episode_only() -> None:
    for kwargs, default in [({}, (0.0, 1.0)), ({"target": (0.6, 0.8)}, (0.6, 0.8))]:
        env = gym.make("Planar4Reach-v0", **kwargs)
        lay = env.unwrapped.obs_layout
        obs, info = env.reset(seed=0, options={"target": (0.5, 0.5)})
        np.testing.assert_allclose(info["ee_ref"], (0.5, 0.5))
        obs, info = env.reset(seed=0)
        np.testing.assert_allclose(info["ee_ref"], default, atol=1e-12)
        np.testing.assert_allclose(obs[lay["ee_ref"]], default, atol=1e-6)
        env.close()


def test_render_rgb_array_headless() -> None:
    env = gym.make("Arm7Reach-v0", render_mode="rgb_array")
    env.reset(seed=0)
    img = env.render()
    assert img.shape == (360, 480, 3) and img.dtype == np.uint8
    env.close()


@pytest.mark.slow
def test_her_learns_a_few_steps() -> None:
    sb3 = pytest.importorskip("stable_baselines3")
    from stable_baselines3 import HerReplayBuffer

    env = gym.make("Planar2Reach-v0", goal_conditioned=True, target="random")
    model = sb3.SAC("MultiInputPolicy", env, replay_buffer_class=HerReplayBuffer, learning_starts=110,
                    batch_size=32, seed=0, device="cpu")  # fmt: skip
    model.learn(150)
    action, _ = model.predict(env.reset(seed=0)[0], deterministic=True)
    assert action.shape == (2,) and np.all(np.abs(action) <= 0.2 + 1e-6)
    env.close()


def test_fuzzy_envs_evaluate_gives_cartesian_metrics() -> None:
    from fuzzy_envs.evaluation import evaluate

    class Hold:
        def predict(self, observation, state=None, episode_start=None, deterministic=True):
            return np.zeros(2, np.float32), None

        def reset(self) -> None:
            return None

    df = evaluate(Hold(), "Planar2Reach-v0", seeds=[0])
    # the arm never moves: the error stays at the initial |(0, 1.5) − (1.5, 0)| = 1.5·√2 m
    assert df["e_ss"].iloc[0] == pytest.approx(1.5 * np.sqrt(2), abs=1e-6)
    assert df["e_avg"].iloc[0] == pytest.approx(1.5 * np.sqrt(2), abs=1e-6)
    assert np.isnan(df["time_to_tol"].iloc[0])


def test_random_line_paths_are_seeded_and_start_at_the_arm() -> None:
    env = gym.make("Planar4PathTrack-v0", path="random_line", path_duration=2.0)
    base = env.unwrapped
    assert base.max_episode_steps == 120  # (2 s + 0.4 s) · 50 Hz, fixed for every draw
    ends = []
    for seed in (1, 1, 2):
        _, info = env.reset(seed=seed)
        assert info["cartesian_error"] < 1e-6  # the line starts where the arm is
        assert base.path.duration == 2.0 and is_reachable(base.dh_table, base.path.end)
        ends.append(base.path.end)
    np.testing.assert_array_equal(ends[0], ends[1])
    assert not np.allclose(ends[0], ends[2])
    with pytest.raises(ValueError, match="not path_speed"):
        gym.make("Planar4PathTrack-v0", path="random_line", path_speed=0.1)
    env.close()

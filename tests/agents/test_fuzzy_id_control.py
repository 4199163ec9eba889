"""The seed-001 fuzzy model-based adaptive robust controller on the wire digger."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import fuzzy_envs  # noqa: F401
from agents.fuzzy_id import FitSettings, FuzzyInverseDynamics
from agents.fuzzy_id.controller import ActuatorNominalModel, FuzzyModelBasedController


@pytest.fixture(scope="module")
def env() -> gym.Env:
    e = gym.make("WireDiggerTrack-v0", duration=0.4)
    yield e
    e.close()


@pytest.fixture(scope="module")
def small_fuzzy(env: gym.Env) -> FuzzyInverseDynamics:
    """A quickly fitted 5-output fuzzy model of the analytic actuator torques (synthetic states)."""
    rng = np.random.default_rng(0)
    n = 1500
    q = np.array([0.0, 0.1, 0.6, 0.0]) + rng.uniform(-0.3, 0.3, (n, 4))
    qd, qdd = rng.normal(0, 0.5, (n, 4)), rng.normal(0, 3.0, (n, 4))
    tau = ActuatorNominalModel(env.unwrapped.nominal_model()).inverse_dynamics(q, qd, qdd)
    settings = FitSettings(m_grid=(2.0,), n_epochs=50, cluster_range=(3, 4), max_inputs=3, block_size=10)
    return FuzzyInverseDynamics.fit(q, qd, qdd, tau, settings)


def _run(env: gym.Env, ctrl: FuzzyModelBasedController) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Joint errors [rad], the commanded drum torques as received by the env (before its clamp) [N·m]
    and the slack flags, per step."""
    obs, _ = env.reset(seed=0)
    ctrl.reset()
    errs, wire_cmd, slack = [], [], []
    while True:
        action, _ = ctrl.predict(obs)
        assert action.dtype == np.float32 and action.shape == (5,)
        obs, _, term, trunc, info = env.step(action)
        errs.append(info["error"])
        wire_cmd.append(info["action"][2:])
        slack.append(info["slack"])
        if term or trunc:
            break
    return np.asarray(errs), np.asarray(wire_cmd), np.asarray(slack)


def _assert_wires_taut(ctrl: FuzzyModelBasedController, wire_cmd: np.ndarray, slack: np.ndarray) -> None:
    """Every wire is commanded at least the controller's pre-tension (the env would clamp a negative
    command to 0, so this is checked before the clamp), and none goes slack despite the drum friction."""
    geo = ctrl.geometry
    assert np.all(wire_cmd / geo.drum_radius >= geo.t_min - 1e-4), (wire_cmd / geo.drum_radius).min(axis=0)
    assert not slack.any()


def test_feedback_map_realises_joint_torques_and_keeps_pretension(env: gym.Env) -> None:
    ctrl = FuzzyModelBasedController.from_env(env, model="nominal")
    geo = ctrl.geometry
    q = np.array([0.1, 0.2, 0.7, -0.2])
    base = geo.actuator_inputs(q, geo.gravity(q))
    for tau_fb in (np.array([1.0, -2.0, 0.3, -0.05]), np.array([0.0, 0.0, -5.0, 0.4])):
        u, _ = ctrl._to_actuators(q, base, tau_fb)
        np.testing.assert_allclose(geo.joint_torques(q, u) - geo.joint_torques(q, base), tau_fb, atol=1e-9)
        assert np.all(u[2:] / geo.drum_radius >= geo.t_min - 1e-9)


def test_model_supplies_most_input_and_beats_feedback_alone(env: gym.Env) -> None:
    with_model = FuzzyModelBasedController.from_env(env, model="nominal")
    alone = FuzzyModelBasedController.from_env(env, model=None)
    e_model, cmd_model, slack_model = _run(env, with_model)
    e_alone, cmd_alone, slack_alone = _run(env, alone)
    assert with_model.model_share()[1] > 0.5  # joint 2 carries the arm's weight
    assert np.sqrt(np.mean(e_model**2)) < np.sqrt(np.mean(e_alone**2))
    _assert_wires_taut(with_model, cmd_model, slack_model)
    _assert_wires_taut(alone, cmd_alone, slack_alone)


def test_actuator_space_fuzzy_model_and_adaptation(env: gym.Env, small_fuzzy: FuzzyInverseDynamics) -> None:
    ctrl = FuzzyModelBasedController.from_env(env, model=small_fuzzy, adapt_every=5, learning_rate=0.05)
    assert ctrl.actuator_model
    before = [m.weights.copy() for m in small_fuzzy.models]
    errs, wire_cmd, slack = _run(env, ctrl)
    assert np.all(np.isfinite(errs))
    _assert_wires_taut(ctrl, wire_cmd, slack)
    changed = any(not np.allclose(a.weights, b) for a, b in zip(ctrl.model.models, before, strict=True))
    assert changed  # the copy adapted ...
    for m, w in zip(small_fuzzy.models, before, strict=True):
        np.testing.assert_array_equal(m.weights, w)  # ... the original did not
    ctrl.reset()
    for m, w in zip(ctrl.model.models, before, strict=True):
        np.testing.assert_array_equal(m.weights, w)


def test_ctc_law_runs(env: gym.Env) -> None:
    errs, _, _ = _run(env, FuzzyModelBasedController.from_env(env, model="nominal", law="ctc"))
    assert np.max(np.abs(errs)) < 0.2


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"law": "pid"}, ValueError, "law must be one of"),
        ({"model": object()}, TypeError, "inverse_dynamics"),
        ({"model": "exact"}, ValueError, "'nominal' or None"),
        ({"adapt_every": 5}, ValueError, "adapt"),
        ({"kp": [1.0, 2.0]}, ValueError, "kp must be"),
        ({"boundary": 0.0}, ValueError, "boundary"),
    ],
)
def test_bad_arguments_raise(env: gym.Env, kwargs: dict, error: type, match: str) -> None:
    with pytest.raises(error, match=match):
        FuzzyModelBasedController.from_env(env, **kwargs)


def test_batch_observation_is_refused(env: gym.Env) -> None:
    ctrl = FuzzyModelBasedController.from_env(env, model=None)
    obs, _ = env.reset(seed=0)
    with pytest.raises(ValueError, match="one observation"):
        ctrl.predict(np.stack([obs, obs]))


def test_one_row_batch_and_episode_start(env: gym.Env) -> None:
    """Stateful, so (1, obs_dim) is one observation and a true episode_start starts a new episode."""
    ctrl = FuzzyModelBasedController.from_env(env)
    obs, _ = env.reset(seed=0)
    single, _ = ctrl.predict(obs)
    row, _ = ctrl.predict(obs[None, :])
    np.testing.assert_array_equal(row, single[None, :])
    assert ctrl.steps == 2
    ctrl.predict(obs, episode_start=np.array([True]))
    assert ctrl.steps == 1  # reset first: the statistics restart

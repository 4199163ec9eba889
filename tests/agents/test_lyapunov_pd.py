"""Tests of the seed-002 Lyapunov fuzzy PD (closed form, rule form, Policy interface)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from gymnasium.spaces import Box

from agents.lyapunov_pd import PAPER002_GAINS, LyapunovFuzzyPD, lyapunov_fuzzy_pd_law
from fuzzy_envs.policy import Policy

# A fake flat layout with an extra leading entry, so slices do not start at 0.
LAYOUT = {"t": slice(0, 1), "q": slice(1, 3), "qd": slice(3, 5), "q_ref": slice(5, 7), "qd_ref": slice(7, 9)}
OBS_DIM = 9


def _obs(q, qd, q_ref, qd_ref) -> np.ndarray:
    return np.concatenate([[0.0], q, qd, q_ref, qd_ref]).astype(np.float32)


def _random_obs(n: int, seed: int = 7) -> np.ndarray:
    rng = np.random.default_rng(seed)
    scale = np.array([1, 0.5, 0.5, 40, 40, 0.5, 0.5, 40, 40], dtype=np.float32)
    return (rng.normal(size=(n, OBS_DIM)) * scale).astype(np.float32)


def test_rule_form_equals_closed_form_to_1e9() -> None:
    pd = LyapunovFuzzyPD(LAYOUT, form="rules")
    e_p = np.concatenate([np.linspace(-0.6, 0.6, 41), [-50.0, -3.0, 3.0, 50.0]])
    e_v = np.concatenate([np.linspace(-120.0, 120.0, 41), [-1e4, -700.0, 700.0, 1e4]])
    grid = np.stack(np.meshgrid(e_p, e_v, indexing="ij"), axis=-1).reshape(-1, 2)
    for j, fis in enumerate(pd.rule_systems):
        a_ep, a_ev, a_u = (PAPER002_GAINS[k][j] for k in ("a_ep", "a_ev", "a_u"))
        closed = lyapunov_fuzzy_pd_law(grid[:, 0], grid[:, 1], a_ep, a_ev, a_u)
        np.testing.assert_allclose(fis(grid), closed, rtol=0, atol=1e-9)
        assert np.ptp(closed) > 19.9  # the grid spans the whole ±10 V range
        np.testing.assert_allclose(fis(grid[123]), closed[123], rtol=0, atol=1e-9)
    obs = _random_obs(300)
    np.testing.assert_array_equal(pd.predict(obs)[0], LyapunovFuzzyPD(LAYOUT).predict(obs)[0])


def test_rule_form_fires_table2_rules() -> None:
    fis = LyapunovFuzzyPD(LAYOUT, form="rules").rule_systems[0]
    consequents = dict(zip(fis.rule_base.labels(), fis.consequents.tolist(), strict=True))
    assert consequents == {("P", "P"): 10.0, ("P", "N"): 0.0, ("N", "P"): 0.0, ("N", "N"): -10.0}
    mu_ep, _ = fis.rule_base.memberships([0.1, 0.0])
    assert mu_ep[1] == pytest.approx(1.0)  # P on e_p is centred at 1/a_ep = 0.1 rad


def test_sign_small_error_pd_gains_and_bound() -> None:
    pd = LyapunovFuzzyPD(LAYOUT)
    u, state = pd.predict(_obs([0.0, 0.0], [0.0, 0.0], [1e-4, -1e-4], [0.0, 0.0]))
    assert state is None and u.dtype == np.float32 and u.shape == (2,)
    np.testing.assert_allclose(u, [50 * 1e-4, -45 * 1e-4], rtol=1e-3)  # K_p = a_u a_ep
    u, _ = pd.predict(_obs([0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [1.0, -1.0]))
    np.testing.assert_allclose(u, 5 * np.tanh([0.05, -0.045]), rtol=1e-6)
    u, _ = pd.predict(_obs([0.0, 0.0], [-1e3, 1e3], [9.0, -9.0], [0.0, 0.0]))
    np.testing.assert_allclose(u, [10.0, -10.0])


def test_output_is_clipped_to_the_action_range() -> None:
    pd = LyapunovFuzzyPD(LAYOUT, action_low=[-3.0, -1.0], action_high=[2.0, 1.0])
    u = pd.predict(_random_obs(500) * 5)[0]
    assert u.min(axis=0).tolist() == [-3.0, -1.0] and u.max(axis=0).tolist() == [2.0, 1.0]


def _simulate_dc_joint(sign: float, t_end: float = 3.0, dt: float = 1e-3) -> float:
    """Max |q| [rad] after ``t_end`` [s] of two decoupled DC-motor joints J q̈ + b q̇ = k·(sign·u).

    k > 0: positive voltage, positive torque. Starts from the seed's (10°, −10°) error at rest.
    """
    pd = LyapunovFuzzyPD(LAYOUT)
    j, b, k = np.array([0.004, 0.001]), np.array([0.02, 0.01]), np.array([0.3, 0.1])
    q, qd = np.radians([10.0, -10.0]), np.zeros(2)
    for _ in range(int(t_end / dt)):
        u = sign * pd.predict(_obs(q, qd, [0.0, 0.0], [0.0, 0.0]))[0].astype(np.float64)
        qd = qd + dt * (k * u - b * qd) / j
        q = q + dt * qd
    return float(np.abs(q).max())


def test_the_documented_sign_stabilises_and_the_other_does_not() -> None:
    assert _simulate_dc_joint(+1.0) < 1e-3  # rad, from 0.17 rad
    assert _simulate_dc_joint(-1.0) > 1.0


def test_batch_equals_loop_of_singles_and_list_input() -> None:
    pd = LyapunovFuzzyPD(LAYOUT)
    obs = _random_obs(200)
    batch = pd.predict(obs)[0]
    assert batch.shape == (200, 2) and batch.dtype == np.float32
    np.testing.assert_array_equal(batch, np.stack([pd.predict(o)[0] for o in obs]))
    np.testing.assert_array_equal(pd.predict(obs[3].tolist())[0], batch[3])
    pd.reset()
    assert isinstance(pd, Policy)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"obs_layout": {"q": slice(0, 2), "qd": slice(2, 4), "q_ref": slice(4, 6)}}, r"lacks \['qd_ref'\]"),
        ({"obs_layout": LAYOUT | {"qd": slice(3, 6)}}, "has 3 entries but 'q' has 2"),
        ({"obs_layout": LAYOUT | {"q": slice(1, 3, 2)}}, r"must be a slice\(start, stop\)"),
        ({"a_ep": (10.0, 9.0, 8.0)}, r"a_ep must be a finite scalar or 2 finite values > 0, got \(10.0, 9.0, 8.0\)"),
        ({"a_ev": (0.05, -0.1)}, r"a_ev must be a finite scalar or 2 finite values > 0, got \(0.05, -0.1\)"),
        ({"a_u": float("nan")}, "a_u must be a finite scalar or 2 finite values > 0, got nan"),
        ({"action_low": 1.0, "action_high": 1.0}, "must be < action_high"),
        ({"form": "table"}, "form='table' not supported"),
    ],
)
def test_bad_construction_raises(kwargs: dict, match: str) -> None:
    args = {"obs_layout": LAYOUT} | kwargs
    with pytest.raises(ValueError, match=match):
        LyapunovFuzzyPD(**args)


def test_layout_must_be_a_mapping() -> None:
    with pytest.raises(TypeError, match="obs_layout must be a mapping"):
        LyapunovFuzzyPD([("q", slice(0, 2))])  # type: ignore[arg-type]


@pytest.mark.parametrize("form", ["closed", "rules"])
def test_bad_observation_raises(form: str) -> None:
    pd = LyapunovFuzzyPD(LAYOUT, form=form)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"observation shape \(8,\) not allowed.*obs_dim >= 9"):
        pd.predict(np.zeros(8, dtype=np.float32))
    with pytest.raises(ValueError, match=r"observation shape \(2, 3, 9\) not allowed"):
        pd.predict(np.zeros((2, 3, 9), dtype=np.float32))
    bad = np.zeros(9, dtype=np.float32)
    bad[5] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        pd.predict(bad)


def _fake_env(robot: str, bound: list[float]) -> SimpleNamespace:
    space = Box(low=-np.array(bound, dtype=np.float32), high=np.array(bound, dtype=np.float32))
    n = len(bound)
    layout = {
        "q": slice(0, n),
        "qd": slice(n, 2 * n),
        "q_ref": slice(2 * n, 3 * n),
        "qd_ref": slice(3 * n, 4 * n),
    }
    inner = SimpleNamespace(obs_layout=layout, action_space=space, robot_name=robot)
    return SimpleNamespace(unwrapped=inner)


def test_from_env_planar2_preset_and_scaling_for_other_robots() -> None:
    pd = LyapunovFuzzyPD.from_env(_fake_env("planar2", [10.0, 10.0]))
    assert (
        pd.a_ep.tolist() == [10.0, 9.0]
        and pd.a_ev.tolist() == [0.05, 0.045]
        and pd.a_u.tolist() == [5.0, 5.0]
    )
    other = LyapunovFuzzyPD.from_env(_fake_env("scara", [150.0, 15.0, 4.0]))
    assert other.a_u.tolist() == [75.0, 7.5, 2.0] and other.a_ep.tolist() == [10.0, 9.0, 9.0]
    assert other.action_high.tolist() == [150.0, 15.0, 4.0]
    tuned = LyapunovFuzzyPD.from_env(_fake_env("planar2", [10.0, 10.0]), a_ep=20.0, form="rules")
    assert tuned.a_ep.tolist() == [20.0, 20.0] and tuned.form == "rules"
    with pytest.raises(TypeError):
        LyapunovFuzzyPD.from_env(_fake_env("planar2", [10.0, 10.0]), a_epp=1.0)



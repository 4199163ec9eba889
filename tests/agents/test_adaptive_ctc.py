"""Tests of the seed-004 adaptive fuzzy computed-torque controller (``agents.adaptive_ctc``)."""

from __future__ import annotations

import bisect
import math
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import fuzzy_envs  # noqa: F401  (registers the env ids)
from agents.adaptive_ctc import AdaptiveFuzzyCTC, memberships
from agents.fuzzy import GridRuleBase, partition_segment, uniform_triangular
from fuzzy_envs.evaluation import evaluate
from fuzzy_envs.policy import Policy

LAYOUT = {
    "q": slice(0, 2), "qd": slice(2, 4), "q_ref": slice(4, 6), "qd_ref": slice(6, 8), "qdd_ref": slice(8, 10)
}
LOW, HIGH, DT = np.array([-150.0, -15.0]), np.array([150.0, 15.0]), 2.5e-3
D = math.radians


def _afc(**kw: object) -> AdaptiveFuzzyCTC:
    return AdaptiveFuzzyCTC(LAYOUT, LOW, HIGH, DT, **kw)  # type: ignore[arg-type]


def _obs(q, qd, q_ref, qd_ref, qdd_ref) -> np.ndarray:  # type: ignore[no-untyped-def]
    return np.concatenate([q, qd, q_ref, qd_ref, qdd_ref]).astype(np.float64)


def test_memberships_by_hand_and_against_the_fuzzy_core() -> None:
    cq, cqd = np.radians([-60, -30, 0, 30, 60]), np.radians([-180, -60, 0, 60, 180])
    np.testing.assert_allclose(memberships(D(15.0), cq), [0, 0, 0.5, 0.5, 0], atol=1e-12)
    np.testing.assert_allclose(memberships(D(100.0), cqd), [0, 0, 0, 2 / 3, 1 / 3], atol=1e-12)
    np.testing.assert_allclose(memberships(D(-45.0), cq), [0.5, 0.5, 0, 0, 0], atol=1e-12)
    np.testing.assert_allclose(memberships(D(80.0), cq), [0, 0, 0, 0, 1], atol=0)  # shoulder
    np.testing.assert_allclose(memberships(D(-400.0), cqd), [1, 0, 0, 0, 0], atol=0)
    x = np.linspace(-2.0, 2.0, 801)
    mu = memberships(x, cq)
    np.testing.assert_allclose(mu.sum(axis=-1), 1.0, atol=1e-12)
    core = uniform_triangular("q", cq).memberships(np.clip(x, cq[0], cq[-1]))
    np.testing.assert_allclose(mu, core, atol=1e-12)


def test_exactly_four_rules_fire_and_weights_sum_to_one() -> None:
    systems = _afc().fuzzy_systems()
    rb = systems["f1"].rule_base
    assert isinstance(rb, GridRuleBase)
    rng = np.random.default_rng(3)
    pts = rng.uniform(-1.04, 1.04, (500, 2))  # inside ±60°: four rules fire
    w = rb.firing_strengths(pts)
    assert w.shape == (500, 25)
    assert np.all(np.count_nonzero(w > 0, axis=1) == 4)
    np.testing.assert_allclose(w.sum(axis=1), 1.0, atol=1e-12)
    w_out = rb.firing_strengths(rng.uniform(-3.0, 3.0, (500, 2)))  # shoulders: at most four
    assert np.all(np.count_nonzero(w_out > 0, axis=1) <= 4)
    np.testing.assert_allclose(w_out.sum(axis=1), 1.0, atol=1e-12)
    # by hand: q1 = 15°, q2 = −45° → ZE/PS × NB/NS, each 0.25; Table 3.1 order (first input slowest)
    w0 = rb.firing_strengths([D(15.0), D(-45.0)])
    fired = {tuple(rb.labels()[r]): w0[r] for r in np.flatnonzero(w0)}
    want = {("ZE", "NB"): 0.25, ("ZE", "NS"): 0.25, ("PS", "NB"): 0.25, ("PS", "NS"): 0.25}
    assert fired == pytest.approx(want)


def test_estimates_equal_sugeno_systems_and_control_law_by_hand() -> None:
    afc = _afc(gamma_f=0.0, gamma_g=0.0)
    rng = np.random.default_rng(0)
    afc.theta_f[:] = rng.normal(0, 20, afc.theta_f.shape)
    afc.theta_g[0], afc.theta_g[1], afc.theta_g[2] = 2.0 + rng.random((5, 5)), 0.1 * rng.random((5, 5)), 0.2
    q, qd = rng.uniform(-1.3, 1.3, (200, 2)), rng.uniform(-4, 4, (200, 2))
    f_hat, ginv = afc.estimates(q, qd)
    sys_ = afc.fuzzy_systems()
    np.testing.assert_allclose(f_hat[:, 0], sys_["f1"](q), atol=1e-12)
    np.testing.assert_allclose(f_hat[:, 1], sys_["f2"](q), atol=1e-12)
    x_g = np.stack([q[:, 1], qd[:, 1]], axis=1)
    np.testing.assert_allclose(ginv[:, 0, 0], sys_["g11"](x_g), atol=1e-12)
    np.testing.assert_allclose(ginv[:, 0, 1], sys_["g12"](x_g), atol=1e-12)
    np.testing.assert_array_equal(ginv[:, 0, 1], ginv[:, 1, 0])
    np.testing.assert_allclose(ginv[:, 1, 1], 0.2, atol=1e-12)
    # τ = Ĝ⁻¹ [q̈_d + K_v q̃̇ + K_p q̃ − F̂]  (3.4)
    ob = _obs(q[7], qd[7], q[7] + [0.01, -0.02], qd[7] + [0.1, 0.3], [1.0, -2.0])
    tau, state = afc.predict(ob)
    w = np.array([1.0, -2.0]) + 77.5 * np.array([0.1, 0.3]) + 1500.0 * np.array([0.01, -0.02]) - f_hat[7]
    assert state is None and tau.dtype == np.float32 and tau.shape == (2,)
    np.testing.assert_allclose(tau, np.clip(ginv[7] @ w, LOW, HIGH), rtol=1e-5)
    np.testing.assert_allclose(afc.last_f_hat, f_hat[7], atol=1e-12)
    np.testing.assert_allclose(afc.last_ginv_hat, ginv[7], atol=1e-12)


def test_update_laws_by_hand_on_the_four_active_rules() -> None:
    afc = _afc(gamma_f=(1000.0, 2000.0), gamma_g=(0.5, 0.2, 0.1))
    f0, g0 = afc.theta_f.copy(), afc.theta_g.copy()
    q, qd = np.array([D(15.0), D(-45.0)]), np.array([0.0, D(100.0)])
    e, de, qdd = np.array([0.002, -0.001]), np.array([0.01, 0.02]), np.array([3.0, -1.0])
    afc.predict(_obs(q, qd, q + e, qd + de, qdd))
    s = 10.0 * e + de  # ε q̃ + q̃̇
    w = qdd + 77.5 * de + 1500.0 * e  # F̂ = 0 initially
    xi_f = np.outer(memberships(q[0], afc.q_centres), memberships(q[1], afc.q_centres))
    xi_g = np.outer(memberships(q[1], afc.q_centres), memberships(qd[1], afc.qd_centres))
    np.testing.assert_allclose(afc.theta_f[0] - f0[0], -DT * 1000.0 * s[0] * xi_f, atol=1e-12)  # (3.23)
    np.testing.assert_allclose(afc.theta_f[1] - f0[1], -DT * 2000.0 * s[1] * xi_f, atol=1e-12)
    np.testing.assert_allclose(afc.theta_g[0] - g0[0], DT * 0.5 * s[0] * w[0] * xi_g, atol=1e-12)
    d12 = DT * 0.2 * 0.5 * (s[0] * w[1] + s[1] * w[0]) * xi_g  # symmetric entry: mean of both gradients
    np.testing.assert_allclose(afc.theta_g[1] - g0[1], d12, atol=1e-12)
    np.testing.assert_allclose(afc.theta_g[2] - g0[2], DT * 0.1 * s[1] * w[1] * xi_g, atol=1e-12)
    assert np.count_nonzero(afc.theta_f - f0) == 2 * 4 and afc.n_updates == 1


def test_seed_literal_mode_estimates_g_and_uses_law_3_24() -> None:
    afc = _afc(estimate="G", gamma_f=0.0, gamma_g=(0.5, 0.2, 0.1))
    np.testing.assert_allclose(afc.theta_g[0], 1 / 1.5)  # Ĝ ≈ M⁻¹ starts at the inverse guess
    np.testing.assert_allclose(afc.theta_g[2], 1 / 0.15)
    g0 = afc.theta_g.copy()
    q, qd = np.array([D(15.0), D(-45.0)]), np.array([0.0, D(100.0)])
    e, de, qdd = np.array([0.002, -0.001]), np.array([0.01, 0.02]), np.array([3.0, -1.0])
    tau, _ = afc.predict(_obs(q, qd, q + e, qd + de, qdd))
    w = qdd + 77.5 * de + 1500.0 * e
    np.testing.assert_allclose(tau, np.diag([1.5, 0.15]) @ w, rtol=1e-5)  # τ = Ĝ⁻¹ w
    s, t = 10.0 * e + de, np.diag([1.5, 0.15]) @ w
    xi_g = np.outer(memberships(q[1], afc.q_centres), memberships(qd[1], afc.qd_centres))
    np.testing.assert_allclose(afc.theta_g[0] - g0[0], -DT * 0.5 * s[0] * t[0] * xi_g, atol=1e-12)  # (3.24)
    np.testing.assert_allclose(afc.theta_g[2] - g0[2], -DT * 0.1 * s[1] * t[1] * xi_g, atol=1e-12)
    _, ginv = afc.estimates(q[None], qd[None])
    fs, x = afc.fuzzy_systems(), np.array([q[1], qd[1]])
    mat = np.array([[fs["g11"](x), fs["g12"](x)], [fs["g12"](x), fs["g22"](x)]])
    np.testing.assert_allclose(ginv[0], np.linalg.inv(mat), rtol=1e-12)
    with pytest.raises(ValueError, match="estimate"):
        _afc(estimate="M")


def test_projection_keeps_ginv_positive_definite_and_theta_bounded() -> None:
    afc = _afc(gamma_f=1e6, gamma_g=(50.0, 50.0, 50.0), f_bound=100.0, ginv_eig_min=0.01, ginv_eig_max=5.0,
               freeze_on_saturation=False)
    rng = np.random.default_rng(1)
    for _ in range(3000):
        q, qd = rng.uniform(-1.5, 1.5, 2), rng.uniform(-5, 5, 2)
        afc.predict(_obs(q, qd, q + rng.normal(0, 0.3, 2), qd + rng.normal(0, 3, 2), rng.normal(0, 50, 2)))
    assert np.abs(afc.theta_f).max() <= 100.0 + 1e-12
    assert np.isclose(np.abs(afc.theta_f).max(), 100.0)  # the bound was active
    mats = np.stack([afc.theta_g[0], afc.theta_g[1], afc.theta_g[1], afc.theta_g[2]], -1).reshape(25, 2, 2)
    eig = np.linalg.eigvalsh(mats)
    assert eig.min() >= 0.01 - 1e-9 and eig.max() <= 5.0 + 1e-9
    _, ginv = afc.estimates(rng.uniform(-2, 2, (300, 2)), rng.uniform(-6, 6, (300, 2)))
    assert np.linalg.eigvalsh(ginv).min() >= 0.01 - 1e-9


def test_freeze_on_saturation_skips_the_update() -> None:
    afc = _afc()
    afc.predict(_obs([0, 0], [0, 0], [0.5, 0.5], [0, 0], [0, 0]))  # 1500·0.5·0.15 ≫ 15 N·m: clipped
    assert afc.n_updates == 0
    assert np.all(afc.theta_f == 0.0)


def test_warm_start_keeps_parameters_and_default_resets_them() -> None:
    ob = _obs([0.1, 0.2], [0.3, -0.4], [0.11, 0.19], [0.2, -0.3], [1.0, 1.0])
    for warm in (False, True):
        afc = _afc(warm_start=warm)
        init_f, init_g = afc.theta_f.copy(), afc.theta_g.copy()
        for _ in range(20):
            afc.predict(ob)
        learnt = afc.theta_f.copy()
        assert not np.array_equal(learnt, init_f)
        afc.reset()
        if warm:
            np.testing.assert_array_equal(afc.theta_f, learnt)
        else:
            np.testing.assert_array_equal(afc.theta_f, init_f)
            np.testing.assert_array_equal(afc.theta_g, init_g)


def test_episode_start_resets_first_unless_warm_start() -> None:
    ob = _obs([0.1, 0.2], [0.3, -0.4], [0.11, 0.19], [0.2, -0.3], [1.0, 1.0])
    fresh = _afc()
    u_fresh, _ = fresh.predict(ob)
    for warm in (False, True):
        afc = _afc(warm_start=warm)
        for _ in range(20):
            afc.predict(ob, episode_start=np.array([False]))
        assert not np.array_equal(afc.theta_f, fresh.theta_f)  # a false episode_start keeps learning
        u, _ = afc.predict(ob, episode_start=np.array([True]))
        if warm:
            assert not np.array_equal(afc.theta_f, fresh.theta_f)
        else:  # the same first step as a new controller's
            np.testing.assert_array_equal(u, u_fresh)
            np.testing.assert_array_equal(afc.theta_f, fresh.theta_f)
            np.testing.assert_array_equal(afc.theta_g, fresh.theta_g)


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"epsilon": 80.0}, "epsilon"),
        ({"epsilon": 0.0}, "epsilon"),
        ({"kp": [1500.0, -1.0]}, "kp"),
        ({"kv": [1.0, 2.0, 3.0]}, "kv"),
        ({"gamma_f": -1.0}, "gamma_f"),
        ({"gamma_g": (1.0, 1.0)}, "gamma_g"),
        ({"ginv0": (1.0, 1e-6)}, "ginv0"),
        ({"ginv_eig_max": 1e-4}, "ginv_eig_max"),
        ({"f_bound": float("nan")}, "f_bound"),
        ({"f0": 1e4}, "f0"),
        ({"q_centres": [0.0, 1.0, 0.5, 2.0, 3.0]}, "q_centres"),
        ({"a_design": 0.0}, "a_design"),
    ],
)
def test_bad_parameters_raise(kw: dict[str, object], match: str) -> None:
    with pytest.raises(ValueError, match=match):
        _afc(**kw)


def test_bad_construction_and_inputs_raise() -> None:
    with pytest.raises(ValueError, match="control_dt"):
        AdaptiveFuzzyCTC(LAYOUT, LOW, HIGH, 0.0)
    with pytest.raises(ValueError, match="qdd_ref"):
        AdaptiveFuzzyCTC({k: v for k, v in LAYOUT.items() if k != "qdd_ref"}, LOW, HIGH, DT)
    with pytest.raises(ValueError, match="2 entries"):
        AdaptiveFuzzyCTC({**LAYOUT, "q": slice(0, 3)}, LOW, HIGH, DT)
    with pytest.raises(TypeError, match="obs_layout"):
        AdaptiveFuzzyCTC([1, 2], LOW, HIGH, DT)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="action_low"):
        AdaptiveFuzzyCTC(LAYOUT, HIGH, LOW, DT)
    afc = _afc()
    with pytest.raises(ValueError, match="one observation"):
        afc.predict(np.zeros((4, 10)))  # a batch: the controller is stateful, one plant only
    twin = _afc()
    obs = np.linspace(-0.5, 0.5, 10)
    np.testing.assert_array_equal(afc.predict(obs[None, :])[0], twin.predict(obs)[0][None, :])  # (1, obs_dim)
    np.testing.assert_array_equal(afc.theta_g, twin.theta_g)  # both adapted once, identically
    with pytest.raises(ValueError, match="non-finite"):
        afc.predict(np.full(10, np.nan))
    with pytest.raises(ValueError, match="same shape"):
        afc.estimates(np.zeros((3, 2)), np.zeros((4, 2)))


def test_from_env_reads_bounds_and_control_dt_only() -> None:
    env = gym.make("DirectDrive2Track-v0")
    afc = AdaptiveFuzzyCTC.from_env(env, kp=1000.0)
    assert isinstance(afc, Policy)
    base: Any = env.unwrapped
    assert afc.control_dt == base.control_dt == 2.5e-3
    np.testing.assert_array_equal(afc.action_high, [150.0, 15.0])
    np.testing.assert_allclose(afc.ginv0, [1.5, 0.15])  # u_max / 100 rad/s², no model parameter
    np.testing.assert_array_equal(afc.kp, [1000.0, 1000.0])
    env.close()


@pytest.fixture(scope="module")
def paper_plant_run() -> tuple[AdaptiveFuzzyCTC, object]:
    env = gym.make("DirectDrive2Track-v0")  # realism="paper": quantised, differenced, Stribeck
    afc = AdaptiveFuzzyCTC.from_env(env)
    df = evaluate(afc, env, seeds=[0])
    env.close()
    return afc, df.iloc[0]


def test_tracks_the_paper_plant_with_l2_below_half_a_degree(paper_plant_run: tuple) -> None:
    _, row = paper_plant_run
    # measured 0.293° (seed: 0.4272°); the goal is ≤ 0.5°
    assert row["l2_deg"] <= 0.5
    assert row["peak_input_j1"] < 150.0 and row["peak_input_j2"] < 15.0
    assert not row["failed"] and row["steps"] == 4000


def test_parameters_stay_bounded_over_the_10_s_run(paper_plant_run: tuple) -> None:
    afc, _ = paper_plant_run
    assert afc.n_updates == 4000  # no saturation on this run
    assert np.isfinite(afc.theta_f).all() and np.abs(afc.theta_f).max() < 0.5 * afc.f_bound
    mats = np.stack([afc.theta_g[0], afc.theta_g[1], afc.theta_g[1], afc.theta_g[2]], -1).reshape(25, 2, 2)
    eig = np.linalg.eigvalsh(mats)
    assert eig.min() > afc.eig_min and eig.max() < 0.1 * afc.eig_max


@pytest.mark.slow
def test_parameters_stay_bounded_over_60_s() -> None:
    """The seed's boundedness claim over a run six times the paper's (measured: L2 0.321°, max |θ_f| 77.7)."""
    env = gym.make("DirectDrive2Track-v0", duration=60.0)
    afc = AdaptiveFuzzyCTC.from_env(env)
    row = evaluate(afc, env, seeds=[0]).iloc[0]
    env.close()
    assert row["l2_deg"] <= 0.5 and not row["failed"]
    assert np.abs(afc.theta_f).max() < 0.5 * afc.f_bound
    mats = np.stack([afc.theta_g[0], afc.theta_g[1], afc.theta_g[1], afc.theta_g[2]], -1).reshape(25, 2, 2)
    eig = np.linalg.eigvalsh(mats)
    assert eig.min() > afc.eig_min and eig.max() < 0.1 * afc.eig_max


def _old_memberships(x: np.ndarray, c: np.ndarray) -> np.ndarray:
    """AFC's own triangular partition before issue 12, kept verbatim as the reference."""
    xa = np.clip(np.asarray(x, dtype=np.float64), c[0], c[-1])
    k = np.clip(np.searchsorted(c, xa, side="right") - 1, 0, c.size - 2)
    frac = (xa - c[k]) / (c[k + 1] - c[k])
    mu = np.zeros((*xa.shape, c.size))
    np.put_along_axis(mu, k[..., None], (1.0 - frac)[..., None], axis=-1)
    np.put_along_axis(mu, (k + 1)[..., None], frac[..., None], axis=-1)
    return mu


def _old_segment(x: float, c: list[float]) -> tuple[int, float]:
    if x <= c[0]:
        return 0, 0.0
    if x >= c[-1]:
        return len(c) - 2, 1.0
    k = min(bisect.bisect_right(c, x) - 1, len(c) - 2)
    return k, (x - c[k]) / (c[k + 1] - c[k])


def test_partitions_through_agents_fuzzy_are_bit_identical_to_the_old_sets() -> None:
    afc = _afc()
    rng = np.random.default_rng(11)
    for c in (afc.q_centres, afc.qd_centres):
        x = np.concatenate([rng.uniform(-2.5 * c[-1], 2.5 * c[-1], 3000), c, np.nextafter(c, np.inf),
                            np.nextafter(c, -np.inf)])
        np.testing.assert_array_equal(memberships(x, c), _old_memberships(x, c))
        cl = c.tolist()
        assert [partition_segment(cl, v) for v in x.tolist()] == [_old_segment(v, cl) for v in x.tolist()]
    q, qd = rng.uniform(-1.5, 1.5, (50, 2)), rng.uniform(-4.0, 4.0, (50, 2))
    f_hat, _ = afc.estimates(q, qd)
    mu1, mu2 = _old_memberships(q[:, 0], afc.q_centres), _old_memberships(q[:, 1], afc.q_centres)
    np.testing.assert_array_equal(f_hat, np.einsum("...i,kij,...j->...k", mu1, afc.theta_f, mu2))

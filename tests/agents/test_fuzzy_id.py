"""Tests of the seed-001 fuzzy inverse-dynamics identification (agents.fuzzy_id)."""

from __future__ import annotations

import os
import zipfile
from pathlib import Path

import numpy as np
import pytest
import skfuzzy
from scipy.optimize import nnls

from agents.fuzzy import ClusterRuleBase, TrapezoidBank
from agents.fuzzy_id import (
    FitSettings,
    FuzzyInverseDynamics,
    butter_lowpass,
    central_differences,
    cluster_validity,
    fuzzy_c_means,
    nrmse,
    pi_index,
    prepare_identification_data,
    select_main_inputs,
    select_n_clusters,
    split_indices,
)
from agents.fuzzy_id.rules import MEMBERSHIP_FLOOR, normalized_rule_outputs, tune_weights_batch
from agents.fuzzy_id.structure import core_bounds, peak_masks
from fuzzy_envs.policy import DynamicsModel


# ----------------------------------------------------------------- the seed-004 arm, closed form
class TwoLinkArm:
    """Seed-004 direct-drive arm: M, Coriolis (Christoffel), gravity and viscous+Coulomb friction."""

    n_dof = 2

    def __init__(self, mass_scale: float = 1.0, friction: bool = True) -> None:
        self.k = mass_scale
        self.fr = friction

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        c2 = np.cos(q[..., 1])
        m11, m12 = 2.351 + 0.168 * c2, 0.102 + 0.084 * c2
        m22 = np.full_like(c2, 0.102)
        return self.k * np.stack([np.stack([m11, m12], -1), np.stack([m12, m22], -1)], -2)

    def coriolis(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        h = -0.084 * np.sin(q[..., 1])
        c1 = h * (2 * qd[..., 0] * qd[..., 1] + qd[..., 1] ** 2)
        return self.k * np.stack([c1, -h * qd[..., 0] ** 2], -1)

    def gravity(self, q: np.ndarray) -> np.ndarray:
        s12 = np.sin(q[..., 0] + q[..., 1])
        return self.k * 9.81 * np.stack([3.921 * np.sin(q[..., 0]) + 0.186 * s12, 0.186 * s12], -1)

    def friction(self, qd: np.ndarray) -> np.ndarray:
        if not self.fr:
            return np.zeros_like(qd)
        sg = np.tanh(qd / 0.01)
        return np.stack(
            [2.288 * qd[..., 0] + 8.049 * sg[..., 0], 0.186 * qd[..., 1] + 1.734 * sg[..., 1]], -1
        )

    def inverse_dynamics(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        mq = np.einsum("...ij,...j->...i", self.mass_matrix(q), qdd)
        return mq + self.coriolis(q, qd) + self.gravity(q) + self.friction(qd)


def multisine(n: int, dt: float = 1e-3, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    t = np.arange(n)[:, None, None] * dt
    h = np.arange(1, 5)[None, :]
    a = rng.uniform(0.2, 0.5, (2, 4)) / h
    w = np.pi * rng.uniform(0.1, 1.0, (2, 4)) * h
    ph = rng.uniform(0, 2 * np.pi, (2, 4))
    arg = w * t + ph
    return (a * np.sin(arg)).sum(-1), (a * w * np.cos(arg)).sum(-1), -(a * w**2 * np.sin(arg)).sum(-1)


FAST = FitSettings(m_grid=(1.5, 2.0), n_epochs=2000)


@pytest.fixture(scope="module")
def arm_data() -> tuple[np.ndarray, ...]:
    """Five 3-s multisine excitations (seeds 0-4) of the seed-004 arm at 1 kHz, exact states."""
    parts = [multisine(3000, seed=s) for s in range(5)]
    q, qd, qdd = (np.concatenate([p[i] for p in parts]) for i in range(3))
    return q, qd, qdd, TwoLinkArm().inverse_dynamics(q, qd, qdd)


@pytest.fixture(scope="module")
def fitted(arm_data: tuple[np.ndarray, ...]) -> FuzzyInverseDynamics:
    return FuzzyInverseDynamics.fit(*arm_data, settings=FAST)


# ---------------------------------------------------------------------------- preprocessing
def test_filter_and_central_differences_recover_acceleration() -> None:
    dt, w = 1e-3, 2 * np.pi * 2.0
    t = np.arange(4000) * dt
    noisy = 0.5 * np.sin(w * t) + np.random.default_rng(0).normal(0, 1e-4, t.size)
    _q, qd, qdd = central_differences(butter_lowpass(noisy, dt, 35.0), dt)
    inner = slice(200, -200)  # filtfilt edge transients
    assert np.max(np.abs(qdd[inner] + 0.5 * w**2 * np.sin(w * t[1:-1][inner]))) < 0.05 * 0.5 * w**2
    assert np.max(np.abs(qd[inner] - 0.5 * w * np.cos(w * t[1:-1][inner]))) < 0.01 * 0.5 * w
    data = prepare_identification_data(noisy[:, None], noisy[:, None], dt, wire_lengths=noisy[:, None])
    assert data.q.shape == data.tau.shape == data.wire_dd.shape == (t.size - 2, 1)


def test_split_is_deterministic_partition() -> None:
    a = split_indices(1000, seed=3, block_size=20)
    b = split_indices(1000, seed=3, block_size=20)
    assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))
    allidx = np.concatenate(a)
    assert np.array_equal(np.sort(allidx), np.arange(1000))
    assert [x.size for x in a] == [800, 100, 100]
    assert not np.array_equal(a[2], split_indices(1000, seed=4, block_size=20)[2])


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: butter_lowpass(np.zeros(100), 1e-3, 600.0), "cutoff_hz"),
        (lambda: butter_lowpass(np.zeros(100), -1.0, 30.0), "dt"),
        (lambda: split_indices(100, (0.5, 0.5, 0.5)), "fractions"),
        (lambda: fuzzy_c_means(np.zeros(10), 3, m=1.0), "m=1.0"),
        (lambda: fuzzy_c_means(np.zeros(10), 1), "n_clusters"),
        (lambda: FitSettings(m_grid=()), "m_grid"),
        (lambda: FitSettings(input_count="all"), "input_count"),
    ],
)
def test_bad_input_raises(call, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        call()


# ------------------------------------------------------------------------ clustering, eqs 6-7
def test_fcm_matches_skfuzzy() -> None:
    rng = np.random.default_rng(1)
    x = np.concatenate(
        [rng.normal(0, 1, (200, 2)), rng.normal(6, 1, (200, 2)), rng.normal([0, 8], 1, (200, 2))]
    )
    u0 = rng.random((3, x.shape[0]))
    u0 /= u0.sum(axis=0)
    ours = fuzzy_c_means(x, 3, 1.7, tol=1e-8, max_iter=500, init=u0)
    cntr, u, _, _, jm, p, _ = skfuzzy.cmeans(x.T, 3, 1.7, 1e-8, 500, init=u0.copy())
    assert ours.n_iter == p
    np.testing.assert_allclose(ours.centers, cntr, rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(ours.u, u, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(ours.objective, jm, rtol=1e-10)


@pytest.mark.parametrize("true_c", [3, 4])
def test_validity_index_picks_true_number_of_clusters(true_c: int) -> None:
    rng = np.random.default_rng(true_c)
    x = np.concatenate([rng.normal(10.0 * i, 0.5, 300) for i in range(true_c)])
    best, scores, fits = select_n_clusters(x, 2.0, (2, 7))
    assert best == true_c, scores
    assert scores[true_c] == pytest.approx(cluster_validity(x, fits[true_c].u, fits[true_c].centers, 2.0))


# ----------------------------------------------------------------------------- π index, eq 8
def test_pi_index_picks_true_inputs() -> None:
    rng = np.random.default_rng(0)
    x = rng.uniform(-1.0, 1.0, (6000, 5))
    y = 3.0 * x[:, 1] + 2.0 * x[:, 3] ** 3  # inputs 0, 2, 4 are irrelevant
    best, _, fits = select_n_clusters(y, 2.0, (5, 5))
    cores = core_bounds(x, peak_masks(fits[best].u, 0.8))
    pi = pi_index(x, cores)
    assert set(np.argsort(pi)[:2]) == {1, 3}, pi
    assert pi[[0, 2, 4]].min() > 1.5 * pi[[1, 3]].max()  # measured: 0.80-0.81 vs 0.022 and 0.50
    assert list(select_main_inputs(pi, min_inputs=2)) == [1, 3]
    assert list(select_main_inputs(pi)) == [1]  # the largest log-π gap isolates the dominant input


# --------------------------------------------------------------------------- rules, eqs 10-13
def test_trapezoid_and_rule_outputs() -> None:
    corners = np.array([[[-np.inf, -np.inf, 0.0, 1.0]], [[0.0, 1.0, 2.0, 3.0]]])
    mu = TrapezoidBank(corners)(np.array([[-5.0], [0.5], [1.5], [2.5], [9.0]]))
    np.testing.assert_allclose(mu[:, :, 0], [[1, 0], [0.5, 0.5], [0, 1], [0, 0.5], [0, 0]])
    ys = normalized_rule_outputs(np.array([[0.5]]), corners, np.array([2.0, 4.0]))
    np.testing.assert_allclose(ys, [[1.0, 2.0]])


def _old_normalized_rule_outputs(x: np.ndarray, corners: np.ndarray, y_rep: np.ndarray) -> np.ndarray:
    """The seed-001 code's own trapezoids and reasoning before issue 12, kept as the reference."""
    xe = np.asarray(x, dtype=np.float64)[..., None, :]
    a, b, c, d = (corners[..., k] for k in range(4))
    with np.errstate(divide="ignore", invalid="ignore"):
        s_l = np.where(np.isfinite(a), np.fmin(1.0 / (b - a), 1e300), 0.0)
        s_r = np.where(np.isfinite(d), np.fmin(1.0 / (d - c), 1e300), 0.0)
    b, c = np.where(s_l > 0.0, b, 0.0), np.where(s_r > 0.0, c, 0.0)
    mu = np.clip(np.minimum(1.0 + (xe - b) * s_l, 1.0 + (c - xe) * s_r), 0.0, 1.0)
    omega = np.prod(np.fmax(mu, MEMBERSHIP_FLOOR), axis=-1)
    return omega * y_rep / omega.sum(axis=-1, keepdims=True)


def test_rules_through_agents_fuzzy_equal_the_old_reasoning_to_the_last_bits(fitted: FuzzyInverseDynamics) -> None:
    """The antecedents are agents.fuzzy (ClusterRuleBase over a TrapezoidBank, the arithmetic of
    agents.fuzzy.Trapezoidal: (x − a)/(b − a) instead of the old 1 + (x − b)/(b − a)), so y* may move in
    the last bits; no rollout of the fingerprint set uses a fitted fuzzy model."""
    rng = np.random.default_rng(5)
    for mdl in fitted.models:
        x = rng.normal(0.0, 2.0, (3000, 6)) * np.r_[1.0, 1.0, 3.0, 3.0, 10.0, 10.0]
        new = mdl.rule_outputs(x)
        old = _old_normalized_rule_outputs(x[:, mdl.inputs], mdl.corners, mdl.y_rep)
        np.testing.assert_allclose(new, old, rtol=1e-13, atol=1e-13 * np.abs(mdl.y_rep).max())
        assert isinstance(mdl.rule_base, ClusterRuleBase) and mdl.rule_base.n_rules == mdl.n_rules


def test_batch_gradient_descent_reaches_nonnegative_least_squares() -> None:
    rng = np.random.default_rng(0)
    ys = rng.uniform(0.0, 0.5, (400, 4))
    y = ys @ np.array([1.5, 0.0, 0.7, 2.0]) + rng.normal(0, 0.01, 400)
    w, hist = tune_weights_batch(ys, y, learning_rate=1.0, n_epochs=20000, tol=0.0)
    w_ref, _ = nnls(ys, y)
    np.testing.assert_allclose(w, w_ref, atol=2e-3)
    assert np.all(np.diff(hist) <= 1e-15)  # PI never increases


# ---------------------------------------------------------------- the fitted model (2-DOF arm)
def test_fit_two_link_arm_validation_nrmse(fitted: FuzzyInverseDynamics, arm_data) -> None:
    assert isinstance(fitted, DynamicsModel)
    assert fitted.n_dof == 2 and fitted.n_outputs == 2
    print(f"validation NRMSE per joint: {fitted.validation_nrmse}")  # measured: see the final report
    assert np.all(fitted.validation_nrmse < 0.8)
    # A fresh excitation (another seed) is partly outside the identified ranges: weaker, but
    # still better than predicting the mean torque.
    q, qd, qdd = multisine(3000, seed=7)
    err = nrmse(TwoLinkArm().inverse_dynamics(q, qd, qdd), fitted.inverse_dynamics(q, qd, qdd))
    print(f"NRMSE on a fresh trajectory: {err}")
    assert np.all(err < 1.0)


def test_model_parts_shapes_and_consistency(fitted: FuzzyInverseDynamics, arm_data) -> None:
    q, qd, _, _ = arm_data
    zero = np.zeros_like(q[:5])
    assert fitted.mass_matrix(q[:5]).shape == (5, 2, 2)
    np.testing.assert_allclose(fitted.mass_matrix(q[:5]), np.swapaxes(fitted.mass_matrix(q[:5]), -1, -2))
    total = fitted.coriolis(q[:5], qd[:5]) + fitted.gravity(q[:5]) + fitted.friction(qd[:5])
    np.testing.assert_allclose(total, fitted.inverse_dynamics(q[:5], qd[:5], zero), atol=1e-12)
    assert fitted.inverse_dynamics(q[0], qd[0], zero[0]).shape == (2,)
    with pytest.raises(ValueError, match="n_dof=2"):
        fitted.inverse_dynamics(np.zeros(3), np.zeros(3), np.zeros(3))


def test_residual_mode_reduces_error_of_wrong_nominal(arm_data) -> None:
    q, qd, qdd, tau = arm_data
    wrong = TwoLinkArm(mass_scale=0.7, friction=False)
    model = FuzzyInverseDynamics.fit_residual(wrong, q, qd, qdd, tau, settings=FAST)
    qv, qdv, qddv = multisine(3000, seed=9)  # a fresh excitation
    truth = TwoLinkArm().inverse_dynamics(qv, qdv, qddv)
    e_nominal = nrmse(truth, wrong.inverse_dynamics(qv, qdv, qddv))
    e_residual = nrmse(truth, model.inverse_dynamics(qv, qdv, qddv))
    print(f"NRMSE nominal {e_nominal}, nominal + fuzzy residual {e_residual}")
    assert np.all(e_residual < 0.7 * e_nominal)
    np.testing.assert_allclose(
        model.mass_matrix(qv[:3]) - wrong.mass_matrix(qv[:3]),
        model._fd_mass(model.fuzzy_torque, qv[:3]),
    )


def test_online_adaptation_reduces_error(fitted: FuzzyInverseDynamics, arm_data, tmp_path: Path) -> None:
    path = fitted.save(tmp_path / "m.npz")
    model = FuzzyInverseDynamics.load(path)
    q, qd, qdd, tau = (a[:6000] for a in arm_data)
    tau = 1.2 * tau  # the plant changed (e.g. a payload): 20 % more torque everywhere
    before = nrmse(tau, model.inverse_dynamics(q, qd, qdd))
    errors = model.adapt(q, qd, qdd, tau, learning_rate=0.01)
    after = nrmse(tau, model.inverse_dynamics(q, qd, qdd))
    print(f"online adaptation: NRMSE {before} -> {after}")
    assert errors.shape == tau.shape
    assert np.all(after < before)
    np.testing.assert_array_equal(FuzzyInverseDynamics.load(path).models[0].weights, fitted.models[0].weights)
    with pytest.raises(ValueError, match="learning_rate"):
        model.adapt(q[:2], qd[:2], qdd[:2], tau[:2], learning_rate=2.0)


# ------------------------------------------------------------------------------- save / load
def test_save_load_round_trip(fitted: FuzzyInverseDynamics, tmp_path: Path) -> None:
    path = fitted.save(tmp_path / "fid.npz")
    loaded = FuzzyInverseDynamics.load(path, n_dof=2)
    q, qd, qdd = multisine(500, seed=5)
    np.testing.assert_array_equal(loaded.inverse_dynamics(q, qd, qdd), fitted.inverse_dynamics(q, qd, qdd))
    assert loaded.settings == fitted.settings
    assert loaded.summary["sha256"] == fitted.summary["sha256"]
    np.testing.assert_allclose(loaded.validation_nrmse, fitted.validation_nrmse)
    assert [p.name for p in tmp_path.iterdir()] == ["fid.npz"]  # no temp files left


def _rewrite(src: Path, dst: Path, edit) -> None:
    with np.load(src) as npz:
        arrays = {k: npz[k] for k in npz.files}
    edit(arrays)
    with open(dst, "wb") as fh:
        np.savez(fh, **arrays)


def _edit_header(key: str, value):
    import json

    def edit(arrays: dict) -> None:
        header = json.loads(arrays["header"].tobytes())
        header[key] = value
        arrays["header"] = np.frombuffer(json.dumps(header).encode(), dtype=np.uint8)

    return edit


def test_load_refuses_mismatched_or_corrupt_files(fitted: FuzzyInverseDynamics, tmp_path: Path) -> None:
    good = fitted.save(tmp_path / "good.npz")
    with pytest.raises(ValueError, match="n_dof=3 was expected"):
        FuzzyInverseDynamics.load(good, n_dof=3)
    bad = tmp_path / "bad.npz"
    _rewrite(good, bad, _edit_header("format_version", 99))
    with pytest.raises(ValueError, match="format version 99"):
        FuzzyInverseDynamics.load(bad)

    def tamper(arrays: dict) -> None:
        arrays["weights_0"] = arrays["weights_0"] + 1.0

    _rewrite(good, bad, tamper)
    with pytest.raises(ValueError, match="checksum"):
        FuzzyInverseDynamics.load(bad)
    bad.write_bytes(good.read_bytes()[: good.stat().st_size // 2])
    with pytest.raises(ValueError, match="not a readable"):
        FuzzyInverseDynamics.load(bad)
    bad.write_bytes(b"not a zip at all")
    with pytest.raises(ValueError):
        FuzzyInverseDynamics.load(bad)
    _rewrite(good, bad, lambda a: a.pop("header"))
    with pytest.raises(ValueError, match="header"):
        FuzzyInverseDynamics.load(bad)


def test_residual_file_needs_nominal(arm_data, tmp_path: Path) -> None:
    q, qd, qdd, tau = (a[:3000] for a in arm_data)
    nominal = TwoLinkArm(0.8, friction=False)
    settings = FitSettings(m_grid=(2.0,), n_clusters=4, max_inputs=2, n_epochs=200)
    model = FuzzyInverseDynamics.fit_residual(nominal, q, qd, qdd, tau, settings=settings)
    path = model.save(tmp_path / "res.npz")
    with pytest.raises(ValueError, match="nominal_model"):
        FuzzyInverseDynamics.load(path)
    loaded = FuzzyInverseDynamics.load(path, nominal_model=nominal)
    np.testing.assert_array_equal(
        loaded.inverse_dynamics(q[:50], qd[:50], qdd[:50]), model.inverse_dynamics(q[:50], qd[:50], qdd[:50])
    )
    with pytest.raises(ValueError, match="inverse_dynamics"):
        FuzzyInverseDynamics.fit_residual(object(), q, qd, qdd, tau)


def test_failed_write_leaves_nothing_half_written(
    fitted: FuzzyInverseDynamics, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    target = tmp_path / "model.npz"
    fitted.save(target)
    before = target.read_bytes()

    def broken_savez(fh, **arrays) -> None:
        fh.write(b"PK\x03\x04partial")
        raise OSError("disk full")

    monkeypatch.setattr(np, "savez", broken_savez)
    with pytest.raises(OSError, match="disk full"):
        fitted.save(target)
    with pytest.raises(OSError):
        fitted.save(tmp_path / "new.npz")
    assert target.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["model.npz"]
    assert zipfile.is_zipfile(target) and os.path.getsize(target) == len(before)

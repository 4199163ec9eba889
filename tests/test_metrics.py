"""Metrics on signals whose values are known in closed form."""

from __future__ import annotations

import numpy as np
import pytest

from fuzzy_envs import metrics


def test_constant_error_metrics() -> None:
    t = np.arange(0, 10.0 + 1e-9, 1e-3)
    e = np.column_stack([np.full_like(t, 0.01), np.full_like(t, -0.02)])
    np.testing.assert_allclose(metrics.rms_error(t, e, 2.0), [0.01, 0.02])
    np.testing.assert_allclose(metrics.max_abs_error(t, e, 2.0), [0.01, 0.02])
    np.testing.assert_allclose(metrics.l2_norm(t, e), [0.01 * np.sqrt(10), 0.02 * np.sqrt(10)], rtol=1e-9)
    # 8001 samples at 1 ms in [2, 10] s
    expected = [0.01 * np.sqrt(8001), 0.02 * np.sqrt(8001)]
    np.testing.assert_allclose(metrics.paper002_norm(t, e, 2.0), expected, rtol=1e-6)
    total, per = metrics.paper004_l2(t, e, 0.0)
    np.testing.assert_allclose(per, np.degrees([0.01, 0.02]), rtol=1e-9)
    assert total == pytest.approx(np.degrees(np.sqrt(0.01**2 + 0.02**2)))


def test_paper002_norm_resamples_coarse_signals() -> None:
    t_fine = np.arange(0, 4 + 1e-9, 1e-3)
    t_coarse = np.arange(0, 4 + 1e-9, 2.5e-3)
    f = lambda t: np.column_stack([0.1 * t, np.sin(t)])  # noqa: E731
    a = metrics.paper002_norm(t_fine, f(t_fine), 2.0)
    b = metrics.paper002_norm(t_coarse, f(t_coarse), 2.0)
    np.testing.assert_allclose(a, b, rtol=1e-3)


def test_settling_overshoot_effort_saturation() -> None:
    t = np.linspace(0, 5, 5001)
    e = np.column_stack([0.2 * np.exp(-2 * t), np.where(t < 1, 0.5, 0.0)])
    ts = metrics.settling_time(t, e, 0.01)
    assert ts[0] == pytest.approx(np.log(20) / 2, abs=2e-3)
    assert ts[1] == pytest.approx(1.0, abs=2e-3)
    q = np.column_stack([1 - np.exp(-t) * np.cos(3 * t), np.minimum(t, 1.0)])
    ov = metrics.overshoot(q, np.zeros(2), np.ones(2))
    assert ov[0] == pytest.approx(100 * np.max(-np.exp(-t) * np.cos(3 * t)), rel=1e-6)
    assert ov[1] == pytest.approx(0.0)
    u = np.column_stack([np.full_like(t, 2.0), np.zeros_like(t)])
    np.testing.assert_allclose(metrics.control_effort(t, u), [4.0 * 5.0, 0.0], rtol=2e-3)
    sat = np.column_stack([t > 4, t > 10])
    np.testing.assert_allclose(metrics.saturated_fraction(sat), [np.mean(t > 4), 0.0])


def test_input_variation_of_known_signals() -> None:
    span = np.array([300.0, 120.0])  # ±150 / ±60 N·m
    flat = np.column_stack([np.full(50, 20.0), np.full(50, -5.0)])
    np.testing.assert_array_equal(metrics.input_variation(flat, span), [0.0, 0.0])
    bang = np.column_stack([np.where(np.arange(51) % 2, 150.0, -150.0), np.where(np.arange(51) % 2, -60.0, 60.0)])
    np.testing.assert_allclose(metrics.input_variation(bang, span), [1.0, 1.0])  # a full swing every period
    ramp = np.column_stack([np.linspace(-150.0, 150.0, 11), np.linspace(60.0, -60.0, 11)])
    np.testing.assert_allclose(metrics.input_variation(ramp, span), [0.1, 0.1])  # across the range in 10 periods
    assert np.isnan(metrics.input_variation(flat[:1], span)).all()
    with pytest.raises(ValueError, match="one range per input"):
        metrics.input_variation(flat, span[:1])
    with pytest.raises(ValueError, match=r"input_range must be finite and > 0.*-1\.0"):
        metrics.input_variation(flat, np.array([300.0, -1.0]))


def test_steady_state_error_uses_the_last_window() -> None:
    t = np.arange(0, 2.0 + 1e-9, 1e-3)
    e = np.column_stack([np.where(t > 1.8, 0.001, 1.0), -np.ones_like(t)])
    np.testing.assert_allclose(metrics.steady_state_error(t, e, 0.2), [0.001, 1.0], rtol=0.01)


def test_cartesian_metrics() -> None:
    t = np.arange(0, 1.4 + 1e-9, 0.02)
    err = np.where(t < 0.5, 0.01, 1e-4)
    m = metrics.cartesian_metrics(t, err, t_stop=1.0)
    assert m["e_max"] == pytest.approx(0.01)
    assert m["e_ss"] == pytest.approx(1e-4)
    assert m["time_to_tol"] == pytest.approx(0.5, abs=0.021)


def test_deprecated_seed_names_still_work_and_warn() -> None:
    import pytest

    from fuzzy_envs.tasks.cartesian import paper000_path, seed000_path

    t = np.linspace(0.0, 3.0, 3001)
    e = np.stack([0.01 * np.sin(t), 0.02 * np.cos(t)], axis=1)
    with pytest.warns(DeprecationWarning, match="paper002_norm"):
        np.testing.assert_array_equal(metrics.seed002_norm(t, e, 2.0), metrics.paper002_norm(t, e, 2.0))
    with pytest.warns(DeprecationWarning, match="paper004_l2"):
        assert metrics.seed004_l2(t, e)[0] == metrics.paper004_l2(t, e)[0]
    with pytest.warns(DeprecationWarning, match="paper000_path"):
        assert seed000_path("arm7", "line").duration == paper000_path("arm7", "line").duration

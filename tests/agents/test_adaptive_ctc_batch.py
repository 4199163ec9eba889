"""The batched AFC (agents.adaptive_ctc.batch): N rows equal, bit for bit, N per-plant controllers fed the same
observations, through adaptation, saturation freezes, eigenvalue projections and resets at different times."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from agents.adaptive_ctc import AdaptiveFuzzyCTC
from agents.adaptive_ctc.batch import AdaptiveFuzzyCTCBatch

LAYOUT = {
    "q": slice(0, 2), "qd": slice(2, 4), "q_ref": slice(4, 6), "qd_ref": slice(6, 8), "qdd_ref": slice(8, 10)
}  # fmt: skip
LOW, HIGH, DT = np.array([-150.0, -15.0]), np.array([150.0, 15.0]), 2.5e-3


def _observations(rng: np.random.Generator, n_envs: int, steps: int, spread: float) -> np.ndarray:
    """Random joint states over the partitions' range (and past it), tracking errors of ``spread`` rad."""
    q = rng.uniform(-1.5, 1.5, (steps, n_envs, 2))
    qd = rng.uniform(-5.0, 5.0, (steps, n_envs, 2))
    q_ref = q + rng.normal(0, spread, (steps, n_envs, 2))
    qd_ref = qd + rng.normal(0, 10 * spread, (steps, n_envs, 2))
    qdd_ref = rng.normal(0, 50, (steps, n_envs, 2))
    return np.concatenate([q, qd, q_ref, qd_ref, qdd_ref], axis=-1).astype(np.float32)


CASES = [
    ({}, 0.02),
    ({"freeze_on_saturation": False, "gamma_f": 1e6, "gamma_g": (50.0, 50.0, 50.0), "f_bound": 100.0,
      "ginv_eig_min": 0.01, "ginv_eig_max": 5.0}, 0.3),  # the bounds and the projection are active
    ({"estimate": "G"}, 0.05),
    ({"warm_start": True}, 0.02),
]  # fmt: skip


@pytest.mark.parametrize(("kwargs", "spread"), CASES, ids=["default", "projection", "estimate_G", "warm_start"])
def test_batch_rows_equal_per_plant_controllers_bit_for_bit(kwargs: dict[str, Any], spread: float) -> None:
    n_envs, steps = 5, 600
    obs = _observations(np.random.default_rng(4), n_envs, steps, spread)
    singles = [AdaptiveFuzzyCTC(LAYOUT, LOW, HIGH, DT, **kwargs) for _ in range(n_envs)]
    batch = singles[0].batch(n_envs)
    assert isinstance(batch, AdaptiveFuzzyCTCBatch)
    ends = {50: [1], 200: [0, 4], 201: [4], 444: [0, 1, 2, 3, 4]}
    for k in range(steps):
        for i in ends.get(k, []):
            singles[i].reset()
        if k in ends:
            batch.reset(ends[k])
        u_batch, _ = batch.predict(obs[k])
        u_single = np.stack([s.predict(obs[k, i])[0] for i, s in enumerate(singles)])
        assert u_batch.dtype == u_single.dtype == np.float32
        np.testing.assert_array_equal(u_batch, u_single, err_msg=f"step {k}")
    for i, s in enumerate(singles):
        np.testing.assert_array_equal(batch.theta_f[i], s.theta_f)
        np.testing.assert_array_equal(batch.theta_g[i], s.theta_g)
        assert batch.n_updates[i] == s.n_updates
    assert 0 < batch.n_updates.min()  # every row adapted
    if kwargs.get("f_bound") == 100.0:
        assert np.isclose(np.abs(batch.theta_f).max(), 100.0)  # the θ_f bound was active
        mats = np.stack([batch.theta_g[:, 0], batch.theta_g[:, 1], batch.theta_g[:, 1], batch.theta_g[:, 2]], -1)
        eig = np.linalg.eigvalsh(mats.reshape(-1, 2, 2))
        assert math.isclose(eig.min(), 0.01, rel_tol=1e-6) or math.isclose(eig.max(), 5.0, rel_tol=1e-6)


def test_episode_start_resets_the_rows_it_marks() -> None:
    obs = _observations(np.random.default_rng(5), 3, 40, 0.05)
    batch = AdaptiveFuzzyCTC(LAYOUT, LOW, HIGH, DT).batch(3)
    fresh = AdaptiveFuzzyCTC(LAYOUT, LOW, HIGH, DT)
    for k in range(30):
        batch.predict(obs[k])
    u, _ = batch.predict(obs[30], episode_start=np.array([False, False, True]))
    np.testing.assert_array_equal(u[2], fresh.predict(obs[30, 2])[0])
    np.testing.assert_array_equal(batch.theta_f[2], fresh.theta_f)
    assert batch.n_updates.tolist()[2] == fresh.n_updates and batch.n_updates[0] > 1


def test_bad_batch_inputs_raise_naming_the_value() -> None:
    afc = AdaptiveFuzzyCTC(LAYOUT, LOW, HIGH, DT)
    with pytest.raises(ValueError, match="num_envs must be an integer >= 1, got -1"):
        afc.batch(-1)
    batch = afc.batch(2)
    with pytest.raises(ValueError, match=r"observation shape \(2, 4\) must be \(2, >= 10\)"):
        batch.predict(np.zeros((2, 4)))
    bad = np.zeros((2, 10))
    bad[0, 8] = np.inf
    with pytest.raises(ValueError, match=r"observation\[0, 8\] = inf is not finite"):
        batch.predict(bad)
    huge = np.zeros((2, 10))
    huge[1, 4] = 1e306
    with pytest.raises(ValueError, match="row 1: torque"):
        batch.predict(huge)
    np.testing.assert_array_equal(batch.n_updates, 0)  # nothing adapted before the refusal
    with pytest.raises(ValueError, match=r"env indices \[5\] outside 0..1"):
        batch.reset([5])

"""Pseudo-inverse and DLS resolved-rate baselines (seed 000's conventional comparison)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import fuzzy_envs  # noqa: F401  (registers the env ids)
from baselines.ik import DampedLeastSquaresIK, PseudoInverseIK
from fuzzy_envs.robots.dh import arm7, planar2r_kin, planar4r_kin


@pytest.mark.parametrize("cls", [PseudoInverseIK, DampedLeastSquaresIK])
def test_step_formulas(cls) -> None:
    dh = arm7()
    ik = cls(dh)
    q, dx = np.full(7, 0.3), np.array([0.01, -0.02, 0.005])
    jac = dh.jacobian(q)
    expected = (
        np.linalg.pinv(jac) @ dx
        if cls is PseudoInverseIK
        else jac.T @ np.linalg.solve(jac @ jac.T + 0.05**2 * np.eye(3), dx)
    )
    np.testing.assert_allclose(ik.step(q, dx), expected, atol=1e-12)
    if cls is PseudoInverseIK:
        np.testing.assert_allclose(jac @ ik.step(q, dx), dx, atol=1e-12)  # exact in one step


@pytest.mark.parametrize("cls", [PseudoInverseIK, DampedLeastSquaresIK])
@pytest.mark.parametrize(
    ("dh", "q0", "target"), [(planar4r_kin(), np.full(4, 0.2), (0.0, 1.0)), (arm7(), np.zeros(7), (0.5, -0.4, 0.2))]
)
def test_closed_loop_reach(cls, dh, q0, target) -> None:
    ik, q, target = cls(dh), q0.copy(), np.asarray(target)
    for _ in range(100):
        q = q + ik.step(q, target - dh.forward_kinematics(q))
    assert np.linalg.norm(target - dh.forward_kinematics(q)) < 1e-4


def test_bad_inputs() -> None:
    with pytest.raises(ValueError, match="NaN target"):
        PseudoInverseIK(planar2r_kin()).step([0.1, 0.2], [np.nan, 0.0])
    with pytest.raises(ValueError, match="damping"):
        DampedLeastSquaresIK(planar2r_kin(), damping=-1.0)
    with pytest.raises(ValueError, match="obs_layout"):
        PseudoInverseIK(planar2r_kin()).predict(np.zeros(6))


def test_predict_contract() -> None:
    dh = planar2r_kin()
    layout = {"q": slice(0, 2), "ee_pos": slice(2, 4), "ee_ref": slice(4, 6)}
    ik = DampedLeastSquaresIK(dh, obs_layout=layout, action_low=-0.1, action_high=0.1)
    q = np.array([0.3, 0.5])
    dq, state = ik.predict(np.concatenate([q, dh.forward_kinematics(q), [0.0, 1.2]]))
    assert state is None and dq.shape == (2,) and np.all(np.abs(dq) <= 0.1)
    ik.reset()


def test_batch_is_one_resolved_rate_step_per_row() -> None:
    """Stateless, so a batch (N, obs_dim) is allowed: each row equals its own single predict."""
    env = gym.make("Planar4Reach-v0")
    obs, _ = env.reset(seed=0)
    rng = np.random.default_rng(1)
    rows = np.stack([obs + rng.normal(0.0, 0.05, obs.shape).astype(obs.dtype) for _ in range(4)])
    for cls in (PseudoInverseIK, DampedLeastSquaresIK):
        policy = cls.from_env(env)
        batch, _ = policy.predict(rows)
        assert batch.shape == (4, 4) and batch.dtype == np.float64
        for row, out in zip(rows, batch, strict=True):
            np.testing.assert_array_equal(out, policy.predict(row)[0])
    env.close()

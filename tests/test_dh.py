"""DH kinematics: FK/Jacobian against finite differences and the seed-000 arm facts (SPEC §1)."""

from __future__ import annotations

import numpy as np
import pytest

from fuzzy_envs.robots.dh import DHTable, arm7, planar2r_kin, planar4r_kin

ARMS = [planar2r_kin(), planar4r_kin(), arm7()]


@pytest.mark.parametrize("dh", ARMS, ids=lambda d: d.name)
def test_jacobian_matches_finite_differences(dh: DHTable) -> None:
    rng = np.random.default_rng(3)
    for q in rng.uniform(-np.pi, np.pi, size=(5, dh.n_joints)):
        h = 1e-6
        num = np.stack(
            [
                (dh.forward_kinematics(q + h * e) - dh.forward_kinematics(q - h * e)) / (2 * h)
                for e in np.eye(dh.n_joints)
            ],
            axis=1,
        )
        np.testing.assert_allclose(dh.jacobian(q), num, atol=1e-8)
        p, jac = dh.position_and_jacobian(q)  # scalar fast path agrees with the matrix chain
        np.testing.assert_allclose(p, dh.forward_kinematics(q), atol=1e-14)
        np.testing.assert_allclose(jac, dh.jacobian(q), atol=1e-14)


@pytest.mark.parametrize("dh", ARMS, ids=lambda d: d.name)
def test_batched_kinematics_and_rotation(dh: DHTable) -> None:
    q = np.random.default_rng(4).uniform(-1, 1, size=(2, 3, dh.n_joints))
    pose = dh.forward_kinematics(q, full_pose=True)
    assert pose.shape == (2, 3, 4, 4)
    rot = pose[..., :3, :3]
    np.testing.assert_allclose(rot @ np.swapaxes(rot, -1, -2), np.broadcast_to(np.eye(3), rot.shape), atol=1e-12)
    assert dh.jacobian(q).shape == (2, 3, dh.task_dim, dh.n_joints)
    np.testing.assert_allclose(dh.forward_kinematics(q)[1, 2], dh.forward_kinematics(q[1, 2]))


def test_planar_arms() -> None:
    a2, a4 = planar2r_kin(), planar4r_kin()
    assert a2.task_dim == a4.task_dim == 2 and a2.jacobian([0.1, 0.2]).shape == (2, 2)
    np.testing.assert_allclose(a2.forward_kinematics([0.0, 0.0]), [1.5, 0.0])
    np.testing.assert_allclose(a2.forward_kinematics([np.pi / 2, 0.0]), [0.0, 1.5], atol=1e-15)
    np.testing.assert_allclose(a4.forward_kinematics(np.zeros(4)), [1.5, 0.0])
    q1, q2 = 0.3, 0.7  # closed form of the 2R arm
    x = 0.75 * np.cos(q1) + 0.75 * np.cos(q1 + q2)
    y = 0.75 * np.sin(q1) + 0.75 * np.sin(q1 + q2)
    np.testing.assert_allclose(a2.forward_kinematics([q1, q2]), [x, y])


def test_arm7_facts() -> None:
    dh = arm7()
    assert dh.n_joints == 7 and dh.task_dim == 3 and dh.twists_are_right_angles()
    np.testing.assert_allclose(dh.forward_kinematics(np.zeros(7)), [0.2, -0.6, 0.6], atol=1e-12)
    assert np.linalg.svd(dh.jacobian(np.zeros(7)), compute_uv=False).min() > 0.2  # not singular at home
    # (0.7, -0.35, -0.15) m is reachable inside the joint limits (DLS from deterministic starts)
    target, lo, hi = np.array([0.7, -0.35, -0.15]), np.array(dh.q_min), np.array(dh.q_max)
    rng = np.random.default_rng(0)
    best = np.inf
    for q in rng.uniform(lo, hi, size=(20, 7)):
        for _ in range(200):
            p, jac = dh.position_and_jacobian(q)
            q = np.clip(q + jac.T @ np.linalg.solve(jac @ jac.T + 1e-3 * np.eye(3), target - p), lo, hi)
        best = min(best, float(np.linalg.norm(target - dh.forward_kinematics(q))))
        if best < 1e-9:
            break
    assert best < 1e-9


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"a": (1.0, 1.0), "alpha": (0.0,), "d": (0.0, 0.0)}, "alpha has 1 entries"),
        ({"a": (1.0, np.nan), "alpha": (0.0, 0.0), "d": (0.0, 0.0)}, "NaN"),
        ({"a": (), "alpha": (), "d": ()}, "at least one joint"),
        ({"a": (1.0,), "alpha": (0.0,), "d": (0.0,), "q_min": (1.0,), "q_max": (0.0,)}, "q_min >= q_max"),
    ],
)
def test_bad_tables_raise(kwargs: dict, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        DHTable(**kwargs)


def test_bad_q_raises() -> None:
    dh = planar2r_kin()
    with pytest.raises(ValueError, match="expected"):
        dh.forward_kinematics([0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="NaN"):
        dh.jacobian([0.0, np.nan])

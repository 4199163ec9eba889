"""DH table → RobotSpec → URDF/PyBullet and RigidBodyModel agree with the DH kinematics (seed 000 arms)."""

from __future__ import annotations

import numpy as np
import pytest

from fuzzy_envs.robots import analytic_model
from fuzzy_envs.robots.dh import DHTable, arm7, planar2r_kin, planar4r_kin
from fuzzy_envs.robots.dh_spec import dh_to_spec, matrix_to_rpy
from fuzzy_envs.robots.dynamics import RigidBodyModel, rpy_matrix
from fuzzy_envs.robots.urdf import robot_urdf
from fuzzy_envs.sim import Simulation

ARMS = [planar2r_kin, planar4r_kin, arm7]


@pytest.fixture(params=ARMS, ids=lambda f: f.__name__)
def arm(request: pytest.FixtureRequest):
    table = request.param()
    spec = dh_to_spec(table)
    sim = Simulation(1e-3, gravity=spec.gravity)
    sim.load_robot(spec)
    yield table, spec, sim
    sim.close()


def _random_q(table: DHTable, rng: np.random.Generator, k: int) -> np.ndarray:
    return rng.uniform(np.asarray(table.q_min), np.asarray(table.q_max), (k, table.n_joints))


def test_pybullet_tool_point_and_link_frames_equal_dh_fk(arm) -> None:
    table, spec, sim = arm
    rng = np.random.default_rng(0)
    for q in _random_q(table, rng, 8):
        sim.reset_state(q, np.zeros_like(q))
        frames = table.link_transforms(q)
        tool = sim.link_position(table.n_joints - 1, spec.tool_offset)
        np.testing.assert_allclose(tool, frames[-1, :3, 3], atol=1e-6)
        # the PyBullet frame of link i sits at DH frame i-1's origin, its z on joint i's axis
        for i in range(table.n_joints):
            origin = sim.link_position(i)
            np.testing.assert_allclose(origin, frames[i, :3, 3], atol=1e-6)
            axis_tip = sim.link_position(i, (0.0, 0.0, 1.0)) - origin
            np.testing.assert_allclose(axis_tip, frames[i, :3, 2], atol=1e-6)


def test_jacobian_matches_pybullet_finite_differences(arm) -> None:
    table, spec, sim = arm
    q = _random_q(table, np.random.default_rng(1), 1)[0]
    jac = table.jacobian(q)
    eps = 1e-3  # central differences: truncation O(eps²) ≈ 1e-6 m, PyBullet position noise ≈ 5e-8 m
    num = np.zeros_like(jac)
    for j in range(table.n_joints):
        for sign in (1.0, -1.0):
            dq = np.zeros(table.n_joints)
            dq[j] = sign * eps
            sim.reset_state(q + dq, np.zeros_like(q))
            num[:, j] += sign * sim.link_position(table.n_joints - 1, spec.tool_offset)[: table.task_dim]
    np.testing.assert_allclose(num / (2 * eps), jac, atol=1e-4)


def test_analytic_model_matches_pybullet_mass_matrix_and_inverse_dynamics(arm) -> None:
    table, spec, sim = arm
    model = analytic_model(spec)
    rng = np.random.default_rng(2)
    for q in _random_q(table, rng, 4):
        qd, qdd = rng.normal(size=(2, table.n_joints))
        m_pb = sim.mass_matrix(q)
        np.testing.assert_allclose(model.mass_matrix(q), m_pb, rtol=1e-6, atol=1e-9 * np.abs(m_pb).max())
        tau = sim.inverse_dynamics(q, qd, qdd)
        np.testing.assert_allclose(model.inverse_dynamics(q, qd, qdd), tau, rtol=1e-6, atol=1e-8)
    assert np.all(np.linalg.eigvalsh(model.mass_matrix(np.zeros(table.n_joints))) > 0)


def test_masses_are_plausible_and_urdf_keeps_the_tensors() -> None:
    for make in ARMS:
        spec = dh_to_spec(make())
        for link in spec.links:
            eig = np.sort(np.linalg.eigvalsh(link.inertial.tensor))
            assert eig[0] > 0 and eig[0] + eig[1] >= eig[2]  # triangle inequality: PyBullet keeps it
        total = sum(lk.inertial.mass for lk in spec.links)
        assert 5.0 < total < 20.0
        assert "<inertia" in robot_urdf(spec)
    # 0.75 m links: 1 kg drive + 4 kg/m · 0.75 m
    assert [lk.inertial.mass for lk in dh_to_spec(planar2r_kin()).links] == pytest.approx([4.0, 4.0])
    assert isinstance(analytic_model(dh_to_spec(arm7())), RigidBodyModel)


@pytest.mark.parametrize("rpy", [(0.3, -0.2, 1.1), (0.0, np.pi / 2, 0.4), (1.0, -np.pi / 2, -2.0), (np.pi, 0, 0)])
def test_matrix_to_rpy_roundtrip_including_gimbal_lock(rpy: tuple[float, float, float]) -> None:
    rot = rpy_matrix(rpy)
    np.testing.assert_allclose(rpy_matrix(matrix_to_rpy(rot)), rot, atol=1e-12)


def test_bad_input_raises() -> None:
    with pytest.raises(TypeError, match="DHTable"):
        dh_to_spec("arm7")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="linear_density must be a finite number > 0"):
        dh_to_spec(arm7(), linear_density=-1.0)
    with pytest.raises(ValueError, match="rotation matrix"):
        matrix_to_rpy(np.ones((3, 3)))


def test_arm_simulates_dynamically_under_gravity() -> None:
    """With gravity on and zero torque the arm falls like the analytic forward dynamics predicts."""
    table = arm7()
    spec = dh_to_spec(table)
    model = RigidBodyModel(spec)
    with Simulation(1e-3, gravity=spec.gravity) as sim:
        sim.load_robot(spec)
        q0 = np.full(7, 0.2)
        sim.reset_state(q0, np.zeros(7))
        sim.step(np.zeros(7))
        _, qd = sim.joint_state()
    qdd = model.forward_dynamics(q0, np.zeros(7), np.zeros(7))
    np.testing.assert_allclose(qd / 1e-3, qdd, rtol=1e-3, atol=1e-3)
    assert np.abs(qdd).max() > 1.0

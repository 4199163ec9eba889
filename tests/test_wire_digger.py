"""The wire digger (seed 001): plant = analytic model, wire Jacobian, force closure, tension distribution."""

from __future__ import annotations

import numpy as np
import pytest

from fuzzy_envs.robots import RigidBodyModel
from fuzzy_envs.robots.wire_digger import (
    TOOL_OFFSET,
    WIRES,
    WireDiggerKinematics,
    WireDiggerModel,
    arm_plane_ik,
    distribute_tensions,
    wire_digger_spec,
    wire_torque_map,
)
from fuzzy_envs.sim import Simulation


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)) / max(1e-12, np.max(np.abs(b))))


def _random_states(n: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    spec = wire_digger_spec()
    lo = np.array([j.lower for j in spec.joints])
    hi = np.array([j.upper for j in spec.joints])
    return rng.uniform(lo, hi, (n, 4)), rng.normal(0, 2, (n, 4)), rng.normal(0, 5, (n, 4))


@pytest.mark.parametrize("payload", [0.0, 0.3])
def test_pybullet_matches_analytic_model(payload: float) -> None:
    spec = wire_digger_spec(payload)
    model = WireDiggerModel(spec, include_friction=False)
    batch = RigidBodyModel(spec, include_friction=False)
    q, qd, qdd = _random_states(10, seed=42)
    with Simulation(1e-3, gravity=spec.gravity) as sim:
        sim.load_robot(spec)
        for i in range(10):
            m_pb = sim.mass_matrix(q[i])
            tau_pb = sim.inverse_dynamics(q[i], qd[i], qdd[i])
            assert _rel(model.mass_matrix(q[i]), m_pb) < 1e-6
            assert _rel(model.inverse_dynamics(q[i], qd[i], qdd[i]), tau_pb) < 1e-6  # scalar fast path
            assert _rel(batch.inverse_dynamics(q[i : i + 1], qd[i : i + 1], qdd[i : i + 1])[0], tau_pb) < 1e-6
            sim.reset_state(q[i], qd[i])
            tip_pb = sim.link_position(3, TOOL_OFFSET)  # PyBullet's link state is float32-accurate
            np.testing.assert_allclose(model.kin.tip_position(q[i]), tip_pb, atol=1e-7)


def test_fast_kinematics_match_general_chain_and_finite_differences() -> None:
    kin = WireDiggerKinematics(wire_digger_spec())
    q, _, _ = _random_states(20, seed=1)
    tip, jac = kin.tip_jacobian(q)
    np.testing.assert_allclose(tip, kin.point(q, 3, TOOL_OFFSET), atol=1e-12)
    np.testing.assert_allclose(jac, kin.point_jacobian(q, 3, TOOL_OFFSET), atol=1e-12)
    lengths, jw = kin.wire_state(q)
    eps = 1e-6
    fd = np.stack(
        [(kin.wire_state(q + eps * e)[0] - kin.wire_state(q - eps * e)[0]) / (2 * eps) for e in np.eye(4)], axis=-1
    )
    np.testing.assert_allclose(jw, fd, atol=1e-8)
    # general-chain lengths: sum of segment lengths between the world points
    general = np.stack(
        [
            sum(
                np.linalg.norm(kin.point(q, lb, pb) - kin.point(q, la, pa), axis=-1)
                for (la, pa), (lb, pb) in zip(w.points[:-1], w.points[1:], strict=False)
            )
            for w in WIRES
        ],
        axis=-1,
    )
    np.testing.assert_allclose(lengths, general, atol=1e-12)
    for i in range(5):  # the one-state hot path equals the batch
        l1, j1 = kin.wire_state(q[i])
        np.testing.assert_allclose(l1, lengths[i], atol=1e-14)
        np.testing.assert_allclose(j1, jw[i], atol=1e-14)
    assert np.all(jw[..., :2] == 0.0)  # wires ride on link 2 and beyond: no load on q1, q2


def test_force_closure_over_the_joint_ranges() -> None:
    spec = wire_digger_spec()
    kin = WireDiggerKinematics(spec)
    g4, g5 = np.meshgrid(
        np.linspace(spec.joints[2].lower, spec.joints[2].upper, 25),
        np.linspace(spec.joints[3].lower, spec.joints[3].upper, 25),
    )
    q = np.zeros((g4.size, 4))
    q[:, 2], q[:, 3] = g4.ravel(), g5.ravel()
    amap = wire_torque_map(kin.wire_state(q)[1])
    tau = np.random.default_rng(3).normal(0, 3, (q.shape[0], 2))
    tension, feasible = distribute_tensions(amap, tau, t_min=10.0)
    assert feasible.all()
    assert tension.min() >= 10.0 - 1e-9
    np.testing.assert_allclose(np.einsum("bij,bj->bi", amap, tension), tau, atol=1e-9)


def test_distribution_scalar_equals_batch_and_is_minimal() -> None:
    kin = WireDiggerKinematics(wire_digger_spec())
    q, _, _ = _random_states(10, seed=4)
    amap = wire_torque_map(kin.wire_state(q)[1])
    tau = np.random.default_rng(5).normal(0, 2, (10, 2))
    batch, _ = distribute_tensions(amap, tau, 5.0)
    for i in range(10):
        one, ok = distribute_tensions(amap[i], tau[i], 5.0)
        np.testing.assert_allclose(one, batch[i], atol=1e-9)
        assert ok
        assert np.isclose(one.min(), 5.0)  # the smallest shift: one wire sits at the pre-tension


def test_model_actuator_maps_round_trip() -> None:
    model = WireDiggerModel(wire_digger_spec())
    q, qd, qdd = _random_states(8, seed=6)
    tau = model.inverse_dynamics(q, qd, qdd)
    u = model.actuator_inputs(q, tau)
    assert u.shape == (8, 5) and np.all(u[:, 2:] >= 0.0)
    np.testing.assert_allclose(model.joint_torques(q, u), tau, atol=1e-9)


def test_ik_round_trip_and_unreachable_target() -> None:
    kin = WireDiggerKinematics(wire_digger_spec())
    q = arm_plane_ik(np.array([0.9, 1.0]), np.array([-0.05, 0.2]), np.array([1.0, 0.5]), azimuth=0.3)
    tip = kin.tip_position(q)
    np.testing.assert_allclose(np.hypot(tip[:, 0], tip[:, 1]), [0.9, 1.0], atol=1e-12)
    np.testing.assert_allclose(tip[:, 2], [-0.05, 0.2], atol=1e-12)
    np.testing.assert_allclose(q[:, 1] + q[:, 2] + q[:, 3], [1.0, 0.5], atol=1e-12)
    with pytest.raises(ValueError, match="out of reach"):
        arm_plane_ik(3.0, 0.0, 0.0)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [({"tau45": np.zeros(3)}, "tau45"), ({"tau45": np.zeros(2), "t_min": -1.0}, "t_min")],
)
def test_distribution_rejects_bad_input(kwargs: dict, match: str) -> None:
    amap = np.ones((2, 2, 3))
    with pytest.raises(ValueError, match=match):
        distribute_tensions(amap, **kwargs)


def test_bad_payload_is_refused() -> None:
    with pytest.raises(ValueError, match="payload_kg"):
        wire_digger_spec(-1.0)

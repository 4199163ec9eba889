"""The PyBullet plant and the analytic model are built from one spec and must agree."""

from __future__ import annotations

import numpy as np
import pytest

from fuzzy_envs.robots import ROBOTS, RigidBodyModel, analytic_model
from fuzzy_envs.robots.direct_drive2 import direct_drive2_spec
from fuzzy_envs.robots.spec import Inertial
from fuzzy_envs.sim import Simulation

CASES = [(name, payload) for name in ROBOTS for payload in (0.0, 0.205, 2.0)]


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)) / max(1e-12, np.max(np.abs(b))))


@pytest.mark.parametrize(("robot", "payload"), CASES)
def test_pybullet_matches_analytic_model(robot: str, payload: float) -> None:
    spec = ROBOTS[robot](payload)
    rng = np.random.default_rng(42)
    rnea = RigidBodyModel(spec, include_friction=False)
    closed = analytic_model(spec, include_friction=False)
    with Simulation(1e-3, gravity=spec.gravity) as sim:
        sim.load_robot(spec)
        for _ in range(10):
            q, qd, qdd = rng.uniform(-2.5, 2.5, 2), rng.normal(0, 2, 2), rng.normal(0, 5, 2)
            m_pb = sim.mass_matrix(q)
            tau_pb = sim.inverse_dynamics(q, qd, qdd)
            assert _rel(rnea.mass_matrix(q), m_pb) < 1e-6
            assert _rel(closed.mass_matrix(q), m_pb) < 1e-6
            assert _rel(rnea.inverse_dynamics(q, qd, qdd), tau_pb) < 1e-6
            assert _rel(closed.inverse_dynamics(q, qd, qdd), tau_pb) < 1e-6


def test_payload_changes_plant_and_model() -> None:
    q = np.array([0.3, 0.7])
    m0 = analytic_model(ROBOTS["planar2"](0.0)).mass_matrix(q)
    m1 = analytic_model(ROBOTS["planar2"](0.205)).mass_matrix(q)
    l1, l2 = 0.308, 0.205
    # a point mass m at the tip adds m·|r|² about joint 1 and m·l2² about joint 2
    r2 = l1**2 + l2**2 + 2 * l1 * l2 * np.cos(q[1])
    assert m1[0, 0] - m0[0, 0] == pytest.approx(0.205 * r2, rel=1e-9)
    assert m1[1, 1] - m0[1, 1] == pytest.approx(0.205 * l2**2, rel=1e-9)


def test_direct_drive2_equals_seed_formulas() -> None:
    model = analytic_model(direct_drive2_spec())
    rng = np.random.default_rng(0)
    q, qd, qdd = rng.uniform(-3, 3, (200, 2)), rng.normal(0, 3, (200, 2)), rng.normal(0, 10, (200, 2))
    c2, s2 = np.cos(q[:, 1]), np.sin(q[:, 1])
    s1, s12 = np.sin(q[:, 0]), np.sin(q[:, 0] + q[:, 1])
    m = np.zeros((200, 2, 2))
    m[:, 0, 0] = 2.351 + 0.168 * c2
    m[:, 0, 1] = m[:, 1, 0] = 0.102 + 0.084 * c2
    m[:, 1, 1] = 0.102
    # seed's C(q, q̇) = [[-0.084 s2 q̇2, -0.084 s2 (q̇1 + q̇2)], [0.084 s2 q̇1, 0]]
    cq = np.stack([-0.084 * s2 * qd[:, 1] * qd[:, 0] - 0.084 * s2 * (qd[:, 0] + qd[:, 1]) * qd[:, 1],
                   0.084 * s2 * qd[:, 0] ** 2], axis=1)
    g = 9.81 * np.stack([3.921 * s1 + 0.186 * s12, 0.186 * s12], axis=1)
    np.testing.assert_allclose(model.mass_matrix(q), m, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(model.coriolis(q, qd), cq, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(model.gravity(q), g, rtol=1e-12, atol=1e-12)
    # friction: the seed's sgn regularised as tanh(q̇/0.02); equal away from zero velocity
    fast = np.abs(qd).min(axis=1) > 0.2
    fv = np.stack([2.288 * qd[:, 0] + 8.049 * np.sign(qd[:, 0]), 0.186 * qd[:, 1] + 1.734 * np.sign(qd[:, 1])], axis=1)
    np.testing.assert_allclose(model.friction(qd)[fast], fv[fast], rtol=1e-6)
    tau = np.einsum("bij,bj->bi", m, qdd) + cq + g + model.friction(qd)
    np.testing.assert_allclose(model.inverse_dynamics(q, qd, qdd), tau, rtol=1e-10)


def test_forward_dynamics_inverts_inverse_dynamics() -> None:
    for name, build in ROBOTS.items():
        model = RigidBodyModel(build(1.0))
        rng = np.random.default_rng(1)
        q, qd, qdd = rng.normal(size=(5, 2)), rng.normal(size=(5, 2)), rng.normal(size=(5, 2))
        tau = model.inverse_dynamics(q, qd, qdd)
        np.testing.assert_allclose(model.forward_dynamics(q, qd, tau), qdd, atol=1e-9, err_msg=name)


def test_inertia_breaking_triangle_inequality_is_refused() -> None:
    with pytest.raises(ValueError, match="triangle"):
        Inertial(1.0, inertia=(0.01, 0.01, 0.05, 0.0, 0.0, 0.0))


@pytest.mark.parametrize("bad", [-0.1, float("nan"), float("inf")])
def test_bad_payload_is_refused(bad: float) -> None:
    with pytest.raises(ValueError, match="payload_kg"):
        ROBOTS["scara"](bad)


def test_closed_form_is_chosen_only_where_its_assumptions_hold() -> None:
    """The 2R closed form assumes gravity along link 1's x axis at q = 0 (or along the joint axis);
    a planar DH arm with gravity along −y breaks that and must get the RNEA (found with an
    independent dynamics library: the closed form gave g = [19.07, 7.11] against the right [47.10, 8.44])."""
    from dataclasses import replace

    from fuzzy_envs.robots import TwoLinkPlanarModel, closed_form_applies
    from fuzzy_envs.robots.dh import planar2r_kin
    from fuzzy_envs.robots.dh_spec import dh_to_spec

    q, qd, qdd = np.array([0.3, 0.4]), np.array([0.5, -0.2]), np.array([0.1, 0.3])
    sideways = replace(dh_to_spec(planar2r_kin()), gravity=(0.0, -9.81, 0.0))
    ok, why = closed_form_applies(sideways)
    assert not ok and "gravity" in why
    model = analytic_model(sideways, include_friction=False)
    assert isinstance(model, RigidBodyModel)
    np.testing.assert_allclose(model.gravity(q), [47.09987479, 8.44098959], rtol=1e-8)
    for name, build in ROBOTS.items():  # the project's 2-DOF robots keep the (cheaper) closed form ...
        spec = build(0.3)
        closed = analytic_model(spec, include_friction=False)
        assert isinstance(closed, TwoLinkPlanarModel), name
        # ... which is exact for them
        rnea = RigidBodyModel(spec, include_friction=False)
        np.testing.assert_allclose(closed.inverse_dynamics(q, qd, qdd), rnea.inverse_dynamics(q, qd, qdd),
                                   rtol=1e-9, atol=1e-12)

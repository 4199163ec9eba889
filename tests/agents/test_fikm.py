"""FIKM (seed 000): generation, Table II structure, persistence, the two evaluations, closed loops."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from agents.fikm import (
    FIKMRuleBase,
    FuzzyInverseKinematics,
    GainConfig,
    GenerationConfig,
    generate_element_model,
    generate_rule_base,
    jacobian_bounds,
)
from agents.fikm.generation import evaluate_element, io_table
from fuzzy_envs.robots.dh import DHTable, arm7, planar2r_kin, planar4r_kin


@pytest.fixture(scope="module")
def model_15():
    """The element model of J ∈ [−1.5, 1.5] m (2R arm, J_11) at the seed's stop."""
    return generate_element_model(1.5)


def test_jacobian_bounds_eq8() -> None:
    np.testing.assert_allclose(jacobian_bounds(planar2r_kin()), [[1.5, 0.75], [1.5, 0.75]])
    np.testing.assert_allclose(jacobian_bounds(planar4r_kin()), [[1.5, 1.125, 0.75, 0.375]] * 2)
    dh = arm7()
    b = jacobian_bounds(dh)
    q = np.random.default_rng(0).uniform(-np.pi, np.pi, size=(2000, 7))
    assert np.all(np.abs(dh.jacobian(q)) <= b + 1e-12)  # a true bound of every element
    assert b[2, 0] == 0.0  # J_z1 ≡ 0: the first axis is vertical


def test_io_table_ranges() -> None:
    dr, jac, dth = io_table(1.5)
    assert dr.min() == pytest.approx(-0.1) and dr.max() == pytest.approx(0.1)  # eq. 10
    assert jac.min() == -1.5 and jac.max() == 1.5 and np.unique(jac).size == 2001  # J_max/1000 steps
    np.testing.assert_allclose(dr, jac * dth)


def test_generated_model_meets_stop_on_its_table(model_15) -> None:
    dr, jac, dth = io_table(1.5)
    err = np.abs(evaluate_element(model_15, dr, jac) - dth).mean()  # eq. 17
    assert model_15.converged and err <= 0.0013
    assert err == pytest.approx(model_15.inference_error)


def test_table_ii_structure() -> None:
    """Seed Table II: 3 dr sets × 15 J sets = 45 rules, antisymmetric consequents, |w| ≈ 0.1/|J|.

    Our generation reaches this 45-rule base (it is the state one mirrored split before the stop);
    its e_inf is ≈ 0.00136, just above the 0.0013 stop, so the default run goes on to 3 × 17 sets
    (see ``test_generated_model_meets_stop_on_its_table``).
    """
    m = generate_element_model(1.5, GenerationConfig(max_sets=15))
    assert m.weights.shape == (3, 15) and m.n_rules == 45
    np.testing.assert_allclose(m.dr_centers, [-0.1, 0.0, 0.1])
    np.testing.assert_allclose(m.j_centers, -m.j_centers[::-1], atol=1e-12)
    w = m.weights
    np.testing.assert_allclose(w[0], -w[2], atol=1e-12)  # rows M_1A = −M_1C
    np.testing.assert_allclose(w[1], 0.0, atol=1e-12)  # row M_1B (dr = 0) is zero
    np.testing.assert_allclose(w[0], -w[0][::-1], atol=1e-12)  # antisymmetric in J
    assert w[0, 0] == pytest.approx(0.1 / 1.5, rel=0.1)  # corner of Table II: 0.0667
    half = np.abs(w[0, :7])
    assert np.all(np.diff(half) > 0)  # magnitudes grow towards J = 0, as in Table II
    assert m.inference_error < 0.0014


def test_rule_base_table_save_load(tmp_path: Path) -> None:
    rb = generate_rule_base(planar2r_kin())
    text = rb.table(0, 0)
    assert "M1A" in text and "M2A" in text and "rules" in text
    path = rb.save(tmp_path / "rb.npz")
    back = FIKMRuleBase.load(path, planar2r_kin())
    np.testing.assert_array_equal(back.elements[0].weights, rb.elements[0].weights)
    np.testing.assert_array_equal(back.element_index, rb.element_index)
    with pytest.raises(ValueError, match="other DH parameters"):
        FIKMRuleBase.load(path, planar4r_kin())
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a zip file")
    with pytest.raises(ValueError, match="not a readable"):
        FIKMRuleBase.load(bad)
    other = tmp_path / "other.npz"
    np.savez(other, format=np.array("something-else"), version=np.array(1))
    with pytest.raises(ValueError, match="not a FIKM rule base"):
        FIKMRuleBase.load(other)
    with pytest.raises(ValueError, match=r"\.npz"):
        rb.save(tmp_path / "rb.json")
    assert not list(tmp_path.glob("*.tmp"))


def test_indirect_equals_scaled_jacobian_transpose_and_direct_is_close() -> None:
    dh = planar2r_kin()
    ind = FuzzyInverseKinematics(dh, method="indirect")
    dire = FuzzyInverseKinematics(dh, method="direct")
    rng = np.random.default_rng(1)
    for q in rng.uniform(-np.pi, np.pi, size=(5, 2)):
        dx = rng.uniform(-0.05, 0.05, size=2)
        jac = dh.jacobian(q)
        r, c = np.abs(jac).sum(1), np.abs(jac).sum(0)
        np.testing.assert_allclose(ind.step(q, dx), (jac.T @ (dx / r)) / c, atol=1e-14)  # eq. 29
        np.testing.assert_allclose(dire.step(q, dx), ind.step(q, dx), atol=5e-3)  # direct ≈ indirect


def test_step_handles_singular_configurations() -> None:
    ctrl = FuzzyInverseKinematics(planar2r_kin())
    dq = ctrl.step([0.0, 0.0], [-0.1, 0.1])  # stretched arm: J's x row is zero
    assert np.all(np.isfinite(dq)) and np.all(dq > 0)


def _reach(dh: DHTable, q0: np.ndarray, target: np.ndarray, steps: int = 50, **kw) -> float:
    """Kinematic-only closed loop at 50 Hz: q += dq every 20 ms (no physics); final error [m]."""
    ctrl, q = FuzzyInverseKinematics(dh, **kw), np.asarray(q0, dtype=float)
    for _ in range(steps):
        q = q + ctrl.control(q, target - dh.forward_kinematics(q))
    return float(np.linalg.norm(target - dh.forward_kinematics(q)))


def test_large_step_2r_within_1mm_in_1s() -> None:
    assert _reach(planar2r_kin(), np.zeros(2), np.array([0.0, 1.5])) < 1e-3  # seed Fig. 9


def test_large_step_4r_within_0p1mm_in_1s() -> None:
    assert _reach(planar4r_kin(), np.zeros(4), np.array([0.0, 1.0])) < 1e-4  # seed Fig. 10


def test_large_step_2r_direct_scheme() -> None:
    assert _reach(planar2r_kin(), np.zeros(2), np.array([0.0, 1.5]), method="direct") < 1e-3


def test_bad_inputs_raise() -> None:
    bad = DHTable(a=(0.5, 0.5), alpha=(0.0, np.deg2rad(30.0)), d=(0.0, 0.0))
    with pytest.raises(ValueError, match="twists"):
        FuzzyInverseKinematics(bad)
    ctrl = FuzzyInverseKinematics(planar2r_kin())
    with pytest.raises(ValueError, match="NaN target"):
        ctrl.step([0.0, 0.0], [np.nan, 0.1])
    with pytest.raises(ValueError, match="joint angles"):
        ctrl.control([0.0], [0.0, 0.1])
    with pytest.raises(ValueError, match="method"):
        FuzzyInverseKinematics(planar2r_kin(), method="exact")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="obs_layout"):
        ctrl.predict(np.zeros(6))


class _FakeEnv:
    """The minimal env surface ``from_env`` reads (obs_layout, dh_table, action_space)."""

    def __init__(self, dh: DHTable) -> None:
        from gymnasium import spaces

        n, m = dh.n_joints, dh.task_dim
        self.dh_table = dh
        self.obs_layout = {"q": slice(0, n), "ee_pos": slice(n, n + m), "ee_ref": slice(n + m, n + 2 * m)}
        self.action_space = spaces.Box(-0.2, 0.2, shape=(n,))
        self.unwrapped = self


def test_policy_contract_from_env() -> None:
    dh = planar2r_kin()
    pol = FuzzyInverseKinematics.from_env(_FakeEnv(dh))
    q, target = np.zeros(2), np.array([0.0, 1.5])
    for k in range(50):
        obs = np.concatenate([q, dh.forward_kinematics(q), target])
        dq, state = pol.predict(obs, episode_start=np.array([k == 0]))
        assert state is None and dq.shape == (2,) and np.all(np.abs(dq) <= 0.2 + 1e-6)
        q = q + dq
    assert np.linalg.norm(target - dh.forward_kinematics(q)) < 1e-3
    batched, _ = pol.predict(obs[None, :])
    assert batched.shape == (1, 2)
    with pytest.raises(ValueError, match="lacks"):
        env = _FakeEnv(dh)
        del env.obs_layout["ee_ref"]
        FuzzyInverseKinematics.from_env(env)


@pytest.mark.slow
def test_rule_base_generation_arm7_converges() -> None:
    rb = generate_rule_base(arm7())
    assert all(e.converged for e in rb.elements) and rb.max_inference_error <= 0.0013


def test_fast_paths_equal_the_reference_forms() -> None:
    """The unrolled m = 2/3 mapping equals the general loop, predict equals control on the same
    (q, dx), and the stateless batch (adaptive_gain=False) equals N single calls row by row."""
    from agents.fikm.controller import indirect_map

    rng = np.random.default_rng(3)
    for dh in (planar2r_kin(), planar4r_kin(), arm7()):
        n, m = dh.n_joints, dh.task_dim
        for _ in range(20):
            _, jac = dh.position_and_jacobian_lists(rng.uniform(-np.pi, np.pi, n).tolist())
            dr = rng.uniform(-0.1, 0.1, m).tolist()
            scaled = [d / sum(map(abs, row)) for d, row in zip(dr, jac, strict=True)]
            general = [sum(s * v for s, v in zip(scaled, col, strict=True)) / sum(map(abs, col)) for col in zip(*jac)]
            np.testing.assert_array_equal(indirect_map(jac, dr), general)
        env = _FakeEnv(dh)
        pol, ref = FuzzyInverseKinematics.from_env(env), FuzzyInverseKinematics(dh)
        obs = rng.uniform(-1, 1, size=(30, n + 2 * m))
        for row in obs:
            dq, _ = pol.predict(row)
            lay = env.obs_layout
            want = np.clip(ref.control(row[lay["q"]], row[lay["ee_ref"]] - row[lay["ee_pos"]]), -0.2, 0.2)
            np.testing.assert_array_equal(dq, want)
        flat = FuzzyInverseKinematics.from_env(env, adaptive_gain=False)
        batch, _ = flat.predict(obs)
        single = np.array([flat.predict(row)[0] for row in obs])
        assert batch.shape == (30, n)
        np.testing.assert_allclose(batch, single, rtol=1e-12, atol=1e-14)  # batched Jacobian: rounding only
        with pytest.raises(ValueError, match="stateful"):
            pol.predict(obs)


def test_gain_ablation_readings_change_only_what_they_name() -> None:
    from agents.fikm import AdaptiveGain

    base = AdaptiveGain(2, 2)
    for dr in ([0.02, -0.01], [0.01, 0.01], [0.03, 0.0]):
        base.filter_list(list(dr))
    assert base._fuzzy_gain([0.0, 0.0]) == [1.0, 1.0]  # error vanished: S, K = 1 (Table I OFF row)
    text = AdaptiveGain(2, 2, GainConfig(error_input="text"))
    text.filter_list([0.01, 0.01])
    assert text._fuzzy_gain([0.01, 0.01]) == pytest.approx([0.8, 0.8])  # |dr| = e_avg: fully B
    with pytest.raises(ValueError, match="input_previous"):
        GainConfig(input_previous="other")
    raw = AdaptiveGain(1, 1, GainConfig(input_previous="raw"))
    raw.filter_list([0.03])
    assert raw.filter_list([0.0]) == pytest.approx([0.02])  # ⅔ of the previous *raw* error

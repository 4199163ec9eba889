"""References: analytic derivatives equal finite differences; shapes; paper values."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fuzzy_envs.tasks.joint_tracking import TRACKING_SETTINGS

ALL = [(robot, name) for robot, s in TRACKING_SETTINGS.items() for name in s.trajectories]


@pytest.mark.parametrize(("robot", "name"), ALL)
def test_derivatives_match_finite_differences(robot: str, name: str) -> None:
    choice = TRACKING_SETTINGS[robot].trajectories[name]
    ref = choice.factory(np.random.default_rng(3))
    h = 1e-6
    # avoid the kinks of piecewise references (blend ends, t = 0 steps)
    ts = np.array([0.37, 1.3, 2.9, 4.1, 5.5, 7.7, 9.1])
    ts = ts[ts < choice.duration - 0.05]
    _, qd, qdd = ref(ts)
    qp, qdp, _ = ref(ts + h)
    qm, qdm, _ = ref(ts - h)
    np.testing.assert_allclose(qd, (qp - qm) / (2 * h), atol=1e-6, rtol=1e-5)
    np.testing.assert_allclose(qdd, (qdp - qdm) / (2 * h), atol=1e-5, rtol=1e-4)
    q0, qd0, qdd0 = ref(0.5)
    assert q0.shape == qd0.shape == qdd0.shape == (ref.n_dof,)
    np.testing.assert_allclose(q0, ref(np.array([0.5]))[0][0])


def test_paper002_references() -> None:
    s = TRACKING_SETTINGS["planar2"].trajectories
    cubic = s["cubic"].factory(np.random.default_rng())
    for t in (1.0, 4.0, 9.0):  # seed: 1.35 t² − 0.09 t³ degrees
        assert math.degrees(cubic(t)[0][0]) == pytest.approx(1.35 * t**2 - 0.09 * t**3, rel=1e-9)
    lspb = s["parabolic_blend"].factory(np.random.default_rng())
    assert math.degrees(lspb(10.0)[0][0]) == pytest.approx(45.0)
    assert lspb(3.42)[1][0] == pytest.approx(lspb(5.0)[1][0])  # linear segment reached at 3.42 s
    sin = s["sinusoid"].factory(np.random.default_rng())
    assert sin(2.5)[0][1] == pytest.approx(math.pi / 6 * math.sin(2 * math.pi * 0.1 * 2.5))


def test_random_reference_depends_on_generator_only() -> None:
    f = TRACKING_SETTINGS["planar2"].trajectories["random"].factory
    a, b, c = f(np.random.default_rng(5)), f(np.random.default_rng(5)), f(np.random.default_rng(6))
    assert a == b and a != c
    np.testing.assert_allclose(a(0.0)[0], 0.0, atol=1e-12)


def _envelope(ref, duration: float) -> np.ndarray:
    """max |q_d|, |q̇_d|, |q̈_d| over the episode, (3, n) [rad, rad/s, rad/s²]."""
    return np.array([np.abs(x).max(axis=0) for x in ref(np.arange(0.0, duration, 0.01))])


def test_the_wide_random_family_covers_the_direct_drive_paper_reference() -> None:
    """``random_wide`` exists because "random" does not reach the paper reference's speeds: over 50 draws the
    paper's velocity and acceleration envelope lies inside the wide family's and its acceleration outside the
    narrow one's, and no draw asks more than the arm's velocity limit (6 rad/s)."""
    s = TRACKING_SETTINGS["direct_drive2"].trajectories
    paper = _envelope(s["exp_sinusoid"].factory(np.random.default_rng()), 10.0)
    rng = np.random.default_rng(0)
    wide = np.max([_envelope(s["random_wide"].factory(rng), 10.0) for _ in range(50)], axis=0)
    narrow = np.max([_envelope(s["random"].factory(rng), 10.0) for _ in range(50)], axis=0)
    assert np.all(wide[1:] >= paper[1:]) and np.all(narrow[2] < paper[2])
    assert wide[0, 1] >= 0.8 * paper[0, 1]  # q_2: 2.1 of the paper's 2.44 rad (a wider amplitude breaks 6 rad/s)
    assert np.all(wide[1] < 6.0)


def test_the_step_family_holds_still_and_draws_every_kind() -> None:
    """SCARA's ``random_steps``: over 60 draws every kind (sines only, steps only, both) appears; a steps-only
    reference stands still between its jumps (q̇_d = q̈_d = 0, q_d constant) on targets within ± step_amp; the
    arm rests at the start position, q_d(0) jumps from it; the same generator gives the same reference."""
    choice = TRACKING_SETTINGS["scara"].trajectories["random_steps"]
    f = choice.factory
    assert choice.random and f(np.random.default_rng(4)) == f(np.random.default_rng(4))
    kinds = set()
    for seed in range(60):
        ref = f(np.random.default_rng(seed))
        has_steps = bool(np.any(ref.step_sizes))
        has_sines = bool(np.any(ref.sines.amplitude))
        kinds.add((has_sines, has_steps))
        assert ref.step_times[0] == 0.0 and np.all(np.diff(ref.step_times) >= 0.2)
        np.testing.assert_array_equal(ref.start_position, ref.sines.center)
        assert np.all(np.abs(ref.start_position) <= 0.6)
        if has_steps and not has_sines:
            t = np.arange(0.0, choice.duration, 1e-3)
            q, qd, qdd = ref(t)
            assert not qd.any() and not qdd.any()
            segment = np.searchsorted(np.asarray(ref.step_times), t, side="right")
            for j in np.unique(segment):
                block = q[segment == j]
                assert np.all(block == block[0]) and np.all(np.abs(block[0]) <= 0.6 + 1e-12)
            np.testing.assert_allclose(q[0] - ref.start_position, ref.step_sizes[0], rtol=0, atol=1e-15)
    assert kinds == {(True, False), (False, True), (True, True)}


def test_steps_and_sines_checks_its_shapes() -> None:
    from fuzzy_envs.tasks.references import StepsAndSines, SumOfSines

    sines = SumOfSines((0.0, 0.0), ((0.1, 0.1),), ((0.5, 0.5),), ((0.0, 0.0),))
    with pytest.raises(ValueError, match=r"step_sizes must have shape .* \(2, 2\), got \(2, 3\)"):
        StepsAndSines(sines, (0.0, 1.0), ((0.1, 0.2, 0.3), (0.1, 0.2, 0.3)))
    ref = StepsAndSines(sines, (0.0, 1.0), ((0.5, -0.5), (0.25, 0.25)))
    q = ref(np.array([0.0, 0.999, 1.0]))[0] - sines(np.array([0.0, 0.999, 1.0]))[0]
    np.testing.assert_allclose(q, [[0.5, -0.5], [0.5, -0.5], [0.75, -0.25]], atol=1e-15)

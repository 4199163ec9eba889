"""Tests of the seed-003 self-organizing fuzzy controller and its fixed-rule counterpart."""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
import pytest

import fuzzy_envs  # noqa: F401
from agents.fuzzy import FuzzyVariable, Polyline
from agents.sofc import (
    GAIN_PRESETS,
    LABELS,
    LEVELS,
    TABLE41,
    TABLE_4_1,
    FixedRuleFuzzy,
    SelfOrganizingFuzzy,
    initial_rule_table,
    performance_correction,
    table41_memberships,
)
from baselines.joint_control import PD, PD_PRESETS
from fuzzy_envs.evaluation import rollout
from fuzzy_envs.policy import Policy

# Layout with a leading extra entry, so the slices do not start at 0.
LAYOUT = {"t": slice(0, 1), "q": slice(1, 3), "qd": slice(3, 5), "q_ref": slice(5, 7), "qd_ref": slice(7, 9)}
GAINS = {"ge": (60.0, 40.0), "gc": (4.8, 3.0), "gu": (25.0, 10.0), "action_low": (-150.0, -60.0),
         "action_high": (150.0, 60.0)}  # fmt: skip

#: Seed 003 Table 4.1 typed in from the seed text (rows: levels −6..6; columns NB..PB).
PAPER_TABLE = """
-6 1 0.3 0 0 0 0 0
-5 0.7 0.7 0 0 0 0 0
-4 0.3 1 0.3 0 0 0 0
-3 0 0.7 0.7 0 0 0 0
-2 0 0.3 1 0.3 0 0 0
-1 0 0 0.7 0.7 0 0 0
0 0 0 0.3 1 0.3 0 0
1 0 0 0 0.7 0.7 0 0
2 0 0 0 0.3 1 0.3 0
3 0 0 0 0 0.7 0.7 0
4 0 0 0 0 0.3 1 0.3
5 0 0 0 0 0 0.7 0.7
6 0 0 0 0 0 0.3 1
"""


def _obs(e: tuple[float, float], ed: tuple[float, float] = (0.0, 0.0)) -> np.ndarray:
    return np.concatenate([[0.0], [0.0, 0.0], [0.0, 0.0], e, ed]).astype(np.float64)


def _sofc(**kw: object) -> SelfOrganizingFuzzy:
    return SelfOrganizingFuzzy(LAYOUT, **{**GAINS, **kw})  # type: ignore[arg-type]


def test_membership_table_equals_seed_table_4_1() -> None:
    rows = np.array([[float(x) for x in line.split()] for line in PAPER_TABLE.strip().splitlines()])
    np.testing.assert_array_equal(rows[:, 0], LEVELS)
    np.testing.assert_array_equal(TABLE_4_1, rows[:, 1:])
    assert LABELS == ("NB", "NM", "NS", "ZO", "PS", "PM", "PB")
    np.testing.assert_array_equal(table41_memberships(LEVELS), rows[:, 1:])
    # linear between the levels, saturated outside [-6, 6]
    np.testing.assert_allclose(table41_memberships(2.5), 0.5 * (rows[8, 1:] + rows[9, 1:]), atol=1e-15)
    np.testing.assert_array_equal(table41_memberships([-40.0, 9.0]), rows[[0, -1], 1:])


# Before issue 12 the SOFC carried its own interpolation of Table 4.1; it is kept here, verbatim, as the
# reference the agents.fuzzy version (TABLE41, a FuzzyVariable of Polyline sets) must reproduce.
_SLOPE_OLD = np.diff(TABLE_4_1, axis=0)
_ROW_SUM_OLD, _SLOPE_SUM_OLD = TABLE_4_1[:-1].sum(axis=1).tolist(), _SLOPE_OLD.sum(axis=1).tolist()


def _old_table41_memberships(x: np.ndarray) -> np.ndarray:
    z = np.clip(np.asarray(x, dtype=np.float64), -6.0, 6.0) + 6.0
    i = np.minimum(z.astype(np.intp), 11)
    return TABLE_4_1[i] + (z - i)[..., None] * _SLOPE_OLD[i]


def _old_normalised_grades(levels: list[float]) -> np.ndarray:
    """The old predict's grades of clipped normalised inputs, each row normalised."""
    hat = np.zeros((len(levels), 13))
    for k, x in enumerate(levels):
        i = int(x + 6.0)
        i = 11 if i > 11 else i
        f = x + 6.0 - i
        inv = 1.0 / (_ROW_SUM_OLD[i] + f * _SLOPE_SUM_OLD[i])
        hat[k, i] = (1.0 - f) * inv
        hat[k, i + 1] = f * inv
    return hat @ TABLE_4_1


def _levels_to_probe() -> np.ndarray:
    rng = np.random.default_rng(7)
    exact = np.arange(-6.0, 6.5, 0.5)
    near = np.concatenate([np.nextafter(exact, -np.inf), np.nextafter(exact, np.inf)])
    return np.clip(np.concatenate([exact, near, rng.uniform(-6.0, 6.0, 2000), [-6.0, 6.0, -0.0]]), -6.0, 6.0)


def test_table41_is_an_agents_fuzzy_variable_equal_to_the_old_grades() -> None:
    """predict's normalised grades are bit-identical to the old ones (rollouts depend on them); the
    vectorised table41_memberships (plots, the control surface) interpolates with agents.fuzzy's
    weights form (1 − t)·μ_k + t·μ_k+1 instead of the old μ_k + t·Δμ_k: at most half an ulp of 1."""
    assert isinstance(TABLE41, FuzzyVariable) and TABLE41.names == LABELS
    assert all(isinstance(mf, Polyline) for mf in TABLE41.sets.values())
    x = _levels_to_probe()
    levels = x.tolist()
    np.testing.assert_array_equal(TABLE41.normalised_memberships_of([v + 6.0 for v in levels]),
                                  _old_normalised_grades(levels))
    np.testing.assert_allclose(table41_memberships(x), _old_table41_memberships(x), rtol=0, atol=np.spacing(1.0))
    np.testing.assert_array_equal(table41_memberships(LEVELS), TABLE_4_1)  # exact at the levels


def test_control_surface_through_agents_fuzzy_equals_the_old_einsum_to_the_last_bits() -> None:
    """output_levels is now an agents.fuzzy SugenoSystem; its sums run in another order than the old
    einsum, so it may differ in the last bits (not in any rollout: predict does not use it)."""
    fis = _sofc()
    fis.rule_table[0] = np.random.default_rng(3).uniform(-6.0, 6.0, (7, 7))
    x = _levels_to_probe()
    e, ed = np.meshgrid(x[::40], x[::40])
    mu_e, mu_c = _old_table41_memberships(e), _old_table41_memberships(ed)
    old = np.einsum("...k,kl,...l->...", mu_e, fis.rule_table[0], mu_c) / (mu_e.sum(-1) * mu_c.sum(-1))
    new = fis.output_levels(e, ed)
    assert new.shape == e.shape
    np.testing.assert_allclose(new, old, rtol=0, atol=4 * np.spacing(6.0))  # measured: 1.5 ulp of 6


def test_initial_table_is_a_pd_with_the_pd_baseline_gains() -> None:
    table = initial_rule_table()
    assert table[3, 3] == 0 and table[6, 6] == 6 and table[0, 6] == 0 and table[4, 3] == 2
    fis = _sofc()
    levels = np.arange(-3.0, 4.0)  # beyond ±3 the saturated corner rules (sat₆(c_k + c_l)) bend y
    np.testing.assert_allclose(fis.output_levels(levels, 0.0), levels, atol=1e-12)  # y = e_n at the levels
    np.testing.assert_allclose(fis.output_levels(0.0, levels), levels, atol=1e-12)
    for robot, gains in GAIN_PRESETS.items():  # every preset is the PD baseline's
        assert gains == PD_PRESETS[robot], robot
    env = gym.make("ScaraTrack-v0")
    for cls in (SelfOrganizingFuzzy, FixedRuleFuzzy):
        pol = cls.from_env(env)
        kp, kd = PD_PRESETS["scara"]
        np.testing.assert_allclose(pol.gu * pol.ge0, kp)
        np.testing.assert_allclose(pol.gu * pol.gc0, kd)
        np.testing.assert_allclose(6 * pol.gu, env.unwrapped.action_space.high)
        assert isinstance(pol, Policy)
    # small error: FixedRuleFuzzy and PD give the same torque (e_n = 1 level, an exact level)
    fixed, pd = FixedRuleFuzzy.from_env(env), PD.from_env(env)
    obs = np.zeros(env.observation_space.shape, np.float32)
    obs[env.unwrapped.obs_layout["q_ref"]] = [1 / 60, 1 / 40]
    np.testing.assert_allclose(fixed.predict(obs)[0], pd.predict(obs)[0], rtol=1e-5)
    env.close()


def test_performance_table_is_the_seeds_five_rules_at_30_percent() -> None:
    np.testing.assert_allclose(performance_correction([-6, -3, 0, 3, 6, 9]), [-1.8, -0.9, 0, 0.9, 1.8, 1.8])


def test_rule_modification_changes_only_the_rules_responsible_d_samples_earlier() -> None:
    d, gamma = 4, 0.1
    fis = _sofc(delay=d, learning_gain=gamma, adapt_scaling=False, convergence_gate=None)
    first = _obs((2.5 / 60, 0.0))  # joint 1: e_n = 2.5 → ZO, PS, PM; ė_n = 0 → NS, ZO, PS
    later = _obs((-4.0 / 60, 0.0), (0.0, 0.0))  # different cells (NM, NS), error of the other sign
    w_first = np.outer(table41_memberships(2.5), table41_memberships(0.0))
    w_first /= w_first.sum()
    before = fis.rule_table.copy()
    fis.predict(first)
    for _ in range(d - 1):
        fis.predict(later)
    assert np.array_equal(fis.rule_table, before)  # nothing is blamed before d samples have passed
    fis.predict(later)  # sample d: the penalty of now (e_n = −4) goes to the rules fired at sample 0
    change = fis.rule_table[0] - before[0]
    np.testing.assert_allclose(change, gamma * performance_correction(-4.0) * w_first, atol=1e-12)
    assert set(zip(*np.nonzero(change), strict=True)) == {(r, c) for r in (3, 4, 5) for c in (2, 3, 4)}
    assert np.array_equal(fis.rule_table[1], before[1])  # joint 2 had zero error: no correction


def test_convergence_gate_skips_shrinking_large_errors() -> None:
    obs = _obs((3.0 / 60, 0.0), (-2.0 / 4.8, 0.0))  # e_n = 3 and ė_n = −2: error shrinking
    gated, seed = _sofc(delay=0, adapt_scaling=False), _sofc(delay=0, adapt_scaling=False, convergence_gate=None)
    gated.predict(obs)
    seed.predict(obs)
    assert np.array_equal(gated.rule_table, gated.initial_table)
    assert not np.array_equal(seed.rule_table, seed.initial_table)


def test_scaling_factors_renormalise_and_stay_bounded() -> None:
    fis = _sofc(learning_gain=0.0, scaling_interval=10, scaling_step=1.25, scaling_bounds=(1.0, 2.0),
                rate_scaling_bounds=(0.5, 1.0))  # fmt: skip
    small = _obs((0.1 / 60, 0.0), (0.0, 0.0))  # e_n = 0.1 level: far below the target 5
    for _ in range(10):
        fis.predict(small)
    np.testing.assert_allclose(fis.ge, np.array(GAINS["ge"]) * 1.25)
    for _ in range(100):
        fis.predict(small)
    np.testing.assert_allclose(fis.ge, np.array(GAINS["ge"]) * 2.0)  # upper bound
    np.testing.assert_allclose(fis.gc, GAINS["gc"])  # ė = 0 wants larger GC, bound (0.5, 1) forbids
    fast = _obs((0.0, 0.0), (-10.0, 10.0))  # |GC ė| ≫ 6 → GC shrinks towards 0.5 GC0
    for _ in range(100):
        fis.predict(fast)
    np.testing.assert_allclose(fis.gc, 0.5 * np.array(GAINS["gc"]))


def test_keep_learning_across_trials_vs_reset() -> None:
    obs = _obs((0.01, -0.01))
    for keep in (False, True):
        fis = _sofc(keep_learning=keep, delay=2)
        for _ in range(50):
            fis.predict(obs)
        learned = fis.rule_table.copy()
        assert not np.array_equal(learned, fis.initial_table)
        fis.reset()
        if keep:
            assert np.array_equal(fis.rule_table, learned) and fis.trials == 1
            assert np.all(fis.ge >= fis.ge0)
        else:
            assert np.array_equal(fis.rule_table, fis.initial_table) and fis.trials == 0
            assert np.array_equal(fis.ge, fis.ge0)
        fis.reset()  # a reset without steps in between changes nothing
        assert fis.trials == (1 if keep else 0)
    fis.reset_learning()
    assert np.array_equal(fis.rule_table, fis.initial_table) and fis.trials == 0


def test_save_load_round_trip_and_refusal_of_bad_files(tmp_path) -> None:
    fis = _sofc(keep_learning=True, delay=2)
    for k in range(300):
        fis.predict(_obs((0.02 * np.sin(k / 20), -0.01), (0.3 * np.cos(k / 20), 0.1)))
    fis.reset()
    path = fis.save_rule_table(tmp_path / "table.json")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["table.json"]  # no temp file left
    other = _sofc()
    other.load_rule_table(path)
    np.testing.assert_array_equal(other.rule_table, fis.rule_table)
    np.testing.assert_array_equal(other.ge, fis.ge)
    np.testing.assert_array_equal(other.gc, fis.gc)
    assert other.trials == fis.trials == 1
    other.load_rule_table(path, as_initial=True)
    other.reset_learning()
    np.testing.assert_array_equal(other.rule_table, fis.rule_table)
    assert fis.plot_rule_table(tmp_path / "table.png").stat().st_size > 1000

    data = json.loads(path.read_text())
    bad = {
        "edited": {**data, "rule_table": np.clip(np.array(data["rule_table"]) + 0.5, -6, 6).tolist()},
        "version": {**data, "format_version": 99},
        "format": {**data, "format": "something.else"},
    }
    for name, payload in bad.items():
        (tmp_path / f"{name}.json").write_text(json.dumps(payload))
        with pytest.raises(ValueError, match=r"checksum|format"):
            other.load_rule_table(tmp_path / f"{name}.json")
    (tmp_path / "truncated.json").write_text(path.read_text()[:100])
    with pytest.raises(ValueError, match="not a readable"):
        other.load_rule_table(tmp_path / "truncated.json")
    three = SelfOrganizingFuzzy({"q": slice(0, 3), "qd": slice(3, 6), "q_ref": slice(6, 9), "qd_ref": slice(9, 12)},
                                ge=1, gc=1, gu=1, action_low=-1, action_high=1)  # fmt: skip
    with pytest.raises(ValueError, match="n_joints"):
        three.load_rule_table(path)
    with pytest.raises(ValueError, match="gu"):
        _sofc(gu=(1.0, 1.0)).load_rule_table(path)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [({"ge": (1.0, -1.0)}, "ge"), ({"gu": (1.0, 2.0, 3.0)}, "gu"), ({"delay": -1}, "delay"),
     ({"delay": 2.5}, "delay"), ({"learning_gain": float("nan")}, "learning_gain"),
     ({"scaling_bounds": (2.0, 4.0)}, "scaling_bounds"), ({"initial_table": np.full((7, 7), 7.0)}, "initial_table"),
     ({"action_low": (200.0, 1.0)}, "action_low"), ({"convergence_gate": 9.0}, "convergence_gate")],
)  # fmt: skip
def test_bad_arguments_raise_value_error(kwargs: dict, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        _sofc(**kwargs)


def test_bad_inputs_raise() -> None:
    fis = _sofc()
    with pytest.raises(ValueError, match="non-finite"):
        fis.predict(np.full(9, np.nan))
    with pytest.raises(ValueError, match="shape"):
        fis.predict(np.zeros(5))
    with pytest.raises(ValueError, match="batch"):
        fis.predict(np.zeros((3, 9)))
    assert fis.predict(np.zeros((1, 9)))[0].shape == (1, 2)
    with pytest.raises(ValueError, match="obs_layout lacks"):
        SelfOrganizingFuzzy({"q": slice(0, 2)}, **GAINS)
    with pytest.raises(TypeError, match="slices"):
        SelfOrganizingFuzzy({**LAYOUT, "q": [1, 2]}, **GAINS)
    with pytest.raises(TypeError, match="does not learn"):
        FixedRuleFuzzy(LAYOUT, learning_gain=0.1, **GAINS)
    with pytest.raises(TypeError, match="keep_learning"):
        _sofc(keep_learning=1)


def _steady_state(traj) -> np.ndarray:
    return np.mean(np.abs(traj.error[traj.t >= traj.t[-1] - 0.2 + 1e-9]), axis=0)


def test_repeated_trials_stay_stable_and_ramp_improves() -> None:
    env = gym.make("ScaraTrack-v0", trajectory="ramp", payload_kg=4.0, duration=0.5)
    sofc = SelfOrganizingFuzzy.from_env(env, keep_learning=True)
    rms = []
    for _ in range(4):
        traj = rollout(sofc, env, seed=0)
        assert traj.failure is None and np.all(np.isfinite(traj.q))
        rms.append(float(np.sqrt(np.mean(traj.error**2))))
    env.close()
    sofc.reset()  # ends the fourth trial
    assert sofc.trials == 4 and np.all(np.abs(sofc.rule_table) <= 6.0)
    assert rms[-1] < 0.6 * rms[0], rms  # the learned table carries over


def test_fixed_rule_predict_is_stateless_and_sofc_resets_on_episode_start() -> None:
    fixed, sofc = FixedRuleFuzzy(LAYOUT, **GAINS), _sofc(delay=1)
    obs = _obs((0.05, 0.02), (0.1, -0.3))
    np.testing.assert_array_equal(fixed.predict(obs)[0], fixed.predict(obs)[0])
    for _ in range(5):
        sofc.predict(obs)
    assert not np.array_equal(sofc.rule_table, sofc.initial_table)
    sofc.predict(obs, episode_start=np.array([True]))  # new episode: back to the initial table first
    assert np.abs(sofc.rule_table - sofc.initial_table).max() < 0.5


@pytest.mark.slow
def test_fifty_trials_without_divergence() -> None:
    for reference in ("step", "ramp", "sinusoid"):
        env = gym.make("ScaraTrack-v0", trajectory=reference, payload_kg=4.0)
        sofc = SelfOrganizingFuzzy.from_env(env, keep_learning=True)
        ss = []
        for _ in range(50):
            traj = rollout(sofc, env, seed=0)
            assert traj.failure is None
            ss.append(_steady_state(traj).max())
        env.close()
        assert np.all(np.abs(sofc.rule_table) <= 6.0)
        assert max(ss[-10:]) < 1e-3, (reference, ss)  # still tracking after 50 trials

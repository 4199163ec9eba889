"""The batched SOFC (agents.sofc.batch): N rows equal, bit for bit, N per-plant controllers fed the same
observations, through learning, scaling updates, gated penalties and resets at different times per row."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from agents.sofc import TABLE41, FixedRuleFuzzy, SelfOrganizingFuzzy
from agents.sofc.batch import SelfOrganizingFuzzyBatch

LAYOUT = {"t": slice(0, 1), "q": slice(1, 3), "qd": slice(3, 5), "q_ref": slice(5, 7), "qd_ref": slice(7, 9)}
GAINS = {"ge": (60.0, 40.0), "gc": (4.8, 3.0), "gu": (25.0, 10.0), "action_low": (-150.0, -60.0),
         "action_high": (150.0, 60.0)}  # fmt: skip


def test_batched_memberships_equal_the_scalar_rows_bit_for_bit() -> None:
    rng = np.random.default_rng(0)
    values = np.concatenate([rng.uniform(-2.0, 14.0, 997), np.arange(13.0), [0.0, 12.0, -0.0, 1e-300, 12 - 1e-15]])
    batch = TABLE41.normalised_memberships_batch(values.reshape(-1, 5))
    assert batch.shape == (values.size // 5, 5, 7)
    rows = np.concatenate([TABLE41.normalised_memberships_of(values[i : i + 4].tolist())
                           for i in range(0, values.size, 4)])  # fmt: skip
    np.testing.assert_array_equal(batch.reshape(-1, 7), rows)
    with pytest.raises(ValueError, match="finite"):
        TABLE41.normalised_memberships_batch(np.array([1.0, np.nan]))


def _observations(rng: np.random.Generator, n_envs: int, steps: int) -> np.ndarray:
    """Smooth random tracking errors, up to 0.3–2× the saturation level (per row), so that every rule fires,
    penalties change sign, the convergence gate is crossed and the scaling factors grow on the small-error rows."""
    obs = np.zeros((steps, n_envs, 9))
    phase = rng.uniform(0, 2 * np.pi, (n_envs, 4))
    freq = rng.uniform(0.01, 0.2, (n_envs, 4))
    t = np.arange(steps)[:, None, None]
    amplitude = np.linspace(0.3, 2.0, n_envs)[:, None] * 6.0
    wave = amplitude * (np.sin(freq * t + phase) + 0.1 * rng.standard_normal((steps, n_envs, 4)))
    obs[..., 0] = t[..., 0] * 0.01
    obs[..., 1:3] = rng.uniform(-1, 1, (n_envs, 2))  # q
    obs[..., 5:7] = obs[..., 1:3] + wave[..., :2] / np.array(GAINS["ge"])  # q_ref
    obs[..., 7:9] = obs[..., 3:5] + wave[..., 2:] / np.array(GAINS["gc"])
    return obs.astype(np.float32)


@pytest.mark.parametrize("kwargs", [
    {},
    {"delay": 0},
    {"keep_learning": True, "scaling_interval": None},
    {"convergence_gate": None, "scaling_interval": 7, "learning_gain": 0.5},
    {"adapt_scaling": False},
], ids=["default", "delay0", "keep_learning", "no_gate", "no_scaling"])  # fmt: skip
def test_batch_rows_equal_per_plant_controllers_bit_for_bit(kwargs: dict[str, Any]) -> None:
    n_envs, steps = 6, 400
    obs = _observations(np.random.default_rng(1), n_envs, steps)
    singles = [SelfOrganizingFuzzy(LAYOUT, **GAINS, **kwargs) for _ in range(n_envs)]
    batch = singles[0].batch(n_envs)
    assert isinstance(batch, SelfOrganizingFuzzyBatch)
    ends = {37: [0], 120: [2, 3], 121: [3], 250: [0, 1, 2, 3, 4, 5], 333: [5]}  # rows whose trial ends there
    batch.reset()
    for s in singles:
        s.reset()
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
        np.testing.assert_array_equal(batch.rule_table[i], s.rule_table)
        np.testing.assert_array_equal(batch.ge[i], s.ge)
        np.testing.assert_array_equal(batch.gc[i], s.gc)
        assert batch.trials[i] == s.trials
    if kwargs.get("adapt_scaling", True) is not False and kwargs.get("scaling_interval", 100) is not None:
        assert not np.array_equal(batch.ge, np.broadcast_to(singles[0].ge0, batch.ge.shape))  # scaling did update
    assert not np.array_equal(batch.rule_table[0], singles[0].initial_table)  # and the rules learned


def test_episode_start_resets_the_rows_it_marks_and_fixed_rules_batch_too() -> None:
    obs = _observations(np.random.default_rng(2), 3, 60)
    batch = SelfOrganizingFuzzy(LAYOUT, **GAINS).batch(3)
    fresh = SelfOrganizingFuzzy(LAYOUT, **GAINS)
    for k in range(50):
        batch.predict(obs[k])
    u, _ = batch.predict(obs[50], episode_start=np.array([False, True, False]))
    np.testing.assert_array_equal(u[1], fresh.predict(obs[50, 1])[0])
    np.testing.assert_array_equal(batch.rule_table[1], fresh.rule_table)
    assert not np.array_equal(batch.rule_table[0], fresh.rule_table)
    fixed = FixedRuleFuzzy(LAYOUT, **GAINS)
    fixed_batch = fixed.batch(3)
    for k in range(20):
        np.testing.assert_array_equal(fixed_batch.predict(obs[k])[0], np.stack([fixed.predict(o)[0] for o in obs[k]]))


def test_bad_batch_inputs_raise_naming_the_value() -> None:
    sofc = SelfOrganizingFuzzy(LAYOUT, **GAINS)
    with pytest.raises(ValueError, match="num_envs must be an integer >= 1, got 0"):
        sofc.batch(0)
    batch = sofc.batch(2)
    with pytest.raises(ValueError, match=r"observation shape \(3, 9\) must be \(2, >= 9\)"):
        batch.predict(np.zeros((3, 9)))
    with pytest.raises(ValueError, match=r"observation shape \(9,\)"):
        batch.predict(np.zeros(9))
    bad = np.zeros((2, 9))
    bad[1, 6] = np.nan
    with pytest.raises(ValueError, match=r"observation\[1, 6\] = nan is not finite"):
        batch.predict(bad)
    huge = np.zeros((2, 9))
    huge[0, 5] = 1e308
    with pytest.raises(ValueError, match=r"row 0, scaled input 0 .* overflows"):
        batch.predict(huge)
    with pytest.raises(ValueError, match=r"env indices \[2\] outside 0..1"):
        batch.reset([2])


def test_a_training_sized_batch_equals_its_per_plant_controllers() -> None:
    """1024 rows (the residual trainings' batch): the stacked matmuls give the per-plant sums at this size too."""
    n_envs, steps = 1024, 25
    obs = _observations(np.random.default_rng(3), n_envs, steps)
    singles = [SelfOrganizingFuzzy(LAYOUT, **GAINS, delay=3, scaling_interval=10) for _ in range(n_envs)]
    batch = singles[0].batch(n_envs)
    for k in range(steps):
        u_single = np.stack([s.predict(obs[k, i])[0] for i, s in enumerate(singles)])
        np.testing.assert_array_equal(batch.predict(obs[k])[0], u_single, err_msg=f"step {k}")
    np.testing.assert_array_equal(batch.rule_table, np.stack([s.rule_table for s in singles]))

"""N self-organizing fuzzy controllers as one set of arrays, for a batched env (N plants, one per row).

:class:`SelfOrganizingFuzzyBatch` is N independent copies of a :class:`~agents.sofc.SelfOrganizingFuzzy`
(or :class:`~agents.sofc.FixedRuleFuzzy`): each row has its own rule table ``(n, 7, 7)``, scaling factors,
firing-strength history and trial, and learns only from its own plant; ``reset(envs)`` ends the trials of
the rows named. It exists for speed (residual RL over the SOFC on 1024 batched plants called the per-plant
controller 1024 times per step, ~30 µs each); the control law is the per-plant one, operation for operation,
so row i's torques equal, bit for bit, those of a per-plant instance driven by row i's observations
(``tests/agents/test_sofc_batch.py``). The steps that are Python scalars in the per-plant controller
(penalty, performance table, the branch that skips a table update when no penalty fires) are numpy masks
here; the 49-rule sums keep the per-plant matmul shape ``(1, 49) @ (49, 1)`` per joint, stacked.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from agents.sofc.tables import _PEAKS, _VALUES, TABLE41
from fuzzy_envs import validation as check

Array = NDArray[np.float64]

__all__ = ["SelfOrganizingFuzzyBatch"]


def _interp5_batch(x: Array) -> Array:
    """:func:`agents.sofc.tables._interp5` elementwise (the same operations, clamped at ±6)."""
    peaks, values = np.asarray(_PEAKS), np.asarray(_VALUES)
    i = np.minimum(((x + 6.0) / 3.0).astype(np.int64), 3)
    i = np.clip(i, 0, 3)  # below −6 the index would be negative; the clamp below sets those entries
    f = (x - peaks[i]) / 3.0
    out = values[i] + f * (values[i + 1] - values[i])
    out[x <= -6.0] = -1.0
    out[x >= 6.0] = 1.0
    return out


class SelfOrganizingFuzzyBatch:
    """N copies of ``controller`` (at the start of a trial, with its current rule table and scaling factors),
    one per row of a ``(N, obs_dim)`` observation batch.

    Args:
        controller: the per-plant controller whose configuration (layout, GE₀/GC₀/GU, actuator range,
            learning and scaling settings, initial table) every row takes.
        num_envs: N ≥ 1.

    Attributes (row i is plant i): ``rule_table`` ``(N, n, 7, 7)`` [levels], ``ge`` / ``gc`` ``(N, n)``
    [1/rad, s/rad], ``trials`` ``(N,)``.
    """

    stateful = True

    def __init__(self, controller: Any, num_envs: int) -> None:
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"num_envs must be an integer >= 1, got {num_envs!r}")
        c = controller
        self.num_envs, self.n_joints, self.obs_dim = int(num_envs), c.n_joints, c.obs_dim
        n, big = c.n_joints, int(num_envs)
        self._ref_idx, self._meas_idx = np.array(c._ref_idx), np.array(c._meas_idx)
        self.gu = np.array(c.gu)
        self.action_low, self.action_high = np.array(c.action_low), np.array(c.action_high)
        self.ge0, self.gc0, self.initial_table = np.array(c.ge0), np.array(c.gc0), np.array(c.initial_table)
        self.learning_gain, self.delay, self.keep_learning = c.learning_gain, c.delay, c.keep_learning
        self.adapt_scaling, self.scaling_interval = c.adapt_scaling, c.scaling_interval
        self.scaling_target, self.scaling_step = c.scaling_target, c.scaling_step
        self.scaling_bounds, self.rate_scaling_bounds = c.scaling_bounds, c.rate_scaling_bounds
        self._gate, self._gamma_corr, self._hist_len = c._gate, c._gamma_corr, c._hist_len
        self._dtype = np.dtype(c.action_dtype)
        self._who = f"{type(self).__name__}.predict"
        self.rule_table = np.broadcast_to(c.rule_table, (big, n, 7, 7)).copy()
        self.ge = np.broadcast_to(c.ge, (big, n)).copy()
        self.gc = np.broadcast_to(c.gc, (big, n)).copy()
        self.trials = np.full(big, c.trials, dtype=np.int64)
        self._w_hist = np.zeros((big, self._hist_len, n, 7, 7))
        self._has_hist = np.zeros((big, self._hist_len), dtype=bool)
        self._peak = np.zeros((big, 2 * n))
        self._steps = np.zeros(big, dtype=np.int64)
        self._since_scaling = np.zeros(big, dtype=np.int64)
        self._rows = np.arange(big)

    # --- state ----------------------------------------------------------------------------------
    def _gains(self) -> Array:
        return np.concatenate([self.ge, self.gc], axis=1)

    def _update_scaling(self, rows: NDArray[np.intp]) -> None:
        """:func:`agents.sofc.learning.rescaled_gains` for ``rows``; their peaks and interval counts restart."""
        n, k = self.n_joints, self.scaling_step
        peak = np.maximum(self._peak[rows], 1e-12)
        factor = np.clip(self.scaling_target / peak, 1.0 / k, k)
        (lo, hi), (rlo, rhi) = self.scaling_bounds, self.rate_scaling_bounds
        self.ge[rows] = np.clip(self.ge[rows] * factor[:, :n], self.ge0 * lo, self.ge0 * hi)
        self.gc[rows] = np.clip(self.gc[rows] * factor[:, n:], self.gc0 * rlo, self.gc0 * rhi)
        self._peak[rows] = 0.0
        self._since_scaling[rows] = 0

    def reset(self, envs: ArrayLike | None = None) -> None:
        """End the trials of rows ``envs`` (indices; ``None``: all), as
        :meth:`agents.sofc.SelfOrganizingFuzzy.reset` does for one plant."""
        rows = self._rows if envs is None else np.asarray(envs, dtype=np.intp).reshape(-1)
        if rows.size and (rows.min() < 0 or rows.max() >= self.num_envs):
            raise ValueError(f"{type(self).__name__}.reset: env indices {rows.tolist()} outside 0..{self.num_envs - 1}")
        ran = rows[self._steps[rows] > 0]
        if ran.size:
            if self.keep_learning:
                if self.adapt_scaling:
                    due = ran[self._since_scaling[ran] > 0]
                    if due.size:
                        self._update_scaling(due)
                self.trials[ran] += 1
            else:
                self.rule_table[ran] = self.initial_table
                self.ge[ran], self.gc[ran] = self.ge0, self.gc0
        self._has_hist[rows] = False
        self._peak[rows] = 0.0
        self._steps[rows] = 0
        self._since_scaling[rows] = 0

    # --- the control law ------------------------------------------------------------------------
    def predict(self, observation: ArrayLike, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[NDArray[Any], None]:
        """Torques ``(N, n)`` (the controller's action dtype, clipped to the actuator range) for the batch
        ``(N, obs_dim)``; every row learns from its own observation. ``episode_start`` ``(N,)`` ends the trials of
        the rows it marks first."""
        v = check.batch_observation(observation, self.num_envs, self.obs_dim, self._who)
        starts = check.marked_rows(episode_start)
        if starts.size:
            self.reset(starts)
        n, big = self.n_joints, self.num_envs
        x = (v[:, self._ref_idx] - v[:, self._meas_idx]) * self._gains()  # (N, 2n)
        if not np.all(np.isfinite(x)):
            row, k = np.argwhere(~np.isfinite(x))[0]
            raise ValueError(
                f"{self._who}: row {row}, scaled input {k} = (reference − measured) × gain {self._gains()[row, k]} "
                "overflows although the observation is finite (far outside the robot's range?)"
            )
        np.maximum(self._peak, np.abs(x), out=self._peak)
        z = np.clip(x, -6.0, 6.0)
        mu = TABLE41.normalised_memberships_batch(z + 6.0)  # (N, 2n, 7)
        w = mu[:, :n, :, None] * mu[:, n:, None, :]  # (N, n, 7, 7)
        table = self.rule_table
        if self.learning_gain > 0:
            slot = self._steps % self._hist_len
            if self.delay == 0:
                responsible, valid = w, np.ones(big, dtype=bool)
            else:
                responsible, valid = self._w_hist[self._rows, slot], self._has_hist[self._rows, slot]
            e, ed = z[:, :n], z[:, n:]
            gated = (e * ed < 0.0) & ((e > self._gate) | (-e > self._gate))
            p = np.where(gated, 0.0, self._gamma_corr * _interp5_batch(e))  # (N, n) [levels]
            rows = np.flatnonzero(valid & np.any(p != 0.0, axis=1))
            if rows.size:
                # w >= 0 and every table stays in [−6, 6], so clipping both sides is the per-plant update
                updated = table[rows] + responsible[rows] * p[rows][:, :, None, None]
                table[rows] = np.clip(updated, -6.0, 6.0)
            self._w_hist[self._rows, slot] = w
            self._has_hist[self._rows, slot] = True
        if self.adapt_scaling:
            self._since_scaling += 1
            if self.scaling_interval is not None:
                due = np.flatnonzero(self._since_scaling >= self.scaling_interval)
                if due.size:
                    self._update_scaling(due)
        self._steps += 1
        y = (w.reshape(big * n, 1, 49) @ table.reshape(big * n, 49, 1)).reshape(big, n)
        u = self.gu * y
        if np.any(np.isnan(u)):
            row = int(np.flatnonzero(np.isnan(u).any(axis=1))[0])
            raise ValueError(f"{self._who}: row {row} gave action {u[row].tolist()} (not a number)")
        return np.clip(u, self.action_low, self.action_high).astype(self._dtype), None

    def __repr__(self) -> str:
        return f"{type(self).__name__}(num_envs={self.num_envs}, n_joints={self.n_joints})"


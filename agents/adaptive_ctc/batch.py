"""N adaptive fuzzy computed-torque controllers as one set of arrays, for a batched env (N plants, one per row).

:class:`AdaptiveFuzzyCTCBatch` is N independent copies of an :class:`~agents.adaptive_ctc.AdaptiveFuzzyCTC`: each
row has its own θ_f ``(2, 5, 5)`` and θ_g ``(3, 5, 5)``, adapts from its own plant only, and ``reset(envs)`` starts
the episodes of the rows named. It exists for speed (residual RL over the AFC on 1024 batched plants called the
per-plant controller 1024 times per step); the law is the per-plant one, operation for operation, so row i's
torques equal, bit for bit, a per-plant instance's on row i (``tests/agents/test_adaptive_ctc_batch.py``). The one
step numpy does not reproduce to the last bit is ``math.hypot`` (CPython's differs from the C library's in ~0.5 %
of cases): the eigenvalue check runs on ``numpy.hypot`` with a margin, and every rule within that margin of an
eigenvalue bound (the projection's rare case) takes the per-plant scalar code.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from agents.fuzzy import partition_segments
from fuzzy_envs import validation as check

Array = NDArray[np.float64]

__all__ = ["AdaptiveFuzzyCTCBatch"]

#: relative margin of the vectorised eigenvalue check: numpy.hypot is within a few ulp of math.hypot
_MARGIN = 1e-12


def _project(a: float, b: float, d: float, lo: float, hi: float) -> tuple[float, float, float]:
    """The per-plant eigenvalue clipping of one symmetric 2×2 ``[[a, b], [b, d]]`` (AdaptiveFuzzyCTC._update)."""
    half_tr, rad = 0.5 * (a + d), math.hypot(0.5 * (a - d), b)
    lam_lo, lam_hi = half_tr - rad, half_tr + rad
    if lam_lo < lo or lam_hi > hi:
        c_lo = lo if lam_lo < lo else hi if lam_lo > hi else lam_lo
        c_hi = lo if lam_hi < lo else hi if lam_hi > hi else lam_hi
        phi = 0.5 * math.atan2(2.0 * b, a - d)
        c, s = math.cos(phi), math.sin(phi)
        a, b, d = c_hi * c * c + c_lo * s * s, (c_hi - c_lo) * c * s, c_hi * s * s + c_lo * c * c
    return a, b, d


class AdaptiveFuzzyCTCBatch:
    """N copies of ``controller`` (with its current θ), one per row of a ``(N, obs_dim)`` observation batch.

    Args:
        controller: the per-plant controller whose configuration (layout, gains, rates, bounds, partitions,
            initial θ) every row takes.
        num_envs: N ≥ 1.

    Attributes (row i is plant i): ``theta_f`` ``(N, 2, 5, 5)`` [rad/s²], ``theta_g`` ``(N, 3, 5, 5)``
    [kg·m²] (``estimate="G"``: [1/(kg·m²)]), ``n_updates`` ``(N,)``.
    """

    stateful = True

    def __init__(self, controller: Any, num_envs: int) -> None:
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"num_envs must be an integer >= 1, got {num_envs!r}")
        c, big = controller, int(num_envs)
        self._proto = c
        self.num_envs, self.obs_dim = big, c.obs_dim
        self._idx = tuple(c._idx)
        self._cq, self._cqd = np.array(c.q_centres), np.array(c.qd_centres)
        self._rules_f = np.array(c._rules_f)  # (4, 4, 8): flat θ_f indices of the active rules per (k1, k2)
        self._rules_g = np.array(c._rules_g)  # (4, 4, 12)
        self._gains, self._bounds, self._steps = c._gains, c._bounds, c._steps
        self.epsilon, self._inverse = c.epsilon, c._inverse
        self.freeze_on_saturation, self.warm_start = c.freeze_on_saturation, c.warm_start
        self.f_bound, self.eig_min, self.eig_max = c.f_bound, c.eig_min, c.eig_max
        self.action_low, self.action_high = np.array(c.action_low), np.array(c.action_high)
        self._dtype = np.dtype(c.action_dtype)
        self._who = f"{type(self).__name__}.predict"
        self.theta_f = np.broadcast_to(c.theta_f, (big, 2, 5, 5)).copy()
        self.theta_g = np.broadcast_to(c.theta_g, (big, 3, 5, 5)).copy()
        self.n_updates = np.full(big, c.n_updates, dtype=np.int64)
        self._rows = np.arange(big)

    def reset(self, envs: ArrayLike | None = None) -> None:
        """New episodes for rows ``envs`` (indices; ``None``: all): their initial θ return unless ``warm_start``."""
        rows = self._rows if envs is None else np.asarray(envs, dtype=np.intp).reshape(-1)
        if rows.size and (rows.min() < 0 or rows.max() >= self.num_envs):
            raise ValueError(f"{type(self).__name__}.reset: env indices {rows.tolist()} outside 0..{self.num_envs - 1}")
        if self.warm_start or rows.size == 0:
            return
        c = self._proto
        self.theta_f[rows] = c.f0[:, None, None]
        self.theta_g[rows] = 0.0
        self.theta_g[rows, 0] = c._g0[0]
        self.theta_g[rows, 2] = c._g0[1]
        self.n_updates[rows] = 0

    def predict(self, observation: ArrayLike, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[NDArray[Any], None]:
        """Torques ``(N, 2)`` [N·m] (the controller's action dtype, clipped to the bounds) for the batch
        ``(N, obs_dim)``; every row adapts its θ by one control period. ``episode_start`` ``(N,)`` resets the rows
        it marks first."""
        v = check.batch_observation(observation, self.num_envs, self.obs_dim, self._who)
        starts = check.marked_rows(episode_start)
        if starts.size:
            self.reset(starts)
        with np.errstate(over="ignore", invalid="ignore"):  # an overflow is refused below, naming the row
            return self._act(v)

    def _act(self, v: Array) -> NDArray[Any]:
        iq, iqd, iqr, iqdr, iqddr = self._idx
        q1, q2, qd2 = v[:, iq], v[:, iq + 1], v[:, iqd + 1]
        e1, e2 = v[:, iqr] - q1, v[:, iqr + 1] - q2
        de1, de2 = v[:, iqdr] - v[:, iqd], v[:, iqdr + 1] - qd2
        k1, a1 = partition_segments(self._cq, q1)
        k2, a2 = partition_segments(self._cq, q2)
        kd, ad = partition_segments(self._cqd, qd2)
        wf = np.stack([(1 - a1) * (1 - a2), (1 - a1) * a2, a1 * (1 - a2), a1 * a2], axis=1)  # (N, 4)
        wg = np.stack([(1 - a2) * (1 - ad), (1 - a2) * ad, a2 * (1 - ad), a2 * ad], axis=1)
        idx_f, idx_g = self._rules_f[k1, k2], self._rules_g[k2, kd]  # (N, 8), (N, 12)
        flat_f, flat_g = self.theta_f.reshape(self.num_envs, 50), self.theta_g.reshape(self.num_envs, 75)
        rows = self._rows[:, None]
        tf, tg = flat_f[rows, idx_f], flat_g[rows, idx_g]

        def weighted(w: Array, t: Array, j: int) -> Array:
            return w[:, 0] * t[:, j] + w[:, 1] * t[:, j + 1] + w[:, 2] * t[:, j + 2] + w[:, 3] * t[:, j + 3]

        f1, f2 = weighted(wf, tf, 0), weighted(wf, tf, 4)
        g11, g12, g22 = weighted(wg, tg, 0), weighted(wg, tg, 4), weighted(wg, tg, 8)
        kp1, kp2, kv1, kv2 = self._gains
        w1 = v[:, iqddr] + kv1 * de1 + kp1 * e1 - f1
        w2 = v[:, iqddr + 1] + kv2 * de2 + kp2 * e2 - f2
        if self._inverse:
            det = g11 * g22 - g12 * g12
            m11, m12, m22 = g22 / det, -g12 / det, g11 / det
        else:
            m11, m12, m22 = g11, g12, g22
        tau1, tau2 = m11 * w1 + m12 * w2, m12 * w1 + m22 * w2
        s1, s2 = self.epsilon * e1 + de1, self.epsilon * e2 + de2
        finite = np.isfinite(tau1) & np.isfinite(tau2) & np.isfinite(s1) & np.isfinite(s2)
        if not np.all(finite):
            row = int(np.flatnonzero(~finite)[0])
            raise ValueError(
                f"{self._who}: row {row}: torque ({tau1[row]}, {tau2[row]}) or sliding variable ({s1[row]}, "
                f"{s2[row]}) is not finite although the observation is; the errors overflowed (observation far "
                "outside the robot's range?)"
            )
        lo1, lo2, hi1, hi2 = self._bounds
        saturated = ~((lo1 <= tau1) & (tau1 <= hi1) & (lo2 <= tau2) & (tau2 <= hi2))
        upd = self._rows if not self.freeze_on_saturation else np.flatnonzero(~saturated)
        if upd.size:
            r1, r2 = (tau1, tau2) if self._inverse else (w1, w2)
            self._update(upd, idx_f[upd], idx_g[upd], wf[upd], wg[upd], tf[upd], tg[upd], s1[upd], s2[upd],
                         r1[upd], r2[upd])  # fmt: skip
        tau = np.stack([tau1, tau2], axis=1)
        return np.clip(tau, self.action_low, self.action_high).astype(self._dtype), None

    def _update(self, upd: NDArray[np.intp], idx_f: NDArray[np.intp], idx_g: NDArray[np.intp], wf: Array, wg: Array,
                tf: Array, tg: Array, s1: Array, s2: Array, w1: Array, w2: Array) -> None:
        """AdaptiveFuzzyCTC._update for the rows ``upd`` (their active-rule indices, weights, θ entries, s and the
        G law's regressor), vectorised; the projection of a rule near an eigenvalue bound in scalar code."""
        cf1, cf2, cg11, cg12, cg22 = self._steps
        df1, df2 = cf1 * s1, cf2 * s2
        d11, d12, d22 = cg11 * s1 * w1, cg12 * (s1 * w2 + s2 * w1), cg22 * s2 * w2
        fb, lo, hi = self.f_bound, self.eig_min, self.eig_max
        new_f = np.empty_like(tf)
        new_g = np.empty_like(tg)
        for r in range(4):
            x = wf[:, r]
            new_f[:, r] = np.clip(tf[:, r] - df1 * x, -fb, fb)
            new_f[:, r + 4] = np.clip(tf[:, r + 4] - df2 * x, -fb, fb)
            x = wg[:, r]
            a, b, d = tg[:, r] + d11 * x, tg[:, r + 4] + d12 * x, tg[:, r + 8] + d22 * x
            half_tr, rad = 0.5 * (a + d), np.hypot(0.5 * (a - d), b)
            slack = _MARGIN * (np.abs(half_tr) + rad) + 1e-300
            near = (half_tr - rad < lo + slack) | (half_tr + rad > hi - slack)
            for i in np.flatnonzero(near).tolist():
                a[i], b[i], d[i] = _project(float(a[i]), float(b[i]), float(d[i]), lo, hi)
            new_g[:, r], new_g[:, r + 4], new_g[:, r + 8] = a, b, d
        rows = upd[:, None]
        self.theta_f.reshape(self.num_envs, 50)[rows, idx_f] = new_f
        self.theta_g.reshape(self.num_envs, 75)[rows, idx_g] = new_g
        self.n_updates[upd] += 1

    def __repr__(self) -> str:
        return f"{type(self).__name__}(num_envs={self.num_envs})"

"""Joint references of N envs evaluated as arrays: one shared table for a fixed reference, per-env
parameters for the random sum-of-sines family (the single env's values, same operations).

Both give, for every env i at its step k_i, the packed row (q_d, q̇_d, q̈_d) (N, 3n) at t = k_i·Δt and the
look-ahead positions q_d(t + j·Δt), j = 1..K, joint-major per j (N, n·K) — the single env's observation
fields ``q_ref``, ``qd_ref``, ``qdd_ref`` and ``lookahead`` [rad, rad/s, rad/s²].
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from fuzzy_envs.tasks.references import JointReference, SumOfSines

Array = NDArray[np.float64]


class FixedReferenceTable:
    """One reference shared by every env, tabulated on the control grid t = k·Δt, k = 0..rows−1
    (the single env's ``_tabulate_reference`` grid, so the values are the same floats).

    Memory: rows × 3n doubles (a 20 s episode at 1 ms: 0.96 MB for 2 joints).
    """

    def __init__(self, reference: JointReference, control_dt: float, max_steps: int, lookahead: int) -> None:
        self.reference = reference
        self.n_dof = reference.n_dof
        self.lookahead = lookahead
        rows = max_steps + lookahead + 2
        grid = np.arange(rows) * control_dt
        qg, qdg, qddg = reference(grid)
        self._q = np.ascontiguousarray(qg)
        self._table = np.ascontiguousarray(np.concatenate([qg, qdg, qddg], axis=1))
        if self._table.shape[1] != 3 * self.n_dof or not np.isfinite(self._table).all():
            raise ValueError(
                f"the reference {type(reference).__name__} must give finite (q_d, q̇_d, q̈_d) of {self.n_dof} joints"
            )
        self._ahead = np.arange(1, lookahead + 1)

    def rows(self, k: NDArray[np.intp]) -> tuple[Array, Array | None]:
        """(N, 3n) rows at steps ``k`` (N,) and the (N, n·K) look-ahead (``None`` if K = 0)."""
        row = self._table[k]
        if not self.lookahead:
            return row, None
        return row, self._q[k[:, None] + self._ahead].reshape(len(k), -1)


class SumOfSinesBatch:
    """N :class:`~fuzzy_envs.tasks.references.SumOfSines` references (the random family), one per env:
    q_d = q_c + Σ_k A_k [sin(2π f_k t + φ_k) − sin φ_k] per joint, with the single env's operation order.

    Args:
        n_envs: N.
        n_dof: joints n.
        n_terms: sines per joint K.
        control_dt: the control period Δt [s].
        lookahead: look-ahead steps.
    """

    def __init__(self, n_envs: int, n_dof: int, n_terms: int, control_dt: float, lookahead: int) -> None:
        shape = (n_envs, n_terms, n_dof)
        self.n_dof = n_dof
        self.control_dt = control_dt
        self.lookahead = lookahead
        self._center = np.zeros((n_envs, n_dof))
        self._amp = np.zeros(shape)
        self._w = np.zeros(shape)
        self._phase = np.zeros(shape)
        self._sin_phase = np.zeros(shape)
        self._aw = np.zeros(shape)
        self._naw2 = np.zeros(shape)
        self.references: list[SumOfSines | None] = [None] * n_envs
        self._offsets = np.arange(lookahead + 1)

    def set(self, i: int, ref: SumOfSines) -> None:
        """Env ``i``'s reference for this episode."""
        if not isinstance(ref, SumOfSines) or np.shape(ref.amplitude) != self._amp.shape[1:]:
            raise TypeError(f"SumOfSinesBatch needs SumOfSines of shape {self._amp.shape[1:]}, got {ref!r}")
        self.references[i] = ref
        a, f, ph = (np.asarray(x) for x in (ref.amplitude, ref.frequency_hz, ref.phase))
        w = 2 * np.pi * f
        self._center[i] = ref.center
        self._amp[i], self._w[i], self._phase[i] = a, w, ph
        self._sin_phase[i] = np.sin(ph)
        self._aw[i] = a * w
        self._naw2[i] = -a * w**2

    def rows(self, k: NDArray[np.intp]) -> tuple[Array, Array | None]:
        """(N, 3n) rows at steps ``k`` (N,) and the (N, n·K) look-ahead (``None`` if K = 0)."""
        n = self.n_dof
        t = (k[:, None] + self._offsets) * self.control_dt  # (N, K+1): now and the look-ahead times
        arg = self._w[:, None] * t[:, :, None, None] + self._phase[:, None]  # (N, K+1, terms, n)
        s = np.sin(arg)
        q = self._center[:, None] + np.sum(self._amp[:, None] * (s - self._sin_phase[:, None]), axis=2)
        now_s, now_c = s[:, 0], np.cos(arg[:, 0])
        row = np.empty((len(k), 3 * n))
        row[:, :n] = q[:, 0]
        row[:, n : 2 * n] = np.sum(self._aw * now_c, axis=1)
        row[:, 2 * n :] = np.sum(self._naw2 * now_s, axis=1)
        if not self.lookahead:
            return row, None
        return row, q[:, 1:].reshape(len(k), -1)

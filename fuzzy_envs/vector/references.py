"""Joint references of N envs evaluated as arrays: one shared table for a fixed reference, per-env
parameters for the random families — sums of sines, and steps over sums of sines (the single env's values, same
operations).

Both give, for every env i at its step k_i, the packed column (q_d, q̇_d, q̈_d) (3n, N) at t = k_i·Δt and the
look-ahead positions q_d(t + j·Δt), j = 1..K, joint-major per j (n·K, N) — the single env's observation
fields ``q_ref``, ``qd_ref``, ``qdd_ref`` and ``lookahead`` [rad, rad/s, rad/s²], one column per env (the
batched envs keep their arrays joint-major: a row per joint is contiguous over the envs).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from fuzzy_envs.tasks.references import JointReference, StepsAndSines, SumOfSines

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
        grid: Array = np.arange(rows, dtype=float) * control_dt
        qg, qdg, qddg = reference(grid)
        table = np.concatenate([qg, qdg, qddg], axis=1)
        if table.shape[1] != 3 * self.n_dof or not np.isfinite(table).all():
            raise ValueError(
                f"the reference {type(reference).__name__} must give finite (q_d, q̇_d, q̈_d) of {self.n_dof} joints"
            )
        self._table = np.ascontiguousarray(table.T)  # (3n, rows)
        self._q = np.ascontiguousarray(qg.T)  # (n, rows)
        self._ahead = np.arange(1, lookahead + 1)
        rest = getattr(reference, "start_position", None)  # a step: the arm rests where it was before it
        self._start = self._q[:, :1] if rest is None else np.asarray(rest, float).reshape(-1, 1)

    def start(self, idx: NDArray[np.intp]) -> Array:
        """(n, 1) where every env starts the arm before its initial error: the reference's ``start_position``
        if it has one, else q_d(0) (the single env's rule)."""
        return self._start

    def columns(self, k: NDArray[np.intp] | int, idx: NDArray[np.intp] | slice = slice(None)) -> tuple[
        Array, Array | None
    ]:
        """(3n, N) columns at steps ``k`` (N,) — or (3n, 1) for one step ``k`` shared by every env — and the
        (n·K, N) look-ahead (``None`` if K = 0); ``idx`` (which envs ``k`` belongs to) is not needed here."""
        if isinstance(k, int | np.integer):
            col = self._table[:, k : k + 1]
            ahead = self._q[:, k + 1 : k + 1 + self.lookahead].T.reshape(-1, 1) if self.lookahead else None
            return col, ahead
        col = self._table[:, k]
        if not self.lookahead:
            return col, None
        ahead = self._q[:, self._ahead[:, None] + k]  # (n, K, N)
        return col, ahead.transpose(1, 0, 2).reshape(-1, len(k))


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
        shape = (n_terms, n_dof, n_envs)
        self.n_dof = n_dof
        self.n_terms = n_terms
        self.control_dt = control_dt
        self.lookahead = lookahead
        self._center = np.zeros((n_dof, n_envs))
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
        if not isinstance(ref, SumOfSines) or np.shape(ref.amplitude) != self._amp.shape[:2]:
            raise TypeError(f"SumOfSinesBatch needs SumOfSines of shape {self._amp.shape[:2]}, got {ref!r}")
        self.references[i] = ref
        a, f, ph = (np.asarray(x) for x in (ref.amplitude, ref.frequency_hz, ref.phase))
        w = 2 * np.pi * f
        self._center[:, i] = ref.center
        self._amp[:, :, i], self._w[:, :, i], self._phase[:, :, i] = a, w, ph
        self._sin_phase[:, :, i] = np.sin(ph)
        self._aw[:, :, i] = a * w
        self._naw2[:, :, i] = -a * w**2

    def columns(self, k: NDArray[np.intp] | int, idx: NDArray[np.intp] | slice = slice(None)) -> tuple[
        Array, Array | None
    ]:
        """(3n, k) columns of the envs ``idx`` at their steps ``k`` (k,) — or one step ``k`` shared by them —
        and the (n·K, k) look-ahead (``None`` if K = 0)."""
        n = self.n_dof
        amp, w, ph, sph = (x[:, :, idx] for x in (self._amp, self._w, self._phase, self._sin_phase))
        t = (self._offsets[:, None] + np.asarray(k)) * self.control_dt  # (K+1, N) or (K+1, 1)
        arg = w * t[:, None, None, :] + ph  # (K+1, terms, n, N)
        s = np.sin(arg)
        q = self._center[:, idx] + np.sum(amp * (s - sph), axis=1)  # (K+1, n, N)
        q = self._add_steps(q, t, idx)
        m = q.shape[-1]
        col = np.empty((3 * n, m))
        col[:n] = q[0]
        col[n : 2 * n] = np.sum(self._aw[:, :, idx] * np.cos(arg[0]), axis=0)
        col[2 * n :] = np.sum(self._naw2[:, :, idx] * s[0], axis=0)
        if not self.lookahead:
            return col, None
        return col, q[1:].reshape(self.lookahead * n, m)  # explicit rows: m = 0 when no env steps

    def _add_steps(self, q: Array, t: Array, idx: NDArray[np.intp] | slice) -> Array:
        """q (K+1, n, N) at times t (K+1, N): a sum of sines has no steps."""
        return q

    def start(self, idx: NDArray[np.intp]) -> Array:
        """(n, k) where the envs ``idx`` start the arm before their initial error: the centre q_c, which is
        q_d(0) of a sum of sines and where a reference with steps rests before its jump at t = 0."""
        return self._center[:, idx]


class StepsAndSinesBatch(SumOfSinesBatch):
    """N :class:`~fuzzy_envs.tasks.references.StepsAndSines` references, one per env: the sines of
    :class:`SumOfSinesBatch` plus Σ_j Δ_j·[t ≥ t_j], added step by step in the single env's order.

    Args:
        n_envs: N.
        n_dof: joints n.
        n_terms: sines per joint K.
        n_steps: steps per reference M.
        control_dt: the control period Δt [s].
        lookahead: look-ahead steps.
    """

    def __init__(self, n_envs: int, n_dof: int, n_terms: int, n_steps: int, control_dt: float, lookahead: int) -> None:
        super().__init__(n_envs, n_dof, n_terms, control_dt, lookahead)
        self._t_step = np.zeros((n_steps, n_envs))
        self._d_step = np.zeros((n_steps, n_dof, n_envs))

    def set(self, i: int, ref: StepsAndSines) -> None:  # type: ignore[override]
        """Env ``i``'s reference for this episode."""
        if not isinstance(ref, StepsAndSines) or np.shape(ref.step_sizes) != self._d_step.shape[:2]:
            raise TypeError(f"StepsAndSinesBatch needs StepsAndSines with steps of shape {self._d_step.shape[:2]}, "
                            f"got {ref!r}")
        super().set(i, ref.sines)
        self._t_step[:, i] = ref.step_times
        self._d_step[:, :, i] = ref.step_sizes

    def _add_steps(self, q: Array, t: Array, idx: NDArray[np.intp] | slice) -> Array:
        t_step, d_step = self._t_step[:, idx], self._d_step[:, :, idx]
        for j in range(t_step.shape[0]):
            q = q + d_step[j] * (t >= t_step[j])[:, None, :]
        return q


"""Rule and membership-function generation for one Jacobian element (seed 000, §II-B…D, Figs. 2–4).

For every Jacobian element J_ij the seed fuzzifies  dθ_ij = dr_i / J_ij  (eq. 4) over
dr_i ∈ [−dr_max, dr_max] and J_ij ∈ [J_min, J_max] (eq. 10):

1. **Range** (eq. 8): J_ij is a sum of DH constants times products of sines and cosines, so
   |J_ij| ≤ J_max = Σ|a_p| + Σ|d_q| over the constants that appear in it (:func:`jacobian_bounds`).
2. **I/O table** (eq. 9): vectors (dr = J·dθ, J, dθ) with J swept from J_min to J_max in J_max/1000
   steps and dθ swept over ±dr_max/J_max, which gives exactly the ranges of eq. 10.
3. **Rules** (eqs. 11–15): a grid of triangular partitions (3 evenly spaced sets per input at the
   start, summing to one), rule k = q·N_J + r  "if dr is M_1q and J is M_2r then dθ = w_k", product
   inference and weighted sum.
4. **Learning** (eq. 16): w_k ← w_k − c_w μ_k (dθ_D − dθ) with c_w = 0.6, repeated over the table
   while the mean absolute inference error (eq. 17) falls by more than 5·10⁻⁵ per pass (eq. 18).
5. **Splitting** (Fig. 4, eqs. 19–22): otherwise the region between adjacent set centres with the
   largest summed error is halved (or cut at 1/4 or 3/4 … if a half holds no data) by a new set whose
   rules start at the mean of their neighbours; stop when the error is ≤ 0.0013.

Two readings the seed leaves open, fixed here (see ``GenerationConfig``):

* eq. 16 is written per data vector (sequential LMS).  ``learning="sequential"`` does exactly that (a
  Python loop, slow); the default ``"batch"`` applies the same update averaged over the table
  (w_k ← w_k − c_w Σ_p μ_pk e_p / Σ_p μ_pk), which is vectorised, independent of the table order and
  keeps the exact antisymmetry of the consequents (Table II) instead of the order-dependent bias of the
  seed's centre column.
* the seed does not say along which input R_max is halved; we halve along the input whose new sets
  would remove more of the squared residual inside R_max (a 2-parameter local least-squares fit).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray
from scipy import sparse
from scipy.sparse import linalg as sparse_linalg

from agents.fuzzy import partition_segments
from fuzzy_envs.robots.dh import DHTable

Array = NDArray[np.float64]

__all__ = [
    "ElementModel",
    "GenerationConfig",
    "evaluate_element",
    "generate_element_model",
    "io_table",
    "jacobian_bounds",
]


@dataclass(frozen=True)
class GenerationConfig:
    """Parameters of the rule generation; defaults are the seed's values.

    Attributes:
        dr_max: half-range of the Cartesian-error input dr_i [m] (eq. 10: 0.1 m per control cycle).
        e_stop: inference-error stop e_max (eq. 17, seed: 0.0013) in units of dθ [rad].
        de_threshold: minimum useful drop of the error per pass, e_th (eq. 18, seed: 5·10⁻⁵) [rad].
        c_w: learning rate of the consequents (eq. 16, seed: 0.6).
        j_step: J sweep increment as a fraction of J_max (eq. 9, seed: 1/1000).
        dtheta_step: dθ sweep increment as a fraction of dr_max/J_max (eq. 9's garbled "0.04").
        learning: ``"batch"`` (vectorised eq. 16, default) or ``"sequential"`` (per vector, slow).
        symmetric_splits: split the mirror image of R_max together with it (the table is symmetric
            under J → −J and dr → −dr), which keeps the rule base antisymmetric like Table II.
        max_passes: safety cap on passes over the table.
        max_sets: safety cap on the number of sets per input.
    """

    dr_max: float = 0.1
    e_stop: float = 0.0013
    de_threshold: float = 5e-5
    c_w: float = 0.6
    j_step: float = 1e-3
    dtheta_step: float = 0.04
    learning: Literal["batch", "sequential"] = "batch"
    symmetric_splits: bool = True
    max_passes: int = 20000
    max_sets: int = 400

    def __post_init__(self) -> None:
        for name in ("dr_max", "e_stop", "de_threshold", "c_w", "j_step", "dtheta_step"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"GenerationConfig.{name} = {value!r}; must be a finite number > 0")
        if not (self.j_step <= 0.5 and self.dtheta_step <= 1.0):
            raise ValueError(f"j_step = {self.j_step}, dtheta_step = {self.dtheta_step}; need ≤ 0.5 and ≤ 1")
        if self.learning not in ("batch", "sequential"):
            raise ValueError(f"learning = {self.learning!r}; allowed: 'batch', 'sequential'")


@dataclass(frozen=True)
class ElementModel:
    """A generated fuzzy model of dθ = dr/J (eqs. 11–15) for one range J ∈ [−j_max, j_max].

    Attributes:
        j_max: J_max of eq. 8 [m].
        dr_centers: centres of the triangular sets of dr, ascending [m] (M_1A, M_1B, …).
        j_centers: centres of the sets of J, ascending [m] (M_2A, …).
        weights: consequents w, shape (N_dr, N_J) [rad]; rule k = q·N_J + r is ``weights[q, r]``.
        inference_error: final e_inf on the I/O table (eq. 17) [rad].
        passes: passes over the table; generation_time: wall time [s]; converged: e_inf ≤ e_stop.
    """

    j_max: float
    dr_centers: Array
    j_centers: Array
    weights: Array
    inference_error: float
    passes: int
    generation_time: float
    converged: bool

    @property
    def n_rules(self) -> int:
        """N = N_dr × N_J (eq. 12)."""
        return int(self.weights.size)


def jacobian_bounds(dh: DHTable, n_samples: int = 32, tol: float = 1e-9) -> Array:
    """J_max per element, shape (task_dim, n) [m] (seed eq. 8; J_min = −J_max).

    Column j of the position Jacobian is z_{j−1} × Σ_{k≥j} (a_k x_k + d_k z_{k−1}) (x_k, z_k: axes of
    frame k).  Every bracket [z_{j−1} × x_k]_i, [z_{j−1} × z_{k−1}]_i is a product-of-sines-and-cosines
    expression bounded by 1, so J_max,ij = Σ |a_k| + Σ |d_k| over the brackets that are not identically
    zero (tested on ``n_samples`` deterministic random configurations) — the seed's eq. 8.  The seed
    derives this for twists in {0, ±90°} only; :class:`~agents.fikm.FuzzyInverseKinematics` enforces it.
    """
    rng = np.random.default_rng(0)
    q = rng.uniform(-np.pi, np.pi, size=(n_samples, dh.n_joints))
    frames = dh.link_transforms(q)  # (s, n+1, 4, 4)
    x_axes = frames[:, 1:, :3, 0]  # x_k of frame k, k = 1..n
    z_axes = frames[:, :-1, :3, 2]  # z_{k-1}, k = 1..n
    a, d = np.abs(dh.a), np.abs(dh.d)
    n, m = dh.n_joints, dh.task_dim
    bounds = np.zeros((m, n))
    for j in range(n):  # build-time only
        za = np.cross(z_axes[:, j, None, :], x_axes[:, j:, :])  # (s, n-j, 3)
        zd = np.cross(z_axes[:, j, None, :], z_axes[:, j:, :])
        nz_a = np.abs(za).max(axis=0)[:, :m] > tol  # (n-j, m)
        nz_d = np.abs(zd).max(axis=0)[:, :m] > tol
        bounds[:, j] = (a[j:, None] * nz_a).sum(axis=0) + (d[j:, None] * nz_d).sum(axis=0)
    return bounds


def io_table(j_max: float, cfg: GenerationConfig = GenerationConfig()) -> tuple[Array, Array, Array]:
    """The input/output table of eq. 9: arrays (dr [m], J [m], dθ [rad]), J-major order.

    J runs from −j_max to j_max in ``cfg.j_step·j_max`` steps and dθ from −dr_max/j_max to dr_max/j_max
    in ``cfg.dtheta_step·dr_max/j_max`` steps; dr = J·dθ then spans exactly [−dr_max, dr_max] (eq. 10).
    """
    if not (np.isfinite(j_max) and j_max > 0):
        raise ValueError(f"j_max = {j_max!r}; must be a finite bound > 0 [m]")
    n_j = round(2.0 / cfg.j_step)
    n_t = round(2.0 / cfg.dtheta_step)
    jj = np.linspace(-j_max, j_max, n_j + 1)
    tt = np.linspace(-cfg.dr_max / j_max, cfg.dr_max / j_max, n_t + 1)
    jg, tg = np.meshgrid(jj, tt, indexing="ij")
    return (jg * tg).ravel(), jg.ravel(), tg.ravel()


def evaluate_element(model: ElementModel, dr: Array, jac: Array) -> Array:
    """Fuzzy model output dθ_ij [rad] (eq. 15) for inputs clipped to the universes of discourse."""
    qi, tq = partition_segments(model.dr_centers, np.asarray(dr, dtype=float))
    ri, tr = partition_segments(model.j_centers, np.asarray(jac, dtype=float))
    w = model.weights
    return (1 - tq) * ((1 - tr) * w[qi, ri] + tr * w[qi, ri + 1]) + tq * (
        (1 - tr) * w[qi + 1, ri] + tr * w[qi + 1, ri + 1]
    )


class _Fitter:
    """Mutable working state of the generation of one :class:`ElementModel` (build time only)."""

    def __init__(self, j_max: float, cfg: GenerationConfig) -> None:
        self.cfg = cfg
        self.dr, self.jac, self.target = io_table(j_max, cfg)
        self.dr_c = np.linspace(-cfg.dr_max, cfg.dr_max, 3)
        self.j_c = np.linspace(-j_max, j_max, 3)
        self.w = np.zeros((3, 3))
        self._relocate()

    def _relocate(self) -> None:
        self.rule_idx, self.mu, self.region = _design(self.dr_c, self.j_c, self.dr, self.jac)
        self.mu_sq = np.bincount(self.rule_idx.ravel(), (self.mu**2).ravel(), minlength=self.w.size)

    def output(self) -> Array:
        return np.einsum("kp,kp->p", self.mu, self.w.ravel()[self.rule_idx])

    def learn_pass(self) -> None:
        """One pass of eq. 16 over the table."""
        c_w = self.cfg.c_w
        if self.cfg.learning == "batch":
            err = self.output() - self.target
            grad = np.bincount(self.rule_idx.ravel(), (self.mu * err).ravel(), minlength=self.w.size)
            step = np.divide(grad, self.mu_sq, out=np.zeros_like(grad), where=self.mu_sq > 0)
            self.w -= c_w * step.reshape(self.w.shape)
            return
        w = self.w.ravel().tolist()
        idx, mu = self.rule_idx.T.tolist(), self.mu.T.tolist()
        for (k0, k1, k2, k3), (m0, m1, m2, m3), y in zip(idx, mu, self.target.tolist(), strict=True):
            e = c_w * (m0 * w[k0] + m1 * w[k1] + m2 * w[k2] + m3 * w[k3] - y)
            w[k0] -= e * m0
            w[k1] -= e * m1
            w[k2] -= e * m2
            w[k3] -= e * m3
        self.w = np.asarray(w).reshape(self.w.shape)

    def split(self, abs_err: Array) -> bool:
        """Insert one set in the region with the largest summed error (Fig. 4); False if impossible."""
        n_reg = (self.dr_c.size - 1) * (self.j_c.size - 1)
        reg_err = np.bincount(self.region, abs_err, minlength=n_reg)
        for reg in np.argsort(-reg_err, kind="stable"):
            if reg_err[reg] <= 0:
                return False
            q, r = divmod(int(reg), self.j_c.size - 1)
            inside = self.region == reg
            options = []
            for axis, (centers, lo) in enumerate(((self.dr_c, q), (self.j_c, r))):
                cut = _cut_point(centers[lo], centers[lo + 1], (self.dr if axis == 0 else self.jac)[inside])
                if cut is not None:
                    options.append((self._trial_error(axis, lo, cut), -axis, axis, lo, cut))
            if options:
                _, _, axis, lo, cut = min(options)
                centers = self.dr_c if axis == 0 else self.j_c
                mirrored = self.cfg.symmetric_splits and np.allclose(centers, -centers[::-1], atol=1e-12)
                self._insert(axis, lo, cut)
                centers = self.dr_c if axis == 0 else self.j_c
                if mirrored and not np.any(np.isclose(centers, -cut, rtol=0, atol=1e-12)):
                    self._insert(axis, int(np.searchsorted(centers, -cut)) - 1, -cut)
                return True
        return False

    def _trial_error(self, axis: int, lo: int, cut: float) -> float:
        """Mean |error| of the least-squares consequents after a trial split (chooses the axis only)."""
        dr_c = np.insert(self.dr_c, lo + 1, cut) if axis == 0 else self.dr_c
        j_c = np.insert(self.j_c, lo + 1, cut) if axis == 1 else self.j_c
        idx, mu, _ = _design(dr_c, j_c, self.dr, self.jac)
        n = dr_c.size * j_c.size
        rows = np.broadcast_to(np.arange(mu.shape[1]), mu.shape)
        design = sparse.csr_matrix((mu.ravel(), (rows.ravel(), idx.ravel())), shape=(mu.shape[1], n))
        normal = (design.T @ design).tocsc()
        ridge = 1e-10 * normal.diagonal().max()  # rules without data stay defined
        w = sparse_linalg.spsolve(normal + ridge * sparse.identity(n, format="csc"), design.T @ self.target)
        return float(np.abs(np.einsum("kp,kp->p", mu, w[idx]) - self.target).mean())

    def _insert(self, axis: int, lo: int, cut: float) -> None:
        """New set at ``cut`` after set ``lo``; its rules start at the neighbours' mean (eqs. 19–22)."""
        if axis == 0:
            self.dr_c = np.insert(self.dr_c, lo + 1, cut)
            self.w = np.insert(self.w, lo + 1, 0.5 * (self.w[lo] + self.w[lo + 1]), axis=0)
        else:
            self.j_c = np.insert(self.j_c, lo + 1, cut)
            self.w = np.insert(self.w, lo + 1, 0.5 * (self.w[:, lo] + self.w[:, lo + 1]), axis=1)
        self._relocate()


def _design(dr_c: Array, j_c: Array, dr: Array, jac: Array) -> tuple[NDArray[np.intp], Array, NDArray[np.intp]]:
    """Active rule indices (4, p), their truth values μ (4, p) (eq. 14) and the region of each vector."""
    qi, tq = partition_segments(dr_c, dr)
    ri, tr = partition_segments(j_c, jac)
    nj = j_c.size
    base = qi * nj + ri
    idx = np.stack((base, base + 1, base + nj, base + nj + 1))
    mu = np.stack(((1 - tq) * (1 - tr), (1 - tq) * tr, tq * (1 - tr), tq * tr))
    return idx, mu, qi * (nj - 1) + ri


def _cut_point(lo: float, hi: float, coord: Array) -> float | None:
    """Halve [lo, hi]; if one half is empty, cut the occupied half again (1/4, 3/4, …) (seed §II-D)."""
    a, b = lo, hi
    for _ in range(30):
        mid = 0.5 * (a + b)
        left, right = np.any(coord < mid), np.any(coord > mid)
        if left and right:
            return float(mid)
        if not (left or right):
            return None
        a, b = (a, mid) if left else (mid, b)
    return None


def generate_element_model(j_max: float, cfg: GenerationConfig = GenerationConfig()) -> ElementModel:
    """Run the generation of seed Fig. 3 for J ∈ [−j_max, j_max] and return the model."""
    t0 = time.perf_counter()
    fit = _Fitter(float(j_max), cfg)
    e_old, passes = np.inf, 0
    while True:
        fit.learn_pass()
        passes += 1
        abs_err = np.abs(fit.output() - fit.target)
        e_new = float(abs_err.mean())  # eq. 17
        delta = e_new - e_old  # eq. 18
        e_old = e_new
        if e_new <= cfg.e_stop or passes >= cfg.max_passes:
            break
        if delta < 0 and abs(delta) >= cfg.de_threshold:
            continue  # refine the consequents by re-reading the table
        if max(fit.dr_c.size, fit.j_c.size) >= cfg.max_sets or not fit.split(abs_err):
            break

    return ElementModel(
        j_max=float(j_max),
        dr_centers=fit.dr_c.copy(),
        j_centers=fit.j_c.copy(),
        weights=fit.w.copy(),
        inference_error=e_new,
        passes=passes,
        generation_time=time.perf_counter() - t0,
        converged=e_new <= cfg.e_stop,
    )

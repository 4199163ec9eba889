"""The seed-004 indirect adaptive fuzzy computed-torque controller (AFC) as a policy; the method
(the five fuzzy systems, the update laws, the projection, the defaults) is laid out in
:mod:`agents.adaptive_ctc`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from agents.adaptive_ctc.batch import AdaptiveFuzzyCTCBatch
from agents.adaptive_ctc.sets import centres_5
from agents.fuzzy import GridRuleBase, SugenoSystem, partition_segment, uniform_triangular
from fuzzy_envs import validation as check
from fuzzy_envs.controller import Controller
from fuzzy_envs.policy import check_obs_layout

Array = NDArray[np.float64]

__all__ = ["G_NAMES", "QD_CENTRES_DEG_S", "Q_CENTRES_DEG", "AdaptiveFuzzyCTC"]

#: Seed 004, section 4.2: centres of NB..PB on q [deg] and on q̇ [deg/s].
Q_CENTRES_DEG = (-60.0, -30.0, 0.0, 30.0, 60.0)
QD_CENTRES_DEG_S = (-180.0, -60.0, 0.0, 60.0, 180.0)
_FIELDS = ("q", "qd", "q_ref", "qd_ref", "qdd_ref")
G_NAMES = ("g11", "g12", "g22")


class AdaptiveFuzzyCTC(Controller):
    """Seed-004 indirect adaptive fuzzy computed-torque controller for a 2-DOF arm (Policy).

    Stateful (its θ): ``predict`` (:class:`fuzzy_envs.controller.Controller`'s) takes one observation
    ``(obs_dim,)`` or ``(1, obs_dim)``, resets on a true ``episode_start`` and clips the torque to the
    bounds; call it once per env step, since every call adapts θ by one control period.

    Args:
        obs_layout: name → slice; needs ``q``, ``qd``, ``q_ref``, ``qd_ref``, ``qdd_ref`` (2 each).
        action_low, action_high: torque bounds [N·m]; the output is clipped to them.
        control_dt: control period [s], the Euler step of the update laws.
        kp [s⁻²], kv [s⁻¹]: PD gains of (3.4), > 0 per joint.
        epsilon: ε of P (3.21) [s⁻¹], 0 < ε < min kv.
        gamma_f: γ_f,i of (3.23) per joint [s⁻²], ≥ 0 (0 freezes F̂).
        gamma_g: γ_g for (g11, g12, g22), ≥ 0 (0 freezes Ĝ⁻¹); default (0.2, 0.02, 0.02) kg·m²·s²
            for ``estimate="G_inv"``; for ``"G"`` the same initial relative rate, γ/ĝ⁻¹₀³ (entry-wise).
        f0: initial F̂ singletons per joint [rad/s²] (default 0).
        ginv0: initial diagonal of Ĝ⁻¹ [kg·m²]; default u_max / a_design.
        a_design: design acceleration [rad/s²] for the default ``ginv0`` (> 0).
        f_bound: |θ_f| bound [rad/s²].
        ginv_eig_min, ginv_eig_max: eigenvalue bounds of every Ĝ⁻¹ rule matrix [kg·m²].
        freeze_on_saturation: skip the update in periods whose torque was clipped.
        warm_start: ``reset()`` keeps the adapted θ (True) or restores the initial θ (False).
        q_centres [rad], qd_centres [rad/s]: the five set centres (default: the seed's partitions).
        estimate: ``"G_inv"`` (default; the systems approximate G⁻¹ = M, section 4.2) or ``"G"``
            (the seed's theory literally: they approximate G = M⁻¹, τ = (Ĝ)⁻¹w and
            θ̇_g,ij = −γ_ij s_i τ_j ξ, eq. 3.24). The eigenvalue bounds apply to the fuzzy matrix.
    """

    stateful = True

    def __init__(
        self,
        obs_layout: Mapping[str, slice],
        action_low: ArrayLike,
        action_high: ArrayLike,
        control_dt: float,
        kp: float | Sequence[float] = 1500.0,
        kv: float | Sequence[float] = 77.5,
        epsilon: float = 10.0,
        gamma_f: float | Sequence[float] = (5000.0, 5000.0),
        gamma_g: float | Sequence[float] | None = None,
        f0: float | Sequence[float] = 0.0,
        ginv0: Sequence[float] | None = None,
        a_design: float = 100.0,
        f_bound: float = 500.0,
        ginv_eig_min: float = 1e-3,
        ginv_eig_max: float = 100.0,
        freeze_on_saturation: bool = True,
        warm_start: bool = False,
        q_centres: Sequence[float] | None = None,
        qd_centres: Sequence[float] | None = None,
        estimate: str = "G_inv",
    ) -> None:
        check_obs_layout(obs_layout, _FIELDS)
        for k in _FIELDS:
            s = obs_layout[k]
            if not isinstance(s, slice) or s.stop is None or s.start is None or s.stop - s.start != 2:
                raise ValueError(f"obs_layout[{k!r}]={s!r} must be a slice of 2 entries (a 2-DOF arm)")
        self.obs_layout = dict(obs_layout)
        self._idx = [obs_layout[k].start for k in _FIELDS]
        low = check.per_joint("action_low", action_low, 2)
        high = check.per_joint("action_high", action_high, 2)
        if not np.all(low < high):
            raise ValueError(f"action_low={low.tolist()} must be < action_high={high.tolist()}")
        super().__init__(max(obs_layout[k].stop for k in _FIELDS), 2, low, high)
        if not (isinstance(control_dt, int | float) and math.isfinite(control_dt) and control_dt > 0):
            raise ValueError(f"control_dt={control_dt!r} must be a finite period > 0 [s]")
        self.control_dt = float(control_dt)
        self.kp = check.per_joint("kp", kp, 2, 0.0, lo_open=True)
        self.kv = check.per_joint("kv", kv, 2, 0.0, lo_open=True)
        if not (isinstance(epsilon, int | float) and 0 < epsilon < float(self.kv.min())):
            raise ValueError(f"epsilon={epsilon!r} must satisfy 0 < epsilon < min(kv)={self.kv.min()} [1/s]")
        self.epsilon = float(epsilon)
        self.gamma_f = check.per_joint("gamma_f", gamma_f, 2, 0.0)
        for name, v in (("a_design", a_design), ("f_bound", f_bound), ("ginv_eig_min", ginv_eig_min)):
            if not (isinstance(v, int | float) and math.isfinite(v) and v > 0):
                raise ValueError(f"{name}={v!r} must be a finite number > 0")
        if not (isinstance(ginv_eig_max, int | float) and ginv_eig_min < ginv_eig_max < math.inf):
            raise ValueError(f"ginv_eig_max={ginv_eig_max!r} must be finite, > ginv_eig_min={ginv_eig_min}")
        self.f_bound, self.eig_min, self.eig_max = float(f_bound), float(ginv_eig_min), float(ginv_eig_max)
        self.f0 = check.per_joint("f0", f0, 2)
        if np.any(np.abs(self.f0) > self.f_bound):
            raise ValueError(f"f0={self.f0.tolist()} must lie within ±f_bound={self.f_bound}")
        u_max = np.minimum(np.abs(low), np.abs(high))
        self.ginv0 = check.per_joint("ginv0", u_max / a_design if ginv0 is None else ginv0, 2, 0.0, lo_open=True)
        if estimate not in ("G_inv", "G"):
            raise ValueError(f"estimate={estimate!r} not supported; allowed: 'G_inv', 'G'")
        self.estimate = estimate
        self._inverse = estimate == "G"
        self._g0 = 1.0 / self.ginv0 if self._inverse else self.ginv0  # diagonal of the fuzzy matrix
        if np.any(self._g0 < self.eig_min) or np.any(self._g0 > self.eig_max):
            raise ValueError(
                f"ginv0={self.ginv0.tolist()} gives an initial fuzzy matrix diag {self._g0.tolist()} outside "
                f"[ginv_eig_min, ginv_eig_max] = [{self.eig_min}, {self.eig_max}]"
            )
        gamma_g_value: Any = gamma_g
        if gamma_g is None:
            gamma_g_value = np.array([0.2, 0.02, 0.02])
            if self._inverse:
                m11, m22 = self.ginv0
                gamma_g_value = gamma_g_value / np.array([m11**3, (m11 * m22) ** 1.5, m22**3])
        self.gamma_g = check.per_joint("gamma_g", gamma_g_value, 3, 0.0)
        self.freeze_on_saturation = bool(freeze_on_saturation)
        self.warm_start = bool(warm_start)
        self.q_centres = centres_5("q_centres", np.radians(Q_CENTRES_DEG) if q_centres is None else q_centres)
        self.qd_centres = centres_5(
            "qd_centres", np.radians(QD_CENTRES_DEG_S) if qd_centres is None else qd_centres
        )
        # the NB..PB partitions (agents.fuzzy); predict reads their active pair by partition_segment
        self.q_sets, self.qd_sets = uniform_triangular("q", self.q_centres), uniform_triangular("qd", self.qd_centres)
        self._cq, self._cqd = self.q_centres.tolist(), self.qd_centres.tolist()
        self.Q = np.diag(np.concatenate([2 * self.epsilon * self.kp, 2 * (self.kv - self.epsilon)]))
        self.theta_f = np.zeros((2, 5, 5))  # [joint, set of q1, set of q2]   [rad/s²]
        self.theta_g = np.zeros((3, 5, 5))  # [g11/g12/g22, set of q2, set of q̇2] [kg·m²] ("G": inverse)
        self.n_updates = 0
        self._flat_f, self._flat_g = self.theta_f.reshape(-1), self.theta_g.reshape(-1)  # views
        corners = ((0, 0), (0, 1), (1, 0), (1, 1))  # rule order of the weights in predict

        def rules(n_systems: int, k: int, m: int) -> NDArray[np.intp]:
            return np.array([s * 25 + (k + i) * 5 + (m + j) for s in range(n_systems) for i, j in corners])

        self._rules_f = [[rules(2, k, m) for m in range(4)] for k in range(4)]
        self._rules_g = [[rules(3, k, m) for m in range(4)] for k in range(4)]
        self._gains = (*self.kp.tolist(), *self.kv.tolist())
        self._bounds = (*low.tolist(), *high.tolist())
        dt = self.control_dt
        sg = -dt if self._inverse else dt  # sign of the G law: − for G (3.24), + for G⁻¹
        self._steps = (
            dt * self.gamma_f[0], dt * self.gamma_f[1],
            sg * self.gamma_g[0], 0.5 * sg * self.gamma_g[1], sg * self.gamma_g[2],
        )
        self._init_theta()

    @classmethod
    def from_env(cls, env: Any, **overrides: Any) -> AdaptiveFuzzyCTC:
        """Build from ``env.unwrapped``: ``obs_layout``, the action bounds and ``control_dt`` only."""
        base = env.unwrapped
        kw: dict[str, Any] = {
            "obs_layout": base.obs_layout,
            "action_low": np.asarray(base.action_space.low, float),
            "action_high": np.asarray(base.action_space.high, float),
            "control_dt": float(base.control_dt),
        }
        kw.update(overrides)
        return cls(**kw)

    # --- parameters -----------------------------------------------------------------------------
    def _init_theta(self) -> None:
        self.theta_f[:] = self.f0[:, None, None]
        self.theta_g[:] = 0.0
        self.theta_g[0] = self._g0[0]
        self.theta_g[2] = self._g0[1]
        self.n_updates = 0
        self._last = (self.f0[0], self.f0[1], self.ginv0[0], 0.0, self.ginv0[1])

    @property
    def last_f_hat(self) -> Array:
        """F̂ [rad/s²] used by the last ``predict`` (before that call's update)."""
        return np.array(self._last[:2])

    @property
    def last_ginv_hat(self) -> Array:
        """Ĝ⁻¹ [kg·m²] used by the last ``predict`` (before that call's update)."""
        _, _, g11, g12, g22 = self._last
        return np.array(((g11, g12), (g12, g22)))

    def reset(self) -> None:
        """New episode: restore the initial θ unless ``warm_start`` (then keep what was learnt)."""
        if not self.warm_start:
            self._init_theta()

    def fuzzy_systems(self) -> dict[str, SugenoSystem]:
        """The five systems as :class:`agents.fuzzy.SugenoSystem` objects with the current θ
        (copies): ``f1``, ``f2`` on (q1, q2) [rad/s²]; ``g11``, ``g12``, ``g22`` on (q2, q̇2): entries
        of Ĝ⁻¹ ≈ M [kg·m²], or with ``estimate="G"`` of Ĝ ≈ M⁻¹ [1/(kg·m²)]."""
        q1, q2 = uniform_triangular("q1", self.q_centres), uniform_triangular("q2", self.q_centres)
        rb_f = GridRuleBase([q1, q2])
        rb_g = GridRuleBase([q2, uniform_triangular("qd2", self.qd_centres)])
        out = {f"f{i + 1}": SugenoSystem(rb_f, self.theta_f[i]) for i in range(2)}
        out.update({name: SugenoSystem(rb_g, self.theta_g[k]) for k, name in enumerate(G_NAMES)})
        return out

    def estimates(self, q: ArrayLike, qd: ArrayLike) -> tuple[Array, Array]:
        """F̂ [rad/s²] ``(..., 2)`` and Ĝ⁻¹ [kg·m²] ``(..., 2, 2)`` at ``q`` [rad], ``qd`` [rad/s]
        ``(..., 2)`` with the current θ (vectorised; for plots against the true F and G⁻¹ = M)."""
        q, qd = np.asarray(q, dtype=np.float64), np.asarray(qd, dtype=np.float64)
        if q.shape[-1:] != (2,) or qd.shape != q.shape:
            raise ValueError(f"q and qd must have the same shape (..., 2), got {q.shape} and {qd.shape}")
        mu1, mu2 = self.q_sets.memberships(q[..., 0]), self.q_sets.memberships(q[..., 1])
        nu2 = self.qd_sets.memberships(qd[..., 1])
        f_hat = np.einsum("...i,kij,...j->...k", mu1, self.theta_f, mu2)
        g = np.einsum("...i,kij,...j->...k", mu2, self.theta_g, nu2)
        mat = np.stack([g[..., 0], g[..., 1], g[..., 1], g[..., 2]], axis=-1).reshape((*g.shape[:-1], 2, 2))
        return f_hat, np.linalg.inv(mat) if self._inverse else mat

    def batch(self, num_envs: int) -> AdaptiveFuzzyCTCBatch:
        """``num_envs`` copies of this controller as one :class:`agents.adaptive_ctc.batch.AdaptiveFuzzyCTCBatch`
        (one plant per row of a ``(N, obs_dim)`` batch, row i's torques bit for bit this controller's on row i)."""
        return AdaptiveFuzzyCTCBatch(self, num_envs)

    # --- control --------------------------------------------------------------------------------
    def _act(self, obs: NDArray[Any], v: list[float]) -> list[float]:
        """Unclipped torque [N·m] for one observation's entries ``v``; adapts θ by one control
        period (``ValueError`` if the law overflows: θ unchanged then)."""
        iq, iqd, iqr, iqdr, iqddr = self._idx
        q1, q2, qd2 = v[iq], v[iq + 1], v[iqd + 1]
        e1, e2 = v[iqr] - q1, v[iqr + 1] - q2
        de1, de2 = v[iqdr] - v[iqd], v[iqdr + 1] - qd2
        # active rules: F̂ on (q1, q2), Ĝ⁻¹ on (q2, q̇2); weights of the four firing rules
        k1, a1 = partition_segment(self._cq, q1)  # active sets k, k+1 with grades 1 − a, a
        k2, a2 = partition_segment(self._cq, q2)
        kd, ad = partition_segment(self._cqd, qd2)
        wf = ((1 - a1) * (1 - a2), (1 - a1) * a2, a1 * (1 - a2), a1 * a2)
        wg = ((1 - a2) * (1 - ad), (1 - a2) * ad, a2 * (1 - ad), a2 * ad)
        idx_f, idx_g = self._rules_f[k1][k2], self._rules_g[k2][kd]
        tf, tg = self._flat_f[idx_f].tolist(), self._flat_g[idx_g].tolist()  # (joint|entry) × rule
        f1 = wf[0] * tf[0] + wf[1] * tf[1] + wf[2] * tf[2] + wf[3] * tf[3]
        f2 = wf[0] * tf[4] + wf[1] * tf[5] + wf[2] * tf[6] + wf[3] * tf[7]
        g11 = wg[0] * tg[0] + wg[1] * tg[1] + wg[2] * tg[2] + wg[3] * tg[3]
        g12 = wg[0] * tg[4] + wg[1] * tg[5] + wg[2] * tg[6] + wg[3] * tg[7]
        g22 = wg[0] * tg[8] + wg[1] * tg[9] + wg[2] * tg[10] + wg[3] * tg[11]
        kp1, kp2, kv1, kv2 = self._gains
        w1 = v[iqddr] + kv1 * de1 + kp1 * e1 - f1
        w2 = v[iqddr + 1] + kv2 * de2 + kp2 * e2 - f2
        if self._inverse:  # the systems hold Ĝ ≈ M⁻¹: invert the 2×2 (positive definite by projection)
            det = g11 * g22 - g12 * g12
            m11, m12, m22 = g22 / det, -g12 / det, g11 / det
        else:
            m11, m12, m22 = g11, g12, g22
        tau1, tau2 = m11 * w1 + m12 * w2, m12 * w1 + m22 * w2
        s1, s2 = self.epsilon * e1 + de1, self.epsilon * e2 + de2
        if not math.isfinite(tau1 + tau2 + s1 + s2) and not all(map(math.isfinite, (tau1, tau2, s1, s2))):
            raise ValueError(  # before any adaptation: θ stays as it was
                f"AdaptiveFuzzyCTC.predict: torque ({tau1}, {tau2}) or sliding variable ({s1}, {s2}) is not "
                "finite although the observation is; the errors overflowed (observation far outside the "
                "robot's range?)"
            )
        lo1, lo2, hi1, hi2 = self._bounds
        self._last = (f1, f2, m11, m12, m22)
        saturated = not (lo1 <= tau1 <= hi1 and lo2 <= tau2 <= hi2)  # the base will clip τ
        if not (self.freeze_on_saturation and saturated):
            r1, r2 = (tau1, tau2) if self._inverse else (w1, w2)  # regressor of the G law
            self._update(idx_f, idx_g, wf, wg, tf, tg, s1, s2, r1, r2)
        return [tau1, tau2]  # the base clips it to the bounds

    def _update(
        self, idx_f: NDArray[np.intp], idx_g: NDArray[np.intp], wf: tuple[float, ...], wg: tuple[float, ...],
        tf: list[float], tg: list[float], s1: float, s2: float, w1: float, w2: float,
    ) -> None:
        """One Euler step of (3.23) and the G law on the four active rules, then the projection.

        ``s`` = ε q̃ + q̃̇ [rad/s]; ``w`` the regressor of the G law: the commanded acceleration
        [rad/s²] (``estimate="G_inv"``) or the torque [N·m] (``"G"``, eq. 3.24)."""
        cf1, cf2, cg11, cg12, cg22 = self._steps
        df1, df2 = cf1 * s1, cf2 * s2
        d11, d12, d22 = cg11 * s1 * w1, cg12 * (s1 * w2 + s2 * w1), cg22 * s2 * w2
        fb, lo, hi = self.f_bound, self.eig_min, self.eig_max
        for r in range(4):
            x = wf[r]
            a = tf[r] - df1 * x
            b = tf[r + 4] - df2 * x
            tf[r] = -fb if a < -fb else fb if a > fb else a
            tf[r + 4] = -fb if b < -fb else fb if b > fb else b
            x = wg[r]
            a, b, d = tg[r] + d11 * x, tg[r + 4] + d12 * x, tg[r + 8] + d22 * x
            half_tr, rad = 0.5 * (a + d), math.hypot(0.5 * (a - d), b)
            lam_lo, lam_hi = half_tr - rad, half_tr + rad
            if lam_lo < lo or lam_hi > hi:  # eigenvalue clipping (Frobenius projection)
                c_lo = lo if lam_lo < lo else hi if lam_lo > hi else lam_lo
                c_hi = lo if lam_hi < lo else hi if lam_hi > hi else lam_hi
                phi = 0.5 * math.atan2(2.0 * b, a - d)  # direction of the larger eigenvalue
                c, s = math.cos(phi), math.sin(phi)
                a, b, d = c_hi * c * c + c_lo * s * s, (c_hi - c_lo) * c * s, c_hi * s * s + c_lo * c * c
            tg[r], tg[r + 4], tg[r + 8] = a, b, d
        self._flat_f[idx_f] = tf
        self._flat_g[idx_g] = tg
        self.n_updates += 1

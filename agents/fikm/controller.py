"""Fuzzy Inverse Kinematic Mapping (FIKM) resolved-rate controller (seed 000).

Given the joint angles q [rad] and the Cartesian position error dx = x_ref − x [m] of one control
cycle, FIKM returns joint-angle increments dq [rad] without inverting the Jacobian:

* row and column scaling (eqs. 23–25): r_i = Σ_j |J_ij|, c_j = Σ_i |J_ij| and
  dθ_j = (1/c_j) Σ_i (|J_ij| / r_i)·|J_ij| dθ_ij, with dθ_ij = FM_ij(dr_i, J_ij) ≈ dr_i / J_ij the
  generated fuzzy model (the **direct** scheme);
* the **indirect** scheme (eqs. 28–30, default): |J_ij|² dθ_ij = J_ij dr_i exactly, hence
  dθ_j = (1/c_j) Σ_i J_ij dr_i / r_i (terms with r_i = 0 dropped, dθ_j = 0 where c_j = 0) — a row- and
  column-normalised Jacobian transpose that never degenerates, even at singularities;
* the stateful wrapper adds the adaptive fuzzy gain, oscillation detection and the two low-pass
  filters of §II-F (:mod:`agents.fikm.gain`).

The raw error is first clipped per component to the universe of discourse [−dr_max, dr_max]
(eq. 10, 0.1 m per cycle).  In the direct scheme an amplified input beyond dr_max is handled as the
seed's §III describes (scale the consequents, valid because dθ_ij is linear in dr_i).

**Policy contract** (``predict``/``reset``/``from_env``; SPEC §5): the env is a kinematic reach or path
env at 50 Hz whose action is the joint-angle increment dq [rad] and whose ``env.unwrapped`` provides

* ``obs_layout``: a mapping name → ``slice`` into the flat observation with at least ``'q'``
  (joint angles [rad], n), ``'ee_pos'`` (end-effector position [m], task_dim) and ``'ee_ref'``
  (target/reference position [m], task_dim);
* ``dh_table``: the :class:`~fuzzy_envs.robots.dh.DHTable` of the arm.

``predict(obs)`` (:class:`fuzzy_envs.controller.Controller`'s) computes dx = obs[ee_ref] − obs[ee_pos],
runs the stateful controller at q = obs[q] and returns ``(dq, None)`` (float64), clipped to the action
space when ``from_env`` saw one; being stateful it takes ``(obs_dim,)`` or ``(1, obs_dim)``.
``episode_start`` true resets the gain state, as does ``reset()``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from operator import mul
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from agents.fikm.gain import AdaptiveGain, GainConfig
from agents.fikm.generation import GenerationConfig
from agents.fikm.rulebase import FIKMRuleBase, generate_rule_base
from fuzzy_envs.controller import Controller
from fuzzy_envs.policy import KINEMATIC_FIELDS, check_obs_layout, kinematic_contract, observation_size
from fuzzy_envs.robots.dh import DHTable

Array = NDArray[np.float64]

__all__ = ["FuzzyInverseKinematics", "indirect_map"]

_DEFAULT_GAIN = GainConfig()


def indirect_map(jac: list[list[float]], dr: list[float]) -> list[float]:
    """Eqs. 28–30 on Python floats: dθ_j = (1/c_j) Σ_i J_ij dr_i / r_i (rows with r_i = 0 dropped,
    dθ_j = 0 where c_j = 0); ``jac`` the m × n Jacobian as lists [m/rad], ``dr`` the model input [m].

    The whole mapping step: m + n sums of absolute values, m divisions, n dot products of length m
    and n divisions — no rule look-up (the indirect scheme needs none) and no array.  m = 2 and
    m = 3 (every seed-000 arm) are unrolled; the sums keep the order (and the leading 0.0) of
    ``sum()``, so every case gives the same floats as the general loop.
    """
    m = len(jac)
    if m == 2:
        j0, j1 = jac
        d0, d1 = dr
        r0, r1 = sum(map(abs, j0)), sum(map(abs, j1))  # r_i, eq. 23
        s0 = d0 / r0 if r0 > 0.0 else 0.0
        s1 = d1 / r1 if r1 > 0.0 else 0.0
        return [
            (0.0 + s0 * a + s1 * b) / c if (c := 0.0 + abs(a) + abs(b)) > 0.0 else 0.0  # c_j, eq. 24
            for a, b in zip(j0, j1, strict=True)
        ]
    if m == 3:
        j0, j1, j2 = jac
        d0, d1, d2 = dr
        r0, r1, r2 = sum(map(abs, j0)), sum(map(abs, j1)), sum(map(abs, j2))
        s0 = d0 / r0 if r0 > 0.0 else 0.0
        s1 = d1 / r1 if r1 > 0.0 else 0.0
        s2 = d2 / r2 if r2 > 0.0 else 0.0
        return [
            (0.0 + s0 * a + s1 * b + s2 * e) / c if (c := 0.0 + abs(a) + abs(b) + abs(e)) > 0.0 else 0.0
            for a, b, e in zip(j0, j1, j2, strict=True)
        ]
    scaled = [d / r if (r := sum(map(abs, row))) > 0.0 else 0.0 for d, row in zip(dr, jac, strict=True)]
    return [sum(map(mul, scaled, col)) / c if (c := sum(map(abs, col))) > 0.0 else 0.0 for col in zip(*jac)]


class FuzzyInverseKinematics(Controller):
    """FIKM resolved-rate inverse kinematics of a DH arm (seed 000), usable as a :class:`Policy`.

    Args:
        dh: the arm; every twist must be 0 or ±90° (the seed's eq. 8 and §V-B assume it).
        method: ``"indirect"`` (eqs. 28–30, default, as in the seed's results) or ``"direct"``.
        adaptive_gain: apply §II-F (gain, oscillation detection, filters) in the stateful calls.
        dr_max: universe of discourse of dr_i [m] (eq. 10).
        gain_config: Table I / Fig. 5–6 parameters.
        generation: rule-generation parameters (used for the direct scheme, tables and plots).
        rule_base: a pre-generated or loaded rule base (checked against ``dh``); generated lazily
            from ``dh`` otherwise.
        obs_layout: name → slice of the observation (see the module docstring) for ``predict``.
        action_low, action_high: bounds [rad] to clip ``predict``'s dq to (``None``: no clipping).
    """

    stateful = True  # the adaptive gain, oscillation detection and filters of §II-F
    action_dtype = np.float64  # as the pseudo-inverse / DLS baselines (the env casts to float32)
    overflow_hint = "a Jacobian row or column sum underflowed?"

    def __init__(
        self,
        dh: DHTable,
        *,
        method: Literal["indirect", "direct"] = "indirect",
        adaptive_gain: bool = True,
        dr_max: float = 0.1,
        gain_config: GainConfig = _DEFAULT_GAIN,
        generation: GenerationConfig | None = None,
        rule_base: FIKMRuleBase | None = None,
        obs_layout: Mapping[str, slice] | None = None,
        action_low: ArrayLike | None = None,
        action_high: ArrayLike | None = None,
    ) -> None:
        if not dh.twists_are_right_angles():
            raise ValueError(
                f"DH twists alpha = {[round(math.degrees(a), 3) for a in dh.alpha]} deg; FIKM's "
                "generation (seed eq. 8) needs every twist in {0, +90, -90} deg"
            )
        if method not in ("indirect", "direct"):
            raise ValueError(f"method = {method!r}; allowed: 'indirect', 'direct'")
        if not (math.isfinite(dr_max) and dr_max > 0):
            raise ValueError(f"dr_max = {dr_max!r}; must be a finite length > 0 [m]")
        if rule_base is not None and not rule_base.matches(dh):
            raise ValueError(f"rule_base was generated for other DH parameters than {dh.name!r}")
        self.dh, self.method, self.adaptive_gain, self.dr_max = dh, method, adaptive_gain, float(dr_max)
        self.generation = generation or GenerationConfig(dr_max=dr_max)
        self._rule_base = rule_base
        self.m, self.n = dh.task_dim, dh.n_joints
        self.gain = AdaptiveGain(self.m, self.n, gain_config)
        self.obs_layout = None if obs_layout is None else check_obs_layout(obs_layout, KINEMATIC_FIELDS)
        obs_dim = None if self.obs_layout is None else observation_size(self.obs_layout, KINEMATIC_FIELDS)
        super().__init__(obs_dim, self.n, action_low, action_high)
        # Without the adaptive gain FIKM is the pure mapping of eqs. 28–30: no state, so batches
        # (N, obs_dim) are allowed (the base reads ``stateful`` per instance through these two).
        self.stateful = self._stateful = bool(adaptive_gain)  # type: ignore[misc]
        if self.obs_layout is not None:  # the fields' sizes, checked once for the scalar hot path
            size = obs_dim or 0
            lay = self.obs_layout
            sizes = {k: len(range(*lay[k].indices(size))) for k in ("q", "ee_pos", "ee_ref")}
            if sizes != {"q": self.n, "ee_pos": self.m, "ee_ref": self.m}:
                need = f"q: {self.n}, ee_pos/ee_ref: {self.m}"
                raise ValueError(f"obs_layout field sizes {sizes}; {dh.name!r} needs {need}")
            self._q_sl, self._pos_sl, self._ref_sl = lay["q"], lay["ee_pos"], lay["ee_ref"]

    # ------------------------------------------------------------------ model
    @property
    def rule_base(self) -> FIKMRuleBase:
        """The generated rule base (generated from the DH parameters on first use)."""
        if self._rule_base is None:
            self._rule_base = generate_rule_base(self.dh, self.generation)
        return self._rule_base

    # ------------------------------------------------------------------ pure step
    def _check(self, q: ArrayLike, dx: ArrayLike) -> tuple[list[float], list[float]]:
        ql = (q if isinstance(q, np.ndarray) else np.asarray(q, dtype=float)).ravel().tolist()
        dl = (dx if isinstance(dx, np.ndarray) else np.asarray(dx, dtype=float)).ravel().tolist()
        # a sum is non-finite iff some term is NaN/inf (or it overflows, which is as bad): one C-level pass
        if len(ql) != self.n or not math.isfinite(math.fsum(ql)):
            raise ValueError(f"q = {ql}; expected {self.n} finite joint angles [rad]")
        if len(dl) != self.m or not math.isfinite(math.fsum(dl)):
            raise ValueError(f"dx = {dl}; expected {self.m} finite Cartesian errors [m] (NaN target?)")
        return ql, dl

    def step(self, q: ArrayLike, dx: ArrayLike) -> Array:
        """Joint increments dq [rad] for the Cartesian error dx [m] at q [rad]; no state, no gain.

        dx is clipped per component to ±dr_max, then mapped by eqs. 28–30 (indirect) or by the fuzzy
        models and eq. 25 (direct).  The Jacobian is computed here (from the DH table).
        """
        ql, dl = self._check(q, dx)
        return np.array(self._map(ql, self._clip_dr(dl)))

    def _clip_dr(self, dl: list[float]) -> list[float]:
        lim = self.dr_max
        return [lim if v > lim else -lim if v < -lim else v for v in dl]  # eq. 10's universe

    def _map(self, ql: list[float], dl: list[float]) -> list[float]:
        """dq (Python floats) for the clipped model input dl at ql: Jacobian, then eqs. 28–30 or eq. 25."""
        _, jac = self.dh.position_and_jacobian_lists(ql)
        if self.method == "direct":
            return self._direct(np.array(jac), np.array(dl)).tolist()
        return indirect_map(jac, dl)

    def _resolve(self, ql: list[float], dl: list[float]) -> Array:
        return np.array(self._map(ql, dl))

    def _direct(self, jac: Array, dr: Array) -> Array:
        """Eq. 25 with the generated fuzzy models (the seed's direct scheme)."""
        scale = max(1.0, float(np.max(np.abs(dr))) / self.dr_max)  # §III: extend the dr universe
        dtheta = scale * self.rule_base.evaluate(dr / scale, jac)
        absj = np.abs(jac)
        r, c = absj.sum(axis=1), absj.sum(axis=0)
        terms = np.divide(absj**2 * dtheta, r[:, None], out=np.zeros_like(jac), where=r[:, None] > 0)
        return np.divide(terms.sum(axis=0), c, out=np.zeros(self.n), where=c > 0)

    # ------------------------------------------------------------------ stateful controller
    def _cycle(self, ql: list[float], dl: list[float]) -> list[float]:
        """One cycle on Python floats: clip (eq. 10), gain and filters (eqs. 26–27), mapping,
        oscillation bookkeeping (Fig. 6) — the whole of :meth:`control` after its checks."""
        dl = self._clip_dr(dl)
        if self.adaptive_gain:
            dl = self.gain.filter_list(dl)
        dq = self._map(ql, dl)
        if self.adaptive_gain:
            self.gain.observe_list(dq)
        return dq

    def control(self, q: ArrayLike, dx: ArrayLike) -> Array:
        """One cycle of the full FIKM of the seed: gain, filters, mapping, oscillation bookkeeping."""
        ql, dl = self._check(q, dx)
        return np.array(self._cycle(ql, dl))

    def reset(self) -> None:
        """Reset the adaptive-gain and filter state (start of an episode)."""
        self.gain.reset()

    def _act(self, obs: NDArray[Any], values: list[float]) -> list[float]:
        """One cycle of :meth:`control` on the observation's q and dx = ee_ref − ee_pos, read from
        ``values`` (the base has checked that they are finite) without numpy."""
        dx = [r - p for r, p in zip(values[self._ref_sl], values[self._pos_sl])]
        return self._cycle(values[self._q_sl], dx)

    def _act_batch(self, obs: Array) -> Array:
        """Stateless FIKM (``adaptive_gain=False``) on ``N`` observations at once: the batched
        Jacobian and eqs. 28–30 in numpy (equal row by row to single calls up to rounding)."""
        layout = self.obs_layout
        assert layout is not None  # obs_dim None: never called
        dx = np.clip(obs[:, layout["ee_ref"]] - obs[:, layout["ee_pos"]], -self.dr_max, self.dr_max)
        q = obs[:, layout["q"]]
        if self.method == "direct":
            return np.array([self._map(qi, di) for qi, di in zip(q.tolist(), dx.tolist(), strict=True)])
        _, jac = self.dh.position_and_jacobian(q)  # (N, m, n)
        absj = np.abs(jac)
        r = absj.sum(axis=2)  # (N, m), eq. 23
        c = absj.sum(axis=1)  # (N, n), eq. 24
        scaled = np.divide(dx, r, out=np.zeros_like(dx), where=r > 0.0)  # eq. 29, rows with r_i = 0 dropped
        num = np.einsum("bi,bij->bj", scaled, jac)
        return np.divide(num, c, out=np.zeros_like(num), where=c > 0.0)  # eqs. 29–30

    @classmethod
    def from_env(cls, env: Any, **overrides: Any) -> FuzzyInverseKinematics:
        """Build from an env whose ``unwrapped`` has ``obs_layout`` and ``dh_table`` (module docstring)."""
        kwargs = kinematic_contract(env)
        dh = kwargs.pop("dh_table")
        return cls(dh, **{**kwargs, **overrides})

"""The seed-003 self-organizing fuzzy controller and its fixed-rule counterpart as policies; the
method (basic controller, performance table, rule and scaling-factor modification, the choices
the seed leaves open) is laid out in :mod:`agents.sofc`.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from agents.fuzzy import GridRuleBase, SugenoSystem
from agents.sofc.batch import SelfOrganizingFuzzyBatch
from agents.sofc.io import plot_rule_table, read_rule_table, write_rule_table
from agents.sofc.learning import modify_rules, penalty, rescaled_gains
from agents.sofc.tables import CORRECTION_FRACTION, LABELS, TABLE41, initial_rule_table
from fuzzy_envs import validation as check
from fuzzy_envs.controller import Controller
from fuzzy_envs.policy import check_obs_layout

Array = NDArray[np.float64]

__all__ = ["GAIN_PRESETS", "FixedRuleFuzzy", "SelfOrganizingFuzzy"]

_FIELDS = ("q", "qd", "q_ref", "qd_ref")
#: The 49-rule grid on (e, ė) level indices, product t-norm: the control surface of one joint's table.
_SURFACE = GridRuleBase([dataclasses.replace(TABLE41, name="e_index"), dataclasses.replace(TABLE41, name="ed_index")])
#: K_p [N·m/rad], K_d [N·m·s/rad] per robot — the same values as baselines.joint_control.PD_PRESETS
#: (agents may not import baselines; tests check the equality).
GAIN_PRESETS: dict[str, tuple[tuple[float, ...], tuple[float, ...]]] = {
    "scara": ((1500.0, 400.0), (120.0, 30.0)),
    "direct_drive2": ((400.0, 40.0), (40.0, 4.0)),
    "planar2": ((40.0, 30.0), (0.01, 0.005)),
}


class SelfOrganizingFuzzy(Controller):
    """The seed-003 SOFC as a stateful :class:`fuzzy_envs.policy.Policy` (see :mod:`agents.sofc`).

    ``predict`` is :class:`fuzzy_envs.controller.Controller`'s: one observation ``(obs_dim,)`` or
    ``(1, obs_dim)`` → torques, clipped to the actuator range; it learns as it goes, and a true
    ``episode_start`` ends the trial first (:meth:`reset`).

    Args:
        obs_layout: name → slice into the flat observation; needs ``q``, ``qd``, ``q_ref``,
            ``qd_ref`` of equal length n.
        ge: error scaling factors GE [1/rad] (level per rad), scalar or n values > 0.
        gc: error-change scaling factors GC [s/rad] (level per rad/s), > 0.
        gu: output scaling factors GU [N·m (or V) per level], > 0.
        action_low, action_high: actuator range the output is clipped to.
        learning_gain: γ ≥ 0 of the rule modification (0 = no rule modification).
        delay: delay-in-penalty d [samples], 0..1000.
        correction_fraction: PB correction as a fraction of the full-scale output (seed: 0.3).
        adapt_scaling: enable the scaling-factor modification.
        scaling_interval: samples between online scaling updates (``None``: only at trial ends).
        scaling_target: level the observed peak input is mapped to, in (0, 6].
        scaling_step: κ ≥ 1, the largest factor of one scaling update.
        scaling_bounds: (low, high) multiples of the initial GE allowed, 0 < low ≤ 1 ≤ high.
        rate_scaling_bounds: the same for GC.
        keep_learning: keep the learned table and scaling across ``reset()`` (repeated trials).
        convergence_gate: no correction while the error is already shrinking (e·ė < 0) and
            larger than this many levels (|e_n| > gate), as in the zero region of Procyk &
            Mamdani's performance table; ``None``: the seed's five rules on the error alone.
        initial_table: (7, 7) or (n, 7, 7) initial consequent levels in [−6, 6] (default:
            :func:`initial_rule_table`).
    """

    stateful = True

    def __init__(
        self,
        obs_layout: Mapping[str, slice],
        ge: float | Sequence[float],
        gc: float | Sequence[float],
        gu: float | Sequence[float],
        action_low: float | Sequence[float],
        action_high: float | Sequence[float],
        learning_gain: float = 0.1,
        delay: int = 10,
        correction_fraction: float = CORRECTION_FRACTION,
        adapt_scaling: bool = True,
        scaling_interval: int | None = 100,
        scaling_target: float = 5.0,
        scaling_step: float = 1.25,
        scaling_bounds: tuple[float, float] = (1.0, 8.0),
        rate_scaling_bounds: tuple[float, float] = (0.5, 1.0),
        keep_learning: bool = False,
        convergence_gate: float | None = 1.0,
        initial_table: ArrayLike | None = None,
    ) -> None:
        check_obs_layout(obs_layout, _FIELDS)
        sizes = {k: len(range(*obs_layout[k].indices(10**9))) for k in _FIELDS}
        n = sizes["q"]
        if n == 0 or any(s != n for s in sizes.values()):
            raise ValueError(f"obs_layout fields {sizes} must all have the same length > 0")
        self.n_joints = n
        self.obs_layout = dict(obs_layout)
        idx = [np.arange(*obs_layout[k].indices(10**9)) for k in _FIELDS]
        self._ref_idx = np.concatenate([idx[2], idx[3]])  # (q_ref, qd_ref)
        self._meas_idx = np.concatenate([idx[0], idx[1]])  # (q, qd)
        self.ge0 = check.per_joint("ge", ge, n, 0.0, lo_open=True)
        self.gc0 = check.per_joint("gc", gc, n, 0.0, lo_open=True)
        self.gu = check.per_joint("gu", gu, n, 0.0, lo_open=True)
        self.action_low = check.per_joint("action_low", action_low, n)
        self.action_high = check.per_joint("action_high", action_high, n)
        if not np.all(self.action_low < self.action_high):
            low, high = self.action_low.tolist(), self.action_high.tolist()
            raise ValueError(f"action_low={low} must be < action_high={high}")
        super().__init__(int(max(i.max() for i in idx)) + 1, n, self.action_low, self.action_high)
        check.real_number("learning_gain", learning_gain, 0.0, 10.0)
        check.integer("delay", delay, 0, 1000)
        check.real_number("correction_fraction", correction_fraction, 0.0, 1.0)
        check.real_number("scaling_target", scaling_target, 1e-6, 6.0)
        check.real_number("scaling_step", scaling_step, 1.0, 10.0)
        if scaling_interval is not None:
            check.integer("scaling_interval", scaling_interval, 1, 10**7)
        bounds = []
        for name, pair in (("scaling_bounds", scaling_bounds), ("rate_scaling_bounds", rate_scaling_bounds)):
            try:
                lo, hi = (float(b) for b in pair)
            except (TypeError, ValueError):
                raise ValueError(f"{name}={pair!r} must be a pair (low, high)") from None
            if not 0 < lo <= 1 <= hi < math.inf:
                raise ValueError(f"{name}={pair!r} must satisfy 0 < low <= 1 <= high < inf")
            bounds.append((lo, hi))
        if convergence_gate is not None:
            check.real_number("convergence_gate", convergence_gate, 0.0, 6.0)
        for flag, value in (("adapt_scaling", adapt_scaling), ("keep_learning", keep_learning)):
            if not isinstance(value, bool):
                raise TypeError(f"{flag} must be bool, got {value!r}")
        table = initial_rule_table() if initial_table is None else np.asarray(initial_table, dtype=np.float64)
        if table.shape == (7, 7):
            table = np.broadcast_to(table, (n, 7, 7))
        if table.shape != (n, 7, 7) or not np.all(np.isfinite(table)) or np.any(np.abs(table) > 6):
            raise ValueError(f"initial_table must be (7, 7) or ({n}, 7, 7) levels in [-6, 6], got {table.shape}")
        self.initial_table = np.array(table)
        self.learning_gain, self.delay = float(learning_gain), int(delay)
        self.correction_fraction = float(correction_fraction)
        self.adapt_scaling, self.scaling_interval = adapt_scaling, scaling_interval
        self.scaling_target, self.scaling_step = float(scaling_target), float(scaling_step)
        self.scaling_bounds, self.rate_scaling_bounds = bounds
        self.keep_learning = keep_learning
        self.convergence_gate = None if convergence_gate is None else float(convergence_gate)
        self._gate = math.inf if convergence_gate is None else float(convergence_gate)
        self._gamma_corr = self.learning_gain * self.correction_fraction * 6.0
        self._pairs = list(zip(self._ref_idx.tolist(), self._meas_idx.tolist(), strict=True))
        self._gu_list = self.gu.tolist()
        self._hist_len = max(self.delay, 1)
        self._pcol, self._tmp = np.zeros((n, 1, 1)), np.zeros((n, 7, 7))
        self.trials = 0
        self.reset_learning()

    @property
    def learning(self) -> bool:
        """Whether rule or scaling modification is active."""
        return self.learning_gain > 0 or self.adapt_scaling

    # --- construction from an env ---------------------------------------------------------------
    @classmethod
    def from_env(cls, env: Any, **overrides: Any) -> SelfOrganizingFuzzy:
        """Build from an env: GU = action bound / 6 and GE = K_p/GU, GC = K_d/GU with the robot's
        :data:`GAIN_PRESETS` (equal to the PD baseline's). Robots without a preset get
        K_p = J ω², K_d = 2 J ω with ω = 20 rad/s and J the nominal mass-matrix diagonal at q = 0,
        divided by the actuator's input gain. ``overrides``: any constructor argument."""
        base = env.unwrapped
        low = np.asarray(base.action_space.low, dtype=np.float64).reshape(-1)
        high = np.asarray(base.action_space.high, dtype=np.float64).reshape(-1)
        gu = np.minimum(np.abs(low), np.abs(high)) / 6.0
        robot = str(getattr(base, "robot_name", ""))
        if robot in GAIN_PRESETS:
            kp, kd = (np.asarray(g, dtype=np.float64) for g in GAIN_PRESETS[robot])
        else:
            n = low.shape[0]
            inertia = np.diag(base.nominal_model().mass_matrix(np.zeros(n)))
            gain = np.array([j.actuator.input_gain for j in base.base_spec.joints], dtype=np.float64)
            kp, kd = inertia * 400.0 / gain, inertia * 40.0 / gain
        kw: dict[str, Any] = {
            "ge": kp / gu, "gc": kd / gu, "gu": gu, "action_low": low, "action_high": high,
        }
        kw.update(overrides)
        return cls(base.obs_layout, **kw)

    # --- state ----------------------------------------------------------------------------------
    def reset_learning(self) -> None:
        """Forget everything learned: initial rule table and scaling factors, trial count 0."""
        self.rule_table = np.array(self.initial_table)
        self.ge, self.gc = np.array(self.ge0), np.array(self.gc0)
        self.trials = 0
        self._start_trial()

    def _start_trial(self) -> None:
        self._gains_list = [*self.ge.tolist(), *self.gc.tolist()]
        self._w_hist: list[Array | None] = [None] * self._hist_len
        self._peak_list = [0.0] * (2 * self.n_joints)
        self._steps = 0
        self._since_scaling = 0

    def reset(self) -> None:
        """End the current trial. With ``keep_learning`` the learned table is kept (and the
        scaling factors updated from the trial); otherwise the initial table and scaling return."""
        if self._steps > 0:
            if self.keep_learning:
                if self.adapt_scaling and self._since_scaling > 0:
                    self._update_scaling()
                self.trials += 1
            else:
                self.rule_table = np.array(self.initial_table)
                self.ge, self.gc = np.array(self.ge0), np.array(self.gc0)
        self._start_trial()

    def _update_scaling(self) -> None:
        self.ge, self.gc = rescaled_gains(
            self.ge, self.gc, self.ge0, self.gc0, self._peak_list, self.scaling_target, self.scaling_step,
            self.scaling_bounds, self.rate_scaling_bounds,
        )  # fmt: skip
        self._gains_list = [*self.ge.tolist(), *self.gc.tolist()]
        self._peak_list = [0.0] * (2 * self.n_joints)
        self._since_scaling = 0

    def batch(self, num_envs: int) -> SelfOrganizingFuzzyBatch:
        """``num_envs`` copies of this controller as one :class:`agents.sofc.batch.SelfOrganizingFuzzyBatch`
        (one plant per row of a ``(N, obs_dim)`` batch, row i's torques bit for bit this controller's on row i)."""
        return SelfOrganizingFuzzyBatch(self, num_envs)

    # --- the control law ------------------------------------------------------------------------
    def _act(self, obs: NDArray[Any], v: list[float]) -> list[float]:
        """Unclipped torques [N·m] for one observation's entries ``v``; learns as it goes (nothing
        learned if the scaled input overflows). Python handles the 2n scalar inputs; the 49 rules
        per joint are evaluated with numpy."""
        n, gains, peak = self.n_joints, self._gains_list, self._peak_list
        z, index = [], []
        for k, (ir, im) in enumerate(self._pairs):
            x = (v[ir] - v[im]) * gains[k]
            if not math.isfinite(x):  # the observation is finite: the scaled error overflowed
                raise ValueError(
                    f"{type(self).__name__}.predict: scaled input {k} = (reference − measured) × gain "
                    f"{gains[k]} overflows although the observation is finite (far outside the robot's range?)"
                )
            ax = x if x >= 0 else -x
            if ax > peak[k]:
                peak[k] = ax
            x = 6.0 if x > 6.0 else -6.0 if x < -6.0 else x
            z.append(x)
            index.append(x + 6.0)  # TABLE41's axis: the level index
        # (2n, 7) normalised grades of e (rows :n) and ė (rows n:); Table 4.1's grades do not sum to 1
        mu = TABLE41.normalised_memberships_of(index)
        w = mu[:n, :, None] * mu[n:, None, :]  # (n, 7, 7) normalised firing strengths
        table = self.rule_table
        if self.learning_gain > 0:
            slot = self._steps % self._hist_len
            responsible = w if self.delay == 0 else self._w_hist[slot]
            if responsible is not None:
                p = [penalty(z[j], z[n + j], self._gate, self._gamma_corr) for j in range(n)]
                if any(p):
                    modify_rules(table, responsible, p, self._pcol, self._tmp)
            self._w_hist[slot] = w
        if self.adapt_scaling:
            self._since_scaling += 1
            if self.scaling_interval is not None and self._since_scaling >= self.scaling_interval:
                self._update_scaling()
        self._steps += 1
        y = (w.reshape(n, 1, 49) @ table.reshape(n, 49, 1)).ravel().tolist()
        out = []
        for j in range(n):
            out.append(self._gu_list[j] * y[j])
        return out

    def output_levels(self, e_n: ArrayLike, ed_n: ArrayLike, joint: int = 0) -> Array:
        """The controller output y [levels] of ``joint``'s current table at normalised inputs
        (broadcast arrays, clipped to [−6, 6]) — the control surface, without learning: the 49 rules
        as an :class:`agents.fuzzy.SugenoSystem` (product t-norm, weighted average)."""
        e, ed = np.broadcast_arrays(np.asarray(e_n, dtype=np.float64), np.asarray(ed_n, dtype=np.float64))
        x = np.clip(np.stack([e.ravel(), ed.ravel()], axis=-1), -6.0, 6.0) + 6.0
        return np.asarray(SugenoSystem(_SURFACE, self.rule_table[joint])(x)).reshape(e.shape)

    # --- persistence ----------------------------------------------------------------------------
    def save_rule_table(self, path: str | Path) -> Path:
        """Write the learned table and scaling factors (versioned JSON, atomic; see :mod:`agents.sofc.io`)."""
        return write_rule_table(path, self.rule_table, self.ge, self.gc, self.gu, LABELS, self.trials)

    def load_rule_table(self, path: str | Path, as_initial: bool = False) -> None:
        """Load a table saved by :meth:`save_rule_table` (``ValueError`` on a mismatched/corrupt file).

        The table and GE/GC become the current ones (``as_initial``: also the ones ``reset`` returns to).
        GU must match the controller's: the consequents are in levels of GU.
        """
        data = read_rule_table(path, self.n_joints, LABELS)
        if not np.allclose(data["gu"], self.gu, rtol=1e-9):
            raise ValueError(f"{path}: gu={data['gu'].tolist()} differs from the controller's {self.gu.tolist()}")
        self.rule_table, self.ge, self.gc, self.trials = data["rule_table"], data["ge"], data["gc"], data["trials"]
        if as_initial:
            self.initial_table = np.array(self.rule_table)
            self.ge0, self.gc0 = np.array(self.ge), np.array(self.gc)
        self._start_trial()

    def plot_rule_table(self, path: str | Path | None = None, title: str = "") -> Any:
        """Heat map of the current table(s); saved to ``path`` if given (matplotlib, no display)."""
        return plot_rule_table(self.rule_table, LABELS, path, title)


class FixedRuleFuzzy(SelfOrganizingFuzzy):
    """The "conventional" fuzzy PD of seed 003: the SOFC's initial rules, memberships and scaling,
    with no rule and no scaling-factor modification (γ = 0, scaling fixed)."""

    def __init__(self, obs_layout: Mapping[str, slice], **kwargs: Any) -> None:
        bad = sorted(set(kwargs) & {"learning_gain", "adapt_scaling", "keep_learning"})
        if bad:
            raise TypeError(f"FixedRuleFuzzy does not learn; argument(s) {bad} not allowed")
        super().__init__(obs_layout, learning_gain=0.0, adapt_scaling=False, **kwargs)

    @classmethod
    def from_env(cls, env: Any, **overrides: Any) -> FixedRuleFuzzy:
        """As :meth:`SelfOrganizingFuzzy.from_env` (same GE, GC, GU), without learning."""
        return super().from_env(env, **overrides)  # type: ignore[return-value]

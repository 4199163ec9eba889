"""The seed-002 Lyapunov fuzzy PD as a policy, in closed form (eq. (11)) and in rule form (Table 2
through :mod:`agents.fuzzy`); the derivation (sign, Lyapunov function, rule-form identity) is laid
out in :mod:`agents.lyapunov_pd`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from agents.fuzzy import FuzzyVariable, Gaussian, GridRuleBase, SugenoSystem
from fuzzy_envs import validation as check
from fuzzy_envs.controller import Controller

Array = NDArray[np.float64]

__all__ = ["PAPER002_GAINS", "SEED002_GAINS", "TABLE2", "LyapunovFuzzyPD", "lyapunov_fuzzy_pd_law"]

#: Seed 002 (section 6) gains of the 2-link arm: a_ep [1/rad], a_ev [s/rad], a_u [V].
PAPER002_GAINS: dict[str, tuple[float, float]] = {
    "a_ep": (10.0, 9.0),
    "a_ev": (0.05, 0.045),
    "a_u": (5.0, 5.0),
}
#: Deprecated name of :data:`PAPER002_GAINS` ("seed" means an RNG seed in this project).
SEED002_GAINS = PAPER002_GAINS
#: Seed-002 Table 2 in this project's sign convention: (e_p set, e_v set) → output set.
TABLE2: tuple[tuple[str, str, str], ...] = (
    ("P", "P", "P"),
    ("P", "N", "Z"),
    ("N", "P", "Z"),
    ("N", "N", "N"),
)
_REQUIRED_KEYS = ("q", "qd", "q_ref", "qd_ref")
_TANH_SATURATION = 20.0  # tanh(±20) == ±1.0 in float64


def lyapunov_fuzzy_pd_law(
    e_p: ArrayLike, e_v: ArrayLike, a_ep: ArrayLike, a_ev: ArrayLike, a_u: ArrayLike
) -> Array:
    """Seed-002 eq. (11) in this project's sign: a_u [tanh(a_ep e_p) + tanh(a_ev e_v)] [V], unclipped.

    ``e_p`` [rad] and ``e_v`` [rad/s] broadcast against the per-joint gains (last axis = joint).
    """
    e_p, e_v = np.asarray(e_p, dtype=np.float64), np.asarray(e_v, dtype=np.float64)
    return np.asarray(a_u) * (np.tanh(np.asarray(a_ep) * e_p) + np.tanh(np.asarray(a_ev) * e_v))


def _joint_rule_system(a_ep: float, a_ev: float, a_u: float) -> SugenoSystem:
    """Table 2 for one joint with the Gaussian sets derived in the module docstring."""

    def pn(name: str, a: float) -> FuzzyVariable:
        c = 1.0 / a  # centre = width = 1/a  ⇒  c/σ² = a
        lim = _TANH_SATURATION / a
        return FuzzyVariable(name, (-lim, lim), {"N": Gaussian(-c, c), "P": Gaussian(c, c)})

    # Output sets: U_N, U_Z, U_P; only their centres (singletons) enter centre of gravity.
    u = FuzzyVariable(
        "u",
        (-2 * a_u, 2 * a_u),
        {n: Gaussian(m, 1e-3 * a_u) for n, m in (("N", -2 * a_u), ("Z", 0.0), ("P", 2 * a_u))},
    )
    centre = dict(zip(u.names, u.peaks.tolist(), strict=True))
    # Table 2 is a complete 2 × 2 grid, so a GridRuleBase holds it (and gets the fast path).
    rule_base = GridRuleBase([pn("e_p", a_ep), pn("e_v", a_ev)], tnorm="product")
    consequents = np.zeros(rule_base.n_rules)
    for ep, ev, out in TABLE2:
        consequents[rule_base.rule_index({"e_p": ep, "e_v": ev})] = centre[out]
    return SugenoSystem(rule_base, consequents)


class LyapunovFuzzyPD(Controller):
    """The seed-002 fuzzy PD as a :class:`fuzzy_envs.policy.Policy` (stateless); ``predict`` is
    :class:`fuzzy_envs.controller.Controller`'s: one observation ``(obs_dim,)`` → voltages ``(n,)``,
    a batch ``(N, obs_dim)`` → ``(N, n)``, float32, clipped to the actuator range.

    Args:
        obs_layout: name → slice into the flat observation; needs ``q`` [rad], ``qd`` [rad/s],
            ``q_ref`` [rad], ``qd_ref`` [rad/s], all of the same length n (number of joints).
        a_ep: position-error gains [1/rad], scalar or n values, > 0.
        a_ev: velocity-error gains [s/rad], > 0.
        a_u: output half-range [V] (|u| < 2 a_u before clipping), > 0.
        action_low, action_high: actuator range [V] the output is clipped to.
        form: ``"closed"`` (eq. (11), fast) or ``"rules"`` (Table 2 through :mod:`agents.fuzzy`).
    """

    def __init__(
        self,
        obs_layout: Mapping[str, slice],
        a_ep: float | Sequence[float] = PAPER002_GAINS["a_ep"],
        a_ev: float | Sequence[float] = PAPER002_GAINS["a_ev"],
        a_u: float | Sequence[float] = PAPER002_GAINS["a_u"],
        action_low: float | Sequence[float] = -10.0,
        action_high: float | Sequence[float] = 10.0,
        form: Literal["closed", "rules"] = "closed",
    ) -> None:
        if not isinstance(obs_layout, Mapping):
            raise TypeError(f"obs_layout must be a mapping name -> slice, got {type(obs_layout).__name__}")
        missing = [k for k in _REQUIRED_KEYS if k not in obs_layout]
        if missing:
            raise ValueError(
                f"obs_layout lacks {missing}; needs {list(_REQUIRED_KEYS)}, has {list(obs_layout)}"
            )
        starts, n = [], None
        for key in _REQUIRED_KEYS:
            s = obs_layout[key]
            if (
                not isinstance(s, slice)
                or not isinstance(s.start, int)
                or not isinstance(s.stop, int)
                or s.step not in (None, 1)
                or not 0 <= s.start < s.stop
            ):
                raise ValueError(
                    f"obs_layout[{key!r}]={s!r} must be a slice(start, stop) with 0 <= start < stop"
                )
            length = s.stop - s.start
            if n is not None and length != n:
                raise ValueError(f"obs_layout[{key!r}] has {length} entries but 'q' has {n}; all must match")
            n = length
            starts.append(s.start)
        assert n is not None
        if form not in ("closed", "rules"):
            raise ValueError(f"form={form!r} not supported; allowed: 'closed', 'rules'")
        self.n_joints = n
        self.form = form
        self.obs_layout = dict(obs_layout)
        self.a_ep = check.per_joint("a_ep", a_ep, n, 0.0, lo_open=True)
        self.a_ev = check.per_joint("a_ev", a_ev, n, 0.0, lo_open=True)
        self.a_u = check.per_joint("a_u", a_u, n, 0.0, lo_open=True)
        self.action_low = check.per_joint("action_low", action_low, n)
        self.action_high = check.per_joint("action_high", action_high, n)
        if not np.all(self.action_low < self.action_high):
            raise ValueError(
                f"action_low={self.action_low.tolist()} must be < action_high={self.action_high.tolist()}"
            )
        super().__init__(max(obs_layout[k].stop for k in _REQUIRED_KEYS), n, self.action_low, self.action_high)
        self._idx = {k: np.arange(obs_layout[k].start, obs_layout[k].stop) for k in _REQUIRED_KEYS}
        # Per-joint Python tuples for the single-observation law (no numpy calls there).
        self._rows = [
            (
                starts[0] + i,
                starts[1] + i,
                starts[2] + i,
                starts[3] + i,
                float(self.a_ep[i]),
                float(self.a_ev[i]),
                float(self.a_u[i]),
            )
            for i in range(n)
        ]
        self.rule_systems = (
            [_joint_rule_system(*p) for p in zip(self.a_ep, self.a_ev, self.a_u, strict=True)]
            if form == "rules"
            else []
        )

    @classmethod
    def from_env(cls, env: Any, **overrides: Any) -> LyapunovFuzzyPD:
        """Build from an env's ``unwrapped.obs_layout``, ``action_space`` and ``robot_name``.

        ``planar2`` gets the seed-002 preset. Other robots keep the seed's a_ep and a_ev (joint
        i ≥ 2 takes joint 2's distal gains) and scale a_u to half the smaller action bound, so the
        law still spans the actuator range without exceeding it. ``overrides`` are any
        constructor argument and win over both.
        """
        u = env.unwrapped
        layout, space, robot = u.obs_layout, u.action_space, getattr(u, "robot_name", "")
        low = np.asarray(space.low, dtype=np.float64).reshape(-1)
        high = np.asarray(space.high, dtype=np.float64).reshape(-1)
        n = layout["q"].stop - layout["q"].start
        pick = [min(i, 1) for i in range(n)]
        kw: dict[str, Any] = {
            "a_ep": [PAPER002_GAINS["a_ep"][j] for j in pick],
            "a_ev": [PAPER002_GAINS["a_ev"][j] for j in pick],
            "a_u": list(PAPER002_GAINS["a_u"])
            if robot == "planar2" and n == 2
            else (0.5 * np.minimum(np.abs(low), np.abs(high))).tolist(),
            "action_low": low.tolist(),
            "action_high": high.tolist(),
        }
        kw.update(overrides)
        return cls(layout, **kw)

    def reset(self) -> None:
        """Nothing to reset: the controller is static (seed 002, "only three parameters per DOF")."""

    def _act(self, obs: NDArray[Any], v: list[float]) -> list[float]:
        """Unclipped voltages [V] of one observation, from its entries ``v`` (Python floats)."""
        if self.form == "closed":
            tanh = math.tanh
            out = []  # a loop, not a comprehension: ~0.15 µs less for two joints (no extra frame)
            for iq, iqd, iqr, iqdr, a_ep, a_ev, a_u in self._rows:
                # finite v: an overflowing error gives tanh(±inf) = ±1, so u is always finite here
                out.append(a_u * (tanh(a_ep * (v[iqr] - v[iq])) + tanh(a_ev * (v[iqdr] - v[iqd]))))
            return out
        out = []
        for (iq, iqd, iqr, iqdr, *_), fis in zip(self._rows, self.rule_systems, strict=True):
            e_p, e_v = v[iqr] - v[iq], v[iqdr] - v[iqd]
            if not (math.isfinite(e_p) and math.isfinite(e_v)):
                raise ValueError(
                    f"LyapunovFuzzyPD.predict: the errors (e_p, e_v) = ({e_p}, {e_v}) overflow although "
                    "the observation is finite (observation far outside the robot's range?)"
                )
            out.append(float(fis(np.array((e_p, e_v)))))
        return out

    def _act_batch(self, obs: Array) -> Array:
        """Unclipped voltages [V] ``(N, n)`` of a batch ``(N, obs_dim)``, vectorised."""
        e_p = obs[..., self._idx["q_ref"]] - obs[..., self._idx["q"]]
        e_v = obs[..., self._idx["qd_ref"]] - obs[..., self._idx["qd"]]
        if self.form == "closed":
            return lyapunov_fuzzy_pd_law(e_p, e_v, self.a_ep, self.a_ev, self.a_u)
        cols = [
            np.asarray(fis(np.stack([e_p[..., i], e_v[..., i]], axis=-1)))
            for i, fis in enumerate(self.rule_systems)
        ]
        return np.stack(cols, axis=-1)

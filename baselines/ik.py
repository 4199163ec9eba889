"""Conventional resolved-rate inverse kinematics, the methods seed 000 compares FIKM against.

* :class:`PseudoInverseIK`: dq = J⁺ dx with the Moore–Penrose pseudo-inverse (minimum-norm joint
  increment; the seed's "inverse kinematics through pseudo-inverse of Jacobian", Table IV, eq. 45).
* :class:`DampedLeastSquaresIK`: dq = Jᵀ (J Jᵀ + λ² I)⁻¹ dx (Wampler 1986; Nakamura & Hanafusa 1986),
  the standard singularity-robust variant; λ = 0.05 m by default.

Both clip the error to ±dr_max per component (0.1 m, like FIKM's universe, so all three methods take
the same commanded step) and apply an optional scalar gain.  They share FIKM's policy contract
(``step``, ``predict``, ``reset``, ``from_env``): ``env.unwrapped.obs_layout`` with slices ``'q'``,
``'ee_pos'``, ``'ee_ref'`` and ``env.unwrapped.dh_table``; action = joint increments dq [rad].
``predict`` is :class:`fuzzy_envs.controller.Controller`'s (checks, clipping to the action bounds);
being stateless, they also take a batch ``(N, obs_dim)``, one resolved-rate step per row.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzy_envs.controller import Controller
from fuzzy_envs.policy import KINEMATIC_FIELDS, check_obs_layout, kinematic_contract, kinematic_error, observation_size
from fuzzy_envs.robots.dh import DHTable

Array = NDArray[np.float64]

__all__ = ["DampedLeastSquaresIK", "PseudoInverseIK"]


class _ResolvedRateIK(Controller):
    """Shared checks, the observation split and construction from an env."""

    #: Increments stay float64, as FIKM's do (the env casts them to its float32 action space).
    action_dtype = np.float64
    overflow_hint = "the Jacobian solve overflowed (ill-conditioned Jacobian?)"

    def __init__(
        self,
        dh: DHTable,
        *,
        gain: float = 1.0,
        dr_max: float = 0.1,
        obs_layout: Mapping[str, slice] | None = None,
        action_low: ArrayLike | None = None,
        action_high: ArrayLike | None = None,
    ) -> None:
        if not (math.isfinite(gain) and gain > 0):
            raise ValueError(f"gain = {gain!r}; must be a finite number > 0")
        if not (math.isfinite(dr_max) and dr_max > 0):
            raise ValueError(f"dr_max = {dr_max!r}; must be a finite length > 0 [m]")
        self.dh, self.gain, self.dr_max = dh, float(gain), float(dr_max)
        self.m, self.n = dh.task_dim, dh.n_joints
        self.obs_layout = None if obs_layout is None else check_obs_layout(obs_layout, KINEMATIC_FIELDS)
        obs_dim = None if self.obs_layout is None else observation_size(self.obs_layout, KINEMATIC_FIELDS)
        super().__init__(obs_dim, self.n, action_low, action_high)

    def _prepare(self, q: ArrayLike, dx: ArrayLike) -> tuple[Array, Array]:
        """Validated Jacobian (m, n) [m/rad] at q and the clipped, scaled error (m,) [m]."""
        ql = np.asarray(q, dtype=float).ravel().tolist()
        dl = np.asarray(dx, dtype=float).ravel().tolist()
        if len(ql) != self.n or not all(map(math.isfinite, ql)):
            raise ValueError(f"q = {ql}; expected {self.n} finite joint angles [rad]")
        if len(dl) != self.m or not all(map(math.isfinite, dl)):
            raise ValueError(f"dx = {dl}; expected {self.m} finite Cartesian errors [m] (NaN target?)")
        _, jac = self.dh.position_and_jacobian_lists(ql)
        lim = self.dr_max
        return np.array(jac), self.gain * np.array([min(lim, max(-lim, v)) for v in dl])

    def step(self, q: ArrayLike, dx: ArrayLike) -> Array:
        """Joint increments dq [rad] for the Cartesian error dx [m] at q [rad] (Jacobian included)."""
        raise NotImplementedError

    def _act(self, obs: NDArray[Any], values: list[float]) -> Array:
        q, dx, _ = kinematic_error(obs, self.obs_layout)  # type: ignore[arg-type]  # obs_dim None: never called
        return self.step(q, dx)

    @classmethod
    def from_env(cls, env: Any, **overrides: Any) -> Any:
        """Build from an env whose ``unwrapped`` has ``obs_layout`` and ``dh_table``."""
        kwargs = kinematic_contract(env)
        dh = kwargs.pop("dh_table")
        return cls(dh, **{**kwargs, **overrides})


class PseudoInverseIK(_ResolvedRateIK):
    """dq = gain · J⁺(q) dx, J⁺ by SVD (``numpy.linalg.pinv``, singular values < rcond·σ_max dropped).

    Args: see :class:`_ResolvedRateIK`; ``rcond`` is the relative cut-off of small singular values.
    """

    def __init__(self, dh: DHTable, *, rcond: float = 1e-6, **kwargs: Any) -> None:
        super().__init__(dh, **kwargs)
        if not (math.isfinite(rcond) and 0 <= rcond < 1):
            raise ValueError(f"rcond = {rcond!r}; must be in [0, 1)")
        self.rcond = float(rcond)

    def step(self, q: ArrayLike, dx: ArrayLike) -> Array:
        """Minimum-norm joint increments dq [rad] for dx [m] (pseudo-inverse resolved rate)."""
        jac, dr = self._prepare(q, dx)
        return np.linalg.pinv(jac, rcond=self.rcond) @ dr


class DampedLeastSquaresIK(_ResolvedRateIK):
    """dq = gain · Jᵀ (J Jᵀ + λ² I)⁻¹ dx — damped least squares with damping λ [m]."""

    def __init__(self, dh: DHTable, *, damping: float = 0.05, **kwargs: Any) -> None:
        super().__init__(dh, **kwargs)
        if not (math.isfinite(damping) and damping > 0):
            raise ValueError(f"damping = {damping!r}; must be a finite length > 0 [m]")
        self.damping = float(damping)
        self._lam2 = self.damping**2 * np.eye(self.m)

    def step(self, q: ArrayLike, dx: ArrayLike) -> Array:
        """Damped least-squares joint increments dq [rad] for dx [m]."""
        jac, dr = self._prepare(q, dx)
        return jac.T @ np.linalg.solve(jac @ jac.T + self._lam2, dr)

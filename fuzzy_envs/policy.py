"""The two seams every controller and model in this project meets.

* :class:`Policy` — anything that maps an observation to an action, with the exact
  ``predict`` signature of a stable-baselines3 model plus ``reset()`` for stateful
  controllers (adaptive laws, filters, self-organising rule tables).
* :class:`DynamicsModel` — a rigid-body model of a manipulator: the analytic nominal
  model of a robot, a fitted fuzzy inverse dynamics, or a nominal model plus a residual.

Controllers never reach into an env instance: what they need comes from the observation
(through the env's published ``obs_layout``) or from a model handed to them at construction.
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


@runtime_checkable
class Policy(Protocol):
    """What :func:`fuzzy_envs.evaluation.evaluate` needs of a controller.

    ``predict`` returns ``(action, state)`` in the env's physical action units (N·m, V or rad
    increments); ``state`` is the recurrent state (``None`` for all policies here).
    """

    def predict(
        self,
        observation: Any,
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> tuple[NDArray[Any], Any]: ...

    def reset(self) -> None: ...


@runtime_checkable
class DynamicsModel(Protocol):
    """Joint-space rigid-body dynamics  τ = M(q) q̈ + C(q, q̇) q̇ + g(q) + f(q̇).

    All methods take joint positions ``q`` [rad], velocities ``qd`` [rad/s] and accelerations
    ``qdd`` [rad/s²] as arrays of shape ``(n,)`` or a batch ``(..., n)``, and return torques
    [N·m] (or ``(..., n, n)`` for the mass matrix [kg·m²]).
    """

    n_dof: int

    def mass_matrix(self, q: Array) -> Array: ...

    def coriolis(self, q: Array, qd: Array) -> Array:
        """The Coriolis/centrifugal torque vector C(q, q̇) q̇ [N·m]."""
        ...

    def gravity(self, q: Array) -> Array: ...

    def friction(self, qd: Array) -> Array: ...

    def inverse_dynamics(self, q: Array, qd: Array, qdd: Array) -> Array:
        """τ [N·m] including Coriolis, gravity and friction."""
        ...


def observation_fields(
    observation: Any, layout: dict[str, slice], names: tuple[str, ...]
) -> tuple[NDArray[np.float64], ...]:
    """The named fields of a flat observation (``(dim,)`` or a batch ``(N, dim)``) as float64 arrays,
    read through an env's published ``obs_layout``; an unknown name raises ``KeyError`` listing
    the layout."""
    obs = np.asarray(observation, dtype=np.float64)
    missing = [n for n in names if n not in layout]
    if missing:
        raise KeyError(f"observation layout has no field(s) {missing}; it has {list(layout)}")
    return tuple(obs[..., layout[n]] for n in names)

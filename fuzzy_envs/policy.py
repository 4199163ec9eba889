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

import sys
from collections.abc import Mapping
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


def observation_size(layout: Mapping[str, slice], fields: tuple[str, ...]) -> int:
    """The least flat-observation length [entries] that holds every one of ``fields`` of ``layout``
    (the largest index they cover, plus one); a controller refuses shorter observations."""
    extent = 0
    for name in fields:
        covered = range(*layout[name].indices(sys.maxsize))
        if len(covered):
            extent = max(extent, max(covered[0], covered[-1]) + 1)
    return extent


#: Observation fields a resolved-rate IK policy reads on the reach / path-tracking envs.
KINEMATIC_FIELDS = ("q", "ee_pos", "ee_ref")


def kinematic_contract(env: Any) -> dict[str, Any]:
    """What an IK policy may take from a kinematic env: ``obs_layout`` (with :data:`KINEMATIC_FIELDS`),
    ``dh_table`` and the action bounds [rad per step]; a clear ``ValueError`` otherwise."""
    from fuzzy_envs.robots.dh import DHTable

    u = getattr(env, "unwrapped", env)
    layout, dh = getattr(u, "obs_layout", None), getattr(u, "dh_table", None)
    if not isinstance(layout, dict | Mapping) or not isinstance(dh, DHTable):
        raise ValueError(
            "env.unwrapped must provide obs_layout (mapping name → slice) and dh_table "
            f"(DHTable); got obs_layout={type(layout).__name__}, dh_table={type(dh).__name__}"
        )
    missing = [k for k in KINEMATIC_FIELDS if k not in layout]
    if missing:
        raise ValueError(f"env obs_layout lacks {missing}; has {sorted(layout)}; needs {list(KINEMATIC_FIELDS)}")
    out: dict[str, Any] = {"obs_layout": layout, "dh_table": dh}
    space = getattr(env, "action_space", None)
    if space is not None and hasattr(space, "low"):
        out.update(action_low=space.low, action_high=space.high)
    return out


def kinematic_error(
    observation: Any, layout: Mapping[str, slice]
) -> tuple[NDArray[np.float64], NDArray[np.float64], bool]:
    """(q [rad], dx = ee_ref − ee_pos [m], batched) from one flat observation, ``(dim,)`` or ``(1, dim)``."""
    obs = np.asarray(observation, dtype=np.float64)
    batched = obs.ndim == 2
    if batched and obs.shape[0] != 1:
        raise ValueError(f"observation has shape {obs.shape}; pass one env's observation")
    flat = obs.reshape(-1)
    return flat[layout["q"]], flat[layout["ee_ref"]] - flat[layout["ee_pos"]], batched


def build_obs_layout(fields: list[tuple[str, int]]) -> tuple[dict[str, slice], int]:
    """The published ``obs_layout`` (ordered name → slice) of a flat observation made of ``fields``
    (name, size) laid end to end, and its total size."""
    layout: dict[str, slice] = {}
    start = 0
    for name, size in fields:
        layout[name] = slice(start, start + size)
        start += size
    return layout, start


def check_obs_layout(layout: Any, fields: tuple[str, ...]) -> dict[str, slice]:
    """A controller's check of the ``obs_layout`` it is given: a mapping that has every one of
    ``fields``, each a slice; returns it as a plain dict. ``TypeError`` for a non-mapping or a
    non-slice entry, ``ValueError`` naming the missing fields and the ones present."""
    if not isinstance(layout, Mapping):
        raise TypeError(f"obs_layout must be a mapping name -> slice, got {type(layout).__name__}")
    missing = [k for k in fields if k not in layout]
    if missing:
        raise ValueError(f"obs_layout lacks {missing}; needs {list(fields)}, has {list(layout)}")
    bad = {k: layout[k] for k in fields if not isinstance(layout[k], slice)}
    if bad:
        raise TypeError(f"obs_layout entries must be slices, got {bad}")
    return dict(layout)

"""Seed-000 presets of :class:`~fuzzy_envs.envs.kinematic.KinematicArmEnv`: the DH arms by name, the
tasks and servos, the reach start/target and default path per arm, and cached workspace / IK look-ups."""

from __future__ import annotations

import functools

import numpy as np
from numpy.typing import NDArray

from fuzzy_envs.robots.dh import arm7, planar2r_kin, planar4r_kin
from fuzzy_envs.tasks.cartesian import is_reachable, position_ik

Array = NDArray[np.float64]

DH_TABLES = {"planar2r_kin": planar2r_kin, "planar4r_kin": planar4r_kin, "arm7": arm7}
#: robot → (start configuration [rad], large-step target [m]) — seed §IV-C; arm7: the seed's line ends
REACH_DEFAULTS: dict[str, tuple[tuple[float, ...], tuple[float, ...]]] = {
    "planar2r_kin": ((0.0, 0.0), (0.0, 1.5)),
    "planar4r_kin": ((0.0,) * 4, (0.0, 1.0)),
    "arm7": ((0.0,) * 7, (0.7, -0.35, -0.15)),
}
DEFAULT_PATH = {"planar2r_kin": "curved", "planar4r_kin": "curved", "arm7": "complex"}
TASKS = ("reach", "path")
SERVOS = ("pd", "kinematic")


@functools.lru_cache(maxsize=256)
def _reachable(robot: str, x: tuple[float, ...]) -> bool:
    """Cached :func:`is_reachable` (the 3-D check runs a batched IK, ≈ 0.2 s)."""
    return is_reachable(DH_TABLES[robot](), x)


@functools.lru_cache(maxsize=64)
def _start_ik(robot: str, x: tuple[float, ...], seeds: tuple[tuple[float, ...], ...]) -> tuple[Array, float]:
    """Cached :func:`position_ik` for a path's start configuration (deterministic)."""
    q, res = position_ik(DH_TABLES[robot](), x, np.asarray(seeds))
    q.setflags(write=False)
    return q, res

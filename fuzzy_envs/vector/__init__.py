"""Batched (numpy) simulation: N arms of one env id stepped as arrays, as ``gymnasium.vector.VectorEnv``\\ s.

``gym.make_vec(id, num_envs=N, vectorization_mode="vector_entry_point", **kwargs)`` builds them for the ids in
:data:`VECTOR_IDS` (their ``vector_entry_point`` is ``fuzzy_envs.vector:make_vector_<id>``): the three joint-tracking
ids (:mod:`fuzzy_envs.vector.tracking`) and the six seed-000 Reach/PathTrack ids (:mod:`fuzzy_envs.vector.kinematic`);
the wire-actuated digger has none (out of scope). Env i of a vector
env is the PyBullet env ``gym.make(id, **kwargs)`` reset with seed s + i, to round-off (the module docstrings
list every difference). :mod:`fuzzy_envs.vector.sb3` adapts them to stable-baselines3 (import it only with the
``rl`` extra installed).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from gymnasium.vector import VectorEnv

from fuzzy_envs.vector.kinematic import KinematicVectorEnv
from fuzzy_envs.vector.tracking import TrackingVectorEnv

#: env id → vector env class (the digger ids have none: out of scope)
VECTOR_ENVS: dict[str, Callable[..., VectorEnv]] = {
    "Planar2Track-v0": TrackingVectorEnv,
    "DirectDrive2Track-v0": TrackingVectorEnv,
    "ScaraTrack-v0": TrackingVectorEnv,
    **dict.fromkeys(
        ("Planar2Reach-v0", "Planar4Reach-v0", "Arm7Reach-v0", "Planar2PathTrack-v0", "Planar4PathTrack-v0",
         "Arm7PathTrack-v0"),
        KinematicVectorEnv,
    ),
}
VECTOR_IDS = tuple(VECTOR_ENVS)


def make_vector(env_id: str, num_envs: int = 1, **kwargs: Any) -> VectorEnv:
    """The batched env of ``env_id`` with ``num_envs`` arms and the single env's ``kwargs``."""
    if env_id not in VECTOR_ENVS:
        raise ValueError(f"no batched env for {env_id!r}; available: {list(VECTOR_IDS)}")
    return VECTOR_ENVS[env_id](env_id, num_envs=num_envs, **kwargs)


@dataclass(frozen=True)
class VectorIdMaker:
    """The ``vector_entry_point`` of one id: ``VectorIdMaker(id)(num_envs=N, **kw) == make_vector(id, N, **kw)``."""

    env_id: str

    def __call__(self, num_envs: int = 1, **kwargs: Any) -> VectorEnv:
        return make_vector(self.env_id, num_envs=num_envs, **kwargs)


def vector_entry_point(env_id: str) -> str | None:
    """The ``vector_entry_point`` string of ``env_id`` for ``gym.register`` (``None`` without a batched env)."""
    return f"{__name__}:{_maker_name(env_id)}" if env_id in VECTOR_ENVS else None


def _maker_name(env_id: str) -> str:
    return "make_vector_" + env_id.replace("-", "_")


_MAKERS = {_maker_name(env_id): VectorIdMaker(env_id) for env_id in VECTOR_ENVS}


def __getattr__(name: str) -> VectorIdMaker:  # the per-id entry points
    try:
        return _MAKERS[name]
    except KeyError:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}") from None


__all__ = [
    "VECTOR_ENVS",
    "VECTOR_IDS",
    "KinematicVectorEnv",
    "TrackingVectorEnv",
    "VectorIdMaker",
    "make_vector",
    "vector_entry_point",
]

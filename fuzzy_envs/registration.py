"""Registration of every env id from one table, and the one ``make`` path behind them.

:data:`ENV_TABLE` maps each id to its env class and the keyword arguments the id fixes (the robot,
the task). Every id is registered with its own entry point ``fuzzy_envs.registration:make_<id>``
(one :class:`IdMaker` per id, all calling :func:`make`), so the maker knows which id it builds:
a keyword the id fixes (``gym.make("Planar2Reach-v0", robot="arm7")``) or an unknown keyword is
refused with a ``TypeError`` naming it and listing the allowed ones — an env's ``spec.id`` never lies.

Episode length depends on the kwargs (``trajectory``, ``duration``, ``control_dt``), so the maker
wraps the env in :class:`EpisodeTimeLimit` (gymnasium's ``TimeLimit``) with the env's
``max_episode_steps``: truncation stays gymnasium's, not the env's. The ids are registered without
``max_episode_steps`` and ``EpisodeTimeLimit`` keeps it out of ``env.spec``, so
``gym.make(env.spec)`` rebuilds the same wrapper stack (not a second ``TimeLimit`` that would keep
an old length), and ``gym.make(env.spec, duration=...)`` gets the new length. The number of steps
is ``env.unwrapped.max_episode_steps``.
"""

from __future__ import annotations

import inspect
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
from gymnasium.wrappers import TimeLimit

from fuzzy_envs.envs.digger import WireDiggerEnv
from fuzzy_envs.envs.kinematic import GoalKinematicArmEnv, KinematicArmEnv
from fuzzy_envs.envs.tracking import RobotTaskEnv

ENV_IDS: list[str] = []

#: env id → (env class, keyword arguments the id fixes)
ENV_TABLE: dict[str, tuple[type[gym.Env], dict[str, Any]]] = {
    "Planar2Track-v0": (RobotTaskEnv, {"robot": "planar2"}),
    "DirectDrive2Track-v0": (RobotTaskEnv, {"robot": "direct_drive2"}),
    "ScaraTrack-v0": (RobotTaskEnv, {"robot": "scara"}),
    "Planar2Reach-v0": (KinematicArmEnv, {"robot": "planar2r_kin", "task": "reach"}),
    "Planar4Reach-v0": (KinematicArmEnv, {"robot": "planar4r_kin", "task": "reach"}),
    "Arm7Reach-v0": (KinematicArmEnv, {"robot": "arm7", "task": "reach"}),
    "Planar2PathTrack-v0": (KinematicArmEnv, {"robot": "planar2r_kin", "task": "path"}),
    "Planar4PathTrack-v0": (KinematicArmEnv, {"robot": "planar4r_kin", "task": "path"}),
    "Arm7PathTrack-v0": (KinematicArmEnv, {"robot": "arm7", "task": "path"}),
    "WireDiggerTrack-v0": (WireDiggerEnv, {"task": "track"}),
    "WireDiggerDig-v0": (WireDiggerEnv, {"task": "dig"}),
}

#: env id → ``vector_entry_point`` of the ids that have a batched numpy env (``fuzzy_envs.vector``; a string, so
#: importing fuzzy_envs does not import it): ``gym.make_vec(id, num_envs=N, vectorization_mode="vector_entry_point")``
VECTOR_ENTRY_POINTS: dict[str, str] = {
    env_id: "fuzzy_envs.vector:make_vector_" + env_id.replace("-", "_")
    for env_id in (
        "Planar2Track-v0", "DirectDrive2Track-v0", "ScaraTrack-v0", "Planar2Reach-v0", "Planar4Reach-v0",
        "Arm7Reach-v0", "Planar2PathTrack-v0", "Planar4PathTrack-v0", "Arm7PathTrack-v0",
    )
}

#: env id → robot id, for the joint-tracking ids
TRACKING_IDS = {k: v[1]["robot"] for k, v in ENV_TABLE.items() if v[0] is RobotTaskEnv}
#: env id → (robot, task), for the seed-000 kinematic ids
KINEMATIC_IDS = {k: (v[1]["robot"], v[1]["task"]) for k, v in ENV_TABLE.items() if v[0] is KinematicArmEnv}


class EpisodeTimeLimit(TimeLimit):
    """gymnasium's ``TimeLimit`` whose length the maker derives from the env's kwargs; it leaves
    ``spec.max_episode_steps`` unset so that ``gym.make(env.spec)`` derives it again."""

    @property
    def spec(self) -> gym.envs.registration.EnvSpec | None:
        return self.env.spec


def allowed_kwargs(env_id: str) -> list[str]:
    """The keyword arguments ``gym.make(env_id, ...)`` accepts (the class's, less the ones the id fixes)."""
    cls, fixed = _entry(env_id)
    return sorted(set(inspect.signature(cls.__init__).parameters) - {"self", *fixed})


def _entry(env_id: str) -> tuple[type[gym.Env], dict[str, Any]]:
    if env_id not in ENV_TABLE:
        raise ValueError(f"unknown env id {env_id!r}; registered: {sorted(ENV_TABLE)}")
    return ENV_TABLE[env_id]


def make(env_id: str, **kwargs: Any) -> gym.Env:
    """Build the env of ``env_id`` with ``kwargs`` wrapped in :class:`EpisodeTimeLimit`.

    Raises:
        TypeError: a keyword the id fixes, or one the env does not take (the message lists the allowed ones).
    """
    cls, fixed = _entry(env_id)
    allowed = allowed_kwargs(env_id)
    given_fixed = sorted(k for k in kwargs if k in fixed)
    if given_fixed:
        fixed_text = ", ".join(f"{k}={fixed[k]!r}" for k in given_fixed)
        raise TypeError(
            f"{env_id} fixes {fixed_text}: make the id that has the value you want instead; "
            f"allowed keyword arguments: {allowed}"
        )
    unknown = sorted(set(kwargs) - set(allowed))
    if unknown:
        raise TypeError(f"{env_id}: unknown keyword argument(s) {unknown}; allowed: {allowed}")
    if cls is KinematicArmEnv and kwargs.get("goal_conditioned"):
        cls = GoalKinematicArmEnv
    env = cls(**fixed, **kwargs)
    return EpisodeTimeLimit(env, max_episode_steps=env.max_episode_steps)  # type: ignore[attr-defined]


@dataclass(frozen=True)
class IdMaker:
    """The entry point of one registered id: ``IdMaker(env_id)(**kwargs) == make(env_id, **kwargs)``."""

    env_id: str

    def __call__(self, **kwargs: Any) -> gym.Env:
        return make(self.env_id, **kwargs)


def _maker_name(env_id: str) -> str:
    return "make_" + env_id.replace("-", "_")


_MAKERS = {_maker_name(env_id): IdMaker(env_id) for env_id in ENV_TABLE}


def __getattr__(name: str) -> IdMaker:  # the per-id entry points, ``fuzzy_envs.registration:make_<id>``
    try:
        return _MAKERS[name]
    except KeyError:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}") from None


def register_envs() -> None:
    """Register every id of :data:`ENV_TABLE` (idempotent) and list it in :data:`ENV_IDS`."""
    for env_id in ENV_TABLE:
        if env_id not in gym.registry:
            gym.register(
                id=env_id,
                entry_point=f"{__name__}:{_maker_name(env_id)}",
                vector_entry_point=VECTOR_ENTRY_POINTS.get(env_id),
            )
        if env_id not in ENV_IDS:
            ENV_IDS.append(env_id)

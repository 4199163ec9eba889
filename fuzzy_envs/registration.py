"""Registration of every env id: a loop over (robot, task) that also fills ``ENV_IDS``.

Episode length depends on the kwargs (``trajectory``, ``duration``, ``control_dt``), so the
registered entry point is :func:`make_tracking_env`, which builds the env and wraps it in
gymnasium's :class:`~gymnasium.wrappers.TimeLimit` with the matching number of steps: truncation
stays gymnasium's, not the env's.
"""

from __future__ import annotations

import inspect
from typing import Any

import gymnasium as gym
from gymnasium.wrappers import TimeLimit

from fuzzy_envs.env import RobotTaskEnv

ENV_IDS: list[str] = []

#: env id → robot id
TRACKING_IDS = {
    "Planar2Track-v0": "planar2",
    "DirectDrive2Track-v0": "direct_drive2",
    "ScaraTrack-v0": "scara",
}

_TRACKING_KWARGS = sorted(set(inspect.signature(RobotTaskEnv.__init__).parameters) - {"self", "robot"})


def _check_kwargs(env_id: str, kwargs: dict[str, Any], allowed: list[str]) -> None:
    unknown = sorted(set(kwargs) - set(allowed))
    if unknown:
        raise TypeError(f"{env_id}: unknown keyword argument(s) {unknown}; allowed: {allowed}")


def make_tracking_env(robot: str, **kwargs: Any) -> gym.Env:
    """Build ``RobotTaskEnv(robot, **kwargs)`` wrapped in ``TimeLimit(duration / control_dt)``."""
    env_id = next((k for k, v in TRACKING_IDS.items() if v == robot), robot)
    _check_kwargs(env_id, kwargs, _TRACKING_KWARGS)
    env = RobotTaskEnv(robot=robot, **kwargs)
    return TimeLimit(env, max_episode_steps=env.max_episode_steps)


#: Modules that register further env families; each defines ``register(env_ids: list[str]) -> None``
#: which calls ``gym.register`` for its ids (if not yet registered) and appends them to ``env_ids``.
FAMILY_MODULES = ("fuzzy_envs.kinematic_env", "fuzzy_envs.digger_env")


def make_tracking_id(_robot: str, **kwargs: Any) -> gym.Env:
    """Entry point of the registered tracking ids: the robot comes from the registration, so an
    extra ``robot=`` keyword is refused like any unknown name."""
    env_id = next((k for k, v in TRACKING_IDS.items() if v == _robot), _robot)
    _check_kwargs(env_id, kwargs, _TRACKING_KWARGS)
    return make_tracking_env(_robot, **kwargs)


def register_envs() -> None:
    """Register all ids (idempotent)."""
    import importlib
    import importlib.util

    for env_id, robot in TRACKING_IDS.items():
        if env_id not in gym.registry:
            gym.register(
                id=env_id,
                entry_point="fuzzy_envs.registration:make_tracking_id",
                kwargs={"_robot": robot},
            )
        if env_id not in ENV_IDS:
            ENV_IDS.append(env_id)
    for name in FAMILY_MODULES:
        if importlib.util.find_spec(name) is not None:
            importlib.import_module(name).register(ENV_IDS)

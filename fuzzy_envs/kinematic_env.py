"""``KinematicArmEnv``: seed 000's inverse-kinematics tasks (large-step reach, Cartesian path tracking)
on the DH arms ``planar2r_kin``, ``planar4r_kin``, ``arm7``, and their registration.

The env classes :class:`KinematicArmEnv` and :class:`GoalKinematicArmEnv` live in
:mod:`fuzzy_envs.kinematic_arm_env`, the arm/task presets in :mod:`fuzzy_envs.kinematic_presets`;
this module registers the ids (:func:`register`, entry point :func:`make_kinematic_env`) and
re-exports those names.
"""

from __future__ import annotations

import inspect
from typing import Any

import gymnasium as gym
from gymnasium.wrappers import TimeLimit

from fuzzy_envs.kinematic_arm_env import GoalKinematicArmEnv, KinematicArmEnv
from fuzzy_envs.kinematic_presets import DEFAULT_PATH as DEFAULT_PATH
from fuzzy_envs.kinematic_presets import DH_TABLES as DH_TABLES
from fuzzy_envs.kinematic_presets import REACH_DEFAULTS as REACH_DEFAULTS
from fuzzy_envs.kinematic_presets import SERVOS as SERVOS
from fuzzy_envs.kinematic_presets import TASKS as TASKS
from fuzzy_envs.kinematic_presets import Array as Array

# ------------------------------------------------------------------------------------ registration
#: env id → (robot, task)
KINEMATIC_IDS = {
    "Planar2Reach-v0": ("planar2r_kin", "reach"),
    "Planar4Reach-v0": ("planar4r_kin", "reach"),
    "Arm7Reach-v0": ("arm7", "reach"),
    "Planar2PathTrack-v0": ("planar2r_kin", "path"),
    "Planar4PathTrack-v0": ("planar4r_kin", "path"),
    "Arm7PathTrack-v0": ("arm7", "path"),
}
_ALLOWED = sorted(set(inspect.signature(KinematicArmEnv.__init__).parameters) - {"self"})


def make_kinematic_env(**kwargs: Any) -> gym.Env:
    """Build :class:`KinematicArmEnv` (unknown keyword → ``TypeError`` listing the allowed ones) wrapped
    in ``TimeLimit`` of ``duration / control_dt`` steps (reach 50, path (t_f + 0.4 s)·50)."""
    unknown = sorted(set(kwargs) - set(_ALLOWED))
    if unknown:
        raise TypeError(f"unknown keyword argument(s) {unknown}; allowed: {_ALLOWED}")
    env = GoalKinematicArmEnv(**kwargs) if kwargs.get("goal_conditioned") else KinematicArmEnv(**kwargs)
    return TimeLimit(env, max_episode_steps=env.max_episode_steps)


def register(env_ids: list[str]) -> None:
    """Register the six seed-000 ids with gymnasium (idempotent) and append them to ``env_ids``."""
    for env_id, (robot, task) in KINEMATIC_IDS.items():
        if env_id not in gym.registry:
            gym.register(
                id=env_id,
                entry_point="fuzzy_envs.kinematic_env:make_kinematic_env",
                kwargs={"robot": robot, "task": task},
            )
        if env_id not in env_ids:
            env_ids.append(env_id)

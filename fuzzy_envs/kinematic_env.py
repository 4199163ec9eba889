"""``KinematicArmEnv``: seed 000's inverse-kinematics tasks (large-step reach, Cartesian path tracking)
on the DH arms ``planar2r_kin``, ``planar4r_kin``, ``arm7``, and their registration.

The env classes :class:`KinematicArmEnv` and :class:`GoalKinematicArmEnv` live in
:mod:`fuzzy_envs.kinematic_arm_env`, the arm/task presets in :mod:`fuzzy_envs.kinematic_presets`;
this module re-exports those names; the ids are registered by :mod:`fuzzy_envs.registration`.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym

from fuzzy_envs.kinematic_arm_env import GoalKinematicArmEnv as GoalKinematicArmEnv
from fuzzy_envs.kinematic_arm_env import KinematicArmEnv as KinematicArmEnv
from fuzzy_envs.kinematic_presets import DEFAULT_PATH as DEFAULT_PATH
from fuzzy_envs.kinematic_presets import DH_TABLES as DH_TABLES
from fuzzy_envs.kinematic_presets import REACH_DEFAULTS as REACH_DEFAULTS
from fuzzy_envs.kinematic_presets import SERVOS as SERVOS
from fuzzy_envs.kinematic_presets import TASKS as TASKS
from fuzzy_envs.kinematic_presets import Array as Array


def make_kinematic_env(robot: str = "planar2r_kin", task: str = "reach", **kwargs: Any) -> gym.Env:
    """The registered id of ``(robot, task)`` built by :func:`fuzzy_envs.registration.make`."""
    from fuzzy_envs.registration import KINEMATIC_IDS, make

    env_id = next((k for k, v in KINEMATIC_IDS.items() if v == (robot, task)), None)
    if env_id is None:
        raise ValueError(f"no kinematic env for robot={robot!r}, task={task!r}; registered: {KINEMATIC_IDS}")
    return make(env_id, **kwargs)

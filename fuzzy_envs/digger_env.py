"""``WireDiggerTrack-v0`` and ``WireDiggerDig-v0``: the seed-001 wire-actuated digging arm in PyBullet.

The robot, its wires and actuators are documented in :mod:`fuzzy_envs.robots.wire_digger`; the
soil model in :mod:`fuzzy_envs.tasks.soil`. Registered by :func:`register` (called from
:mod:`fuzzy_envs.registration`); :func:`make_wire_digger_env` is the entry point. The env class
:class:`WireDiggerEnv` lives in :mod:`fuzzy_envs.wire_digger_env`, its references (harmonic
excitation, :class:`DigCycle`) in :mod:`fuzzy_envs.tasks.digger_references`; both are re-exported here.
"""

from __future__ import annotations

import inspect
from typing import Any

import gymnasium as gym
from gymnasium.wrappers import TimeLimit

from fuzzy_envs.tasks.digger_references import DIG_HOME as DIG_HOME
from fuzzy_envs.tasks.digger_references import DIG_WAYPOINTS as DIG_WAYPOINTS
from fuzzy_envs.tasks.digger_references import EXCITATION_AMPLITUDE as EXCITATION_AMPLITUDE
from fuzzy_envs.tasks.digger_references import EXCITATION_CENTER as EXCITATION_CENTER
from fuzzy_envs.tasks.digger_references import Array as Array
from fuzzy_envs.tasks.digger_references import DigCycle, harmonic_excitation
from fuzzy_envs.wire_digger_env import ENCODER_RESOLUTION as ENCODER_RESOLUTION
from fuzzy_envs.wire_digger_env import TASKS, WireDiggerEnv
from fuzzy_envs.wire_digger_env import TOOL_WIDTH as TOOL_WIDTH

_KWARGS = sorted(set(inspect.signature(WireDiggerEnv.__init__).parameters) - {"self", "task"})


def make_wire_digger_env(task: str, **kwargs: Any) -> gym.Env:
    """Build ``WireDiggerEnv(task, **kwargs)`` wrapped in ``TimeLimit(duration / control_dt)``;
    an unknown keyword raises ``TypeError`` listing the allowed ones."""
    unknown = sorted(set(kwargs) - set(_KWARGS))
    if unknown:
        raise TypeError(f"{TASKS.get(task, task)}: unknown keyword argument(s) {unknown}; allowed: {_KWARGS}")
    env = WireDiggerEnv(task=task, **kwargs)
    return TimeLimit(env, max_episode_steps=env.max_episode_steps)


def register(env_ids: list[str]) -> None:
    """Register ``WireDiggerTrack-v0`` and ``WireDiggerDig-v0`` (idempotent) and list them in ``env_ids``."""
    for task, env_id in TASKS.items():
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point="fuzzy_envs.digger_env:make_wire_digger_env", kwargs={"task": task})
        if env_id not in env_ids:
            env_ids.append(env_id)


__all__ = ["DigCycle", "WireDiggerEnv", "harmonic_excitation", "make_wire_digger_env", "register"]

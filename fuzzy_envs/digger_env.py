"""``WireDiggerTrack-v0`` and ``WireDiggerDig-v0``: the seed-001 wire-actuated digging arm in PyBullet.

The robot, its wires and actuators are documented in :mod:`fuzzy_envs.robots.wire_digger`; the
soil model in :mod:`fuzzy_envs.tasks.soil`. Registered by :mod:`fuzzy_envs.registration`. The env class
:class:`WireDiggerEnv` lives in :mod:`fuzzy_envs.wire_digger_env`, its references (harmonic
excitation, :class:`DigCycle`) in :mod:`fuzzy_envs.tasks.digger_references`; both are re-exported here.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym

from fuzzy_envs.tasks.digger_references import DIG_HOME as DIG_HOME
from fuzzy_envs.tasks.digger_references import DIG_WAYPOINTS as DIG_WAYPOINTS
from fuzzy_envs.tasks.digger_references import EXCITATION_AMPLITUDE as EXCITATION_AMPLITUDE
from fuzzy_envs.tasks.digger_references import EXCITATION_CENTER as EXCITATION_CENTER
from fuzzy_envs.tasks.digger_references import Array as Array
from fuzzy_envs.tasks.digger_references import DigCycle, harmonic_excitation
from fuzzy_envs.wire_digger_env import ENCODER_RESOLUTION as ENCODER_RESOLUTION
from fuzzy_envs.wire_digger_env import TASKS, WireDiggerEnv
from fuzzy_envs.wire_digger_env import TOOL_WIDTH as TOOL_WIDTH


def make_wire_digger_env(task: str, **kwargs: Any) -> gym.Env:
    """The registered id of ``task`` (``"track"``/``"dig"``) built by :func:`fuzzy_envs.registration.make`."""
    from fuzzy_envs.registration import make

    if task not in TASKS:
        raise ValueError(f"task must be one of {sorted(TASKS)}, got {task!r}")
    return make(TASKS[task], **kwargs)


__all__ = ["DigCycle", "WireDiggerEnv", "harmonic_excitation", "make_wire_digger_env"]

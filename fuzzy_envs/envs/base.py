"""What every arm env of this project shares: the simulation's lifetime, the reset/step order, the
construction steps (timing, episode length, render mode, observation layout) and the bounds on
initial error and sensor noise that keep a typo from producing an infinite observation.

Subclasses own one :class:`~fuzzy_envs.sim.Simulation` as ``self.sim`` and call
:meth:`ArmEnv._begin_reset` at the top of ``reset`` and :meth:`ArmEnv._check_ready` in ``step``.
Copies (``copy.deepcopy``, ``pickle``) get their own PyBullet client through the simulation's own
copy protocol and continue identically (same state, same random generator).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from fuzzy_envs import validation as check
from fuzzy_envs.policy import build_obs_layout
from fuzzy_envs.sim import Simulation

#: Initial errors are bounded by half a turn per joint [rad]: enough for any task here, and it
#: keeps a typo such as ``1e300`` from producing an infinite observation.
MAX_INITIAL_ERROR = math.pi
#: Position-noise standard deviations are bounded [rad]: above this a measurement carries no information.
MAX_SENSOR_NOISE = 1.0


class ArmEnv(gym.Env):
    """Base of the tracking, kinematic and digger envs (lifecycle and numeric guards only)."""

    sim: Any
    n_dof: int
    _ready: bool = False
    control_dt: float
    physics_dt: float
    n_substeps: int
    duration: float
    max_episode_steps: int
    obs_layout: dict[str, slice]

    # --- construction helpers (each family's __init__ calls them in this order) ------------------
    def _init_timing(self, control_dt: Any, physics_dt: Any) -> None:
        """Control period [s], physics step [s] and the whole number of physics steps per control step."""
        self.control_dt = check.positive("control_dt", control_dt, unit="s")
        self.physics_dt = check.positive("physics_dt", physics_dt, unit="s")
        self.n_substeps = check.substeps(self.control_dt, self.physics_dt)

    def _init_episode(self, duration: float) -> None:
        """Episode length [s] and the number of control steps the registered ``TimeLimit`` allows."""
        self.duration = duration
        self.max_episode_steps = max(1, round(duration / self.control_dt))

    def _init_render_mode(self, render_mode: str | None) -> None:
        self.render_mode = check.render_mode(render_mode, self.metadata)

    def _publish_layout(self, names: list[tuple[str, int]]) -> spaces.Box:
        """Publish ``obs_layout`` (ordered name → slice) and return the flat float32 observation box."""
        self.obs_layout, size = build_obs_layout(names)
        return spaces.Box(-np.inf, np.inf, (size,), dtype=np.float32)

    def _init_simulation(self, gravity: tuple[float, float, float]) -> Simulation:
        """The env's one simulation (its own PyBullet client), at ``physics_dt`` in this render mode."""
        self.sim = Simulation(self.physics_dt, render_mode=self.render_mode, gravity=gravity)
        return self.sim

    def _begin_reset(
        self, seed: int | None, options: Mapping[str, Any] | None, allowed: tuple[str, ...]
    ) -> dict[str, Any]:
        """The start of every ``reset``: refuse a reset after :meth:`close`, check the options (only
        ``allowed`` names; an ``initial_error`` checked like the constructor's), then seed ``np_random``."""
        if not self.sim.connected:
            raise RuntimeError(f"{type(self).__name__}: reset() after close(); make a new env")
        checked = check.reset_options(options, allowed)
        if "initial_error" in checked:
            checked["initial_error"] = self.check_initial_error(checked["initial_error"])
        super().reset(seed=seed)
        return checked

    def check_initial_error(self, value: Any) -> NDArray[np.float64]:
        """An initial error: a scalar or one value per joint, each at most half a turn [rad]."""
        return check.per_joint(
            "initial_error", value, self.n_dof, -MAX_INITIAL_ERROR, MAX_INITIAL_ERROR, unit="rad"
        )

    def _check_ready(self) -> None:
        if not self.sim.connected:
            raise RuntimeError(f"{type(self).__name__}: step() after close(); make a new env")
        if not self._ready:
            raise RuntimeError(f"{type(self).__name__}: call reset() before step()")

    def close(self) -> None:
        """Disconnect the simulation (safe to call more than once)."""
        self._ready = False
        self.sim.close()

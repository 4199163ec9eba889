"""Residual reinforcement learning on top of any base controller (Johannink et al. 2019,
"Residual Reinforcement Learning for Robot Control", ICRA; Silver et al. 2018, "Residual Policy
Learning"): the applied input is the base policy's plus a bounded learned correction,

    u = π_base(o) + δ,    |δ_i| ≤ f_i · u_half,i,    u_half = (u_max − u_min)/2,

so with δ = 0 the closed loop *is* the base controller, and a learner can only move the input
by a fraction ``f`` of the actuator range (default f = 0.2: ±2 V on the ±10 V planar2 motors,
±30/±3 N·m on direct_drive2) — enough to cancel an unmodelled payload or friction without being
able to destabilise the loop with full-range exploratory inputs. The env still clips the sum to
its actuator limits.

* :class:`ResidualAction` — the gymnasium wrapper used for training. Its action space is the
  correction ``Box(−f·u_half, +f·u_half)`` in physical units (put ``RescaleAction(−1, 1)``
  on top, as for any env here).
* :class:`ResidualPolicy` — base + a trained SB3 correction as one deterministic Policy in
  physical units, for :func:`fuzzy_envs.evaluation.evaluate`.

The base policy is any object with ``predict``/``reset`` (e.g. ``agents.LyapunovFuzzyPD`` or
``baselines.ComputedTorque``), a factory ``env -> Policy`` (e.g. ``LyapunovFuzzyPD.from_env``),
or a dotted class name resolved at run time (``"agents.LyapunovFuzzyPD"``, as the zoo's
``env_wrapper`` kwargs need); this module imports no controller itself.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from baselines.rl.config import as_box
from baselines.rl.policy import SB3Policy
from fuzzy_envs.policy import Policy

BaseLike = Policy | Callable[[gym.Env], Policy] | str
DEFAULT_FRACTION = 0.2


def policy_name(policy: Any) -> str:
    """``module.Class`` of a policy object (what the metadata records as the residual's base)."""
    cls = type(policy)
    return f"{cls.__module__}.{cls.__qualname__}"


def resolve_base(base: BaseLike, env: gym.Env) -> Policy:
    """A Policy from a policy, a factory ``env -> Policy`` or a dotted class name (``from_env``)."""
    if isinstance(base, str):
        module, _, attr = base.rpartition(".")
        try:
            cls = getattr(importlib.import_module(module), attr)
        except (ImportError, AttributeError, ValueError) as exc:
            raise ValueError(f"cannot import base policy {base!r}: {exc}") from exc
        base = cls.from_env
    if hasattr(base, "predict") and hasattr(base, "reset"):
        return base  # type: ignore[return-value]
    if callable(base):
        built = base(env)
        if not (hasattr(built, "predict") and hasattr(built, "reset")):
            raise TypeError(
                f"base policy factory returned {type(built).__name__}, which lacks predict()/reset()"
            )
        return built
    raise TypeError(f"base_policy must be a Policy, a factory env -> Policy or a dotted name, got {base!r}")


def _fraction(fraction: float | Sequence[float], n: int) -> NDArray[np.float64]:
    arr = np.asarray(fraction, dtype=float)
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,) or not np.all(np.isfinite(arr)) or np.any(arr <= 0) or np.any(arr > 1):
        raise ValueError(
            f"fraction must be a number or {n} numbers in (0, 1] (of the half actuator range), "
            f"got {fraction!r}"
        )
    return arr


class ResidualAction(gym.Wrapper):
    """Apply ``base(obs) + δ``; δ ∈ ``Box(−f·u_half, f·u_half)`` in the env's physical unit (V or N·m).

    ``info`` gains ``base_action`` and ``residual_action`` [physical units]. The base policy is
    reset at every ``reset`` and reads the raw (unnormalised) observation.
    """

    def __init__(
        self, env: gym.Env, base_policy: BaseLike, fraction: float | Sequence[float] = DEFAULT_FRACTION
    ):
        super().__init__(env)
        space = env.action_space
        if not isinstance(space, gym.spaces.Box) or not np.all(np.isfinite(space.low)):
            raise TypeError(f"ResidualAction needs a bounded Box action space, got {space}")
        self.base = resolve_base(base_policy, env)
        self.fraction = _fraction(fraction, space.shape[0])
        half = (space.high.astype(float) - space.low.astype(float)) / 2.0
        self.bound = self.fraction * half
        self.action_space = gym.spaces.Box(
            -self.bound.astype(np.float32), self.bound.astype(np.float32), dtype=np.float32
        )
        self.base_name = base_policy if isinstance(base_policy, str) else policy_name(self.base)
        self._obs: Any = None

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        self.base.reset()
        self._obs = obs
        return obs, info

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        delta = np.clip(np.asarray(action, dtype=float).reshape(self.bound.shape), -self.bound, self.bound)
        u_base, _ = self.base.predict(self._obs, deterministic=True)
        u = (np.asarray(u_base, dtype=float).reshape(delta.shape) + delta).astype(np.float32)
        obs, reward, terminated, truncated, info = self.env.step(u)
        info["base_action"] = np.asarray(u_base, dtype=float)
        info["residual_action"] = delta
        self._obs = obs
        return obs, float(reward), terminated, truncated, info


class ResidualPolicy:
    """Base policy + trained SB3 correction, a deterministic Policy in physical units.

    ``predict`` returns clip(π_base(o) + δ(o), u_min, u_max) — the input the training wrapper
    applied (the env clips the same sum). Build with :meth:`load` / :meth:`from_env`.
    """

    def __init__(self, base: Policy, correction: SB3Policy, action_low: Any, action_high: Any) -> None:
        self.base, self.correction = base, correction
        self.low, self.high = np.asarray(action_low, float), np.asarray(action_high, float)

    @classmethod
    def load(cls, path: str | Path, env: gym.Env, base: BaseLike | None = None) -> ResidualPolicy:
        """Load a residual model trained with :class:`ResidualAction`. ``base`` defaults to the one
        the metadata names (built with ``from_env(env)``); a base of another class is refused."""
        correction = SB3Policy.load(path, env, residual=True)
        meta = correction.metadata["residual"]
        base_policy = resolve_base(meta["base"] if base is None else base, env)
        if policy_name(base_policy).rsplit(".", 1)[-1] != str(meta["base"]).rsplit(".", 1)[-1]:
            raise ValueError(
                f"{path}: trained as a residual on {meta['base']}, refusing base {policy_name(base_policy)}"
            )
        space = as_box(env.unwrapped.action_space)
        return cls(base_policy, correction, space.low, space.high)

    @classmethod
    def from_env(
        cls, env: gym.Env, path: str | Path | None = None, base: BaseLike | None = None, **overrides: Any
    ) -> ResidualPolicy:
        """``ResidualPolicy.load(path, env, base)``; ``path`` is required."""
        if path is None:
            raise ValueError("ResidualPolicy.from_env needs path=<model folder>")
        if overrides:
            raise TypeError(f"unknown argument(s) {sorted(overrides)}; allowed: path, base")
        return cls.load(path, env, base)

    def reset(self) -> None:
        self.base.reset()
        self.correction.reset()

    def predict(
        self, observation: Any, state: Any = None, episode_start: Any = None, deterministic: bool = True
    ) -> tuple[NDArray[np.float32], Any]:
        u_base, _ = self.base.predict(observation, deterministic=True)
        delta, _ = self.correction.predict(observation, deterministic=True)
        u = np.asarray(u_base, float) + np.asarray(delta, float)
        return np.clip(u, self.low, self.high).astype(np.float32), None

"""Observation features a learner gets beside the env's observation: the leaky integral of the tracking error.

A residual over an exact-model controller (CTC on ``DirectDrive2Track-v0``) trained on random payloads learns the
mean payload's correction and applies it when there is no payload (``hyperparams/residual_ppo_batched.yml``): what it
observes — the state, the reference, up to 320 ms of their history — does not tell it the load. What does is the
error the base leaves: with the model right it averages to about zero, with a payload it has a bias. The feature

    z_k = a · z_(k−1) + Δt · (q_ref,k − q_k),    a = exp(−Δt / τ),    z_(−1) = 0 at every episode start,

[rad·s] per joint (τ [s] the leak's time constant, Δt [s] the control period; a constant error e gives z → τ·e) is
appended to each observation (the ``error_integral: τ`` entry of a hyperparameter file). It is computed on the raw
observation, below :class:`VecNormalize`, so the normaliser scales it like any other entry.

* :class:`ErrorIntegral` — the recursion for one plant or a batch ``(N, obs_dim)`` of plants.
* :class:`VecErrorIntegral` — the SB3 ``VecEnv`` wrapper training uses (also on each ``terminal_observation``).
* :class:`baselines.rl.SB3Policy` runs the same :class:`ErrorIntegral` from the saved metadata at deployment
  (so a model with the feature is stateful: one instance per plant, reset at each episode start).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray


def check_tau(tau: Any, where: str = "error_integral") -> float:
    """``tau`` (the leak's time constant, or the control period) as a float if it is a finite number of seconds
    > 0, else a ValueError naming ``where`` and the value."""
    if isinstance(tau, bool) or not isinstance(tau, (int, float)) or not math.isfinite(tau) or tau <= 0:
        raise ValueError(f"{where} must be a finite number of seconds > 0, got {tau!r}")
    return float(tau)


class ErrorIntegral:
    """The leaky error integral of the module docstring, appended to observations.

    Args:
        tau: the leak's time constant τ [s] (> 0).
        dt: the control period Δt [s] (> 0).
        q, q_ref: where the joint positions and their reference lie in the observation (``[start, stop]``,
            as ``obs_layout`` records them), of equal length.
    """

    def __init__(self, tau: float, dt: float, q: Sequence[int], q_ref: Sequence[int]) -> None:
        self.tau = check_tau(tau)
        self.dt = check_tau(dt, "control_dt")
        self.q, self.q_ref = slice(*map(int, q)), slice(*map(int, q_ref))
        n, n_ref = self.q.stop - self.q.start, self.q_ref.stop - self.q_ref.start
        if n <= 0 or n != n_ref:
            raise ValueError(f"error_integral needs q and q_ref of equal length > 0, got q={q}, q_ref={q_ref}")
        self.n = n
        self.decay = math.exp(-self.dt / self.tau)
        self.z: NDArray[np.float64] | None = None

    @classmethod
    def from_layout(cls, tau: float, dt: Any, layout: Mapping[str, Sequence[int]] | None) -> ErrorIntegral:
        """From an ``obs_layout`` (key → ``[start, stop]``); it must have ``q`` and ``q_ref``."""
        if not layout or "q" not in layout or "q_ref" not in layout:
            raise ValueError(f"error_integral needs an observation with 'q' and 'q_ref'; the env's layout is {layout}")
        if dt is None:
            raise ValueError("error_integral needs the env's control_dt; the env has none")
        return cls(tau, float(dt), layout["q"], layout["q_ref"])

    def reset(self) -> None:
        """Forget the integral (the next :meth:`augment` starts an episode)."""
        self.z = None

    def reset_rows(self, rows: NDArray[np.bool_]) -> None:
        """Restart the integral of the plants where ``rows`` (N,) is true (a batch's done envs)."""
        if self.z is not None:
            self.z[np.asarray(rows, bool)] = 0.0

    def next(self, z: NDArray[np.float64] | None, obs: NDArray[Any]) -> NDArray[np.float64]:
        """The integral after ``z`` (None: an episode start) and the observation ``obs``; updates nothing."""
        obs = np.asarray(obs, dtype=np.float64)
        z = np.zeros((*obs.shape[:-1], self.n)) if z is None else z
        return self.decay * z + self.dt * (obs[..., self.q_ref] - obs[..., self.q])

    @staticmethod
    def append(obs: NDArray[Any], z: NDArray[np.float64]) -> NDArray[np.float32]:
        """``obs`` with the integral ``z`` appended, ``(..., obs_dim + n)`` float32."""
        return np.concatenate([np.asarray(obs, np.float32), z.astype(np.float32)], axis=-1)

    def augment(self, obs: NDArray[Any]) -> NDArray[np.float32]:
        """Update the integral with ``obs`` (one plant ``(obs_dim,)`` or a batch ``(N, obs_dim)``) and return
        ``obs`` with it appended (:meth:`append`)."""
        self.z = self.next(self.z, obs)
        return self.append(obs, self.z)

    def space(self, space: gym.spaces.Space) -> gym.spaces.Box:
        """The observation space with the feature appended (unbounded entries)."""
        if not isinstance(space, gym.spaces.Box) or len(space.shape) != 1:
            raise ValueError(f"error_integral needs a flat Box observation space, got {space}")
        low = np.concatenate([space.low.astype(np.float32), np.full(self.n, -np.inf, np.float32)])
        high = np.concatenate([space.high.astype(np.float32), np.full(self.n, np.inf, np.float32)])
        return gym.spaces.Box(low, high, dtype=np.float32)


@functools.cache
def _vec_env_wrapper() -> type:
    """The ``VecErrorIntegral`` class (defined on first use: stable-baselines3 is imported only then)."""
    from stable_baselines3.common.vec_env import VecEnvWrapper

    class VecErrorIntegral(VecEnvWrapper):  # type: ignore[misc]
        """An SB3 VecEnv whose observations carry the :class:`ErrorIntegral` of each env (reset with its episode;
        a done env's ``terminal_observation`` gets the integral continued to it, its next first observation the
        new episode's)."""

        def __init__(self, venv: Any, feature: ErrorIntegral) -> None:
            self.feature = feature
            super().__init__(venv, observation_space=feature.space(venv.observation_space))

        def reset(self) -> NDArray[np.float32]:
            self.feature.reset()
            return self.feature.augment(self.venv.reset())

        def step_wait(self) -> Any:
            obs, rewards, dones, infos = self.venv.step_wait()
            dones = np.asarray(dones, bool)
            for i in np.flatnonzero(dones).tolist():
                term = infos[i].get("terminal_observation")
                if term is not None and self.feature.z is not None:
                    z = self.feature.next(self.feature.z[i], term)
                    infos[i]["terminal_observation"] = self.feature.append(term, z)
            self.feature.reset_rows(dones)
            return self.feature.augment(obs), rewards, dones, infos

    return VecErrorIntegral


def vec_error_integral(venv: Any, tau: float, dt: Any, layout: Mapping[str, Sequence[int]] | None) -> Any:
    """``venv`` (an SB3 VecEnv) wrapped by ``VecErrorIntegral`` with the leak ``tau`` [s]."""
    return _vec_env_wrapper()(venv, ErrorIntegral.from_layout(tau, dt, layout))

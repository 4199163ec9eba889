"""The :class:`SB3Policy` adapter: a saved SB3 model folder as a deterministic Policy in physical units.

Re-exported by :mod:`baselines.rl`. The model folder it reads (written by :func:`baselines.rl.train`)
is :mod:`baselines.rl.folder`; :meth:`SB3Policy.load` checks the recorded SHA-256 of ``model.zip``
and ``vecnormalize.pkl`` before unpickling anything, so a file swapped in from another model
folder is refused.
"""

from __future__ import annotations

import pickle
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from baselines.rl.config import OFF_POLICY, algo_class, as_box
from baselines.rl.features import ErrorIntegral
from baselines.rl.folder import check_file_hashes, read_metadata
from fuzzy_envs.validation import finite_observation


class SB3Policy:
    """A saved SB3 model as a deterministic :class:`~fuzzy_envs.policy.Policy` in physical units.

    ``predict`` appends the error integral (if trained with ``error_integral``, :mod:`baselines.rl.features`),
    normalises the observation with the saved VecNormalize statistics (if any),
    stacks frames (if trained with ``frame_stack``), asks the model for its deterministic action
    in [-1, 1] and undoes ``RescaleAction``: u = low + (a + 1)(high − low)/2 [V or N·m].
    """

    def __init__(self, model: Any, metadata: Mapping[str, Any], obs_normalizer: Any = None,
                 goal_keys: tuple[NDArray[np.int64], slice, slice] | None = None) -> None:
        self.model, self.metadata, self.normalizer = model, dict(metadata), obs_normalizer
        low, high = metadata.get("physical_action_low"), metadata.get("physical_action_high")
        self.low = None if low is None else np.asarray(low, float)
        self.high = None if high is None else np.asarray(high, float)
        self.n_stack = int(metadata.get("frame_stack") or 0)
        self._stack: NDArray[np.float64] | None = None
        tau = metadata.get("error_integral")
        #: the error integral the model was trained with (None: none)
        self.integral = None if tau is None else ErrorIntegral.from_layout(
            tau, metadata.get("control_dt"), metadata.get("obs_layout"))
        #: for a goal-conditioned model on the flat reach env: (observation, achieved, desired goal) indices
        self.goal_keys = goal_keys

    @classmethod
    def load(cls, path: str | Path, env: gym.Env, residual: bool = False) -> SB3Policy:
        """Load the model folder ``path`` for ``env``; refuse another env id, observation layout,
        control period or action bounds (``ValueError``), a corrupt model or a ``model.zip`` /
        ``vecnormalize.pkl`` whose SHA-256 differs from the metadata's ``file_sha256`` (``ValueError``)."""
        folder, meta = read_metadata(path)
        spec_id = getattr(getattr(env, "spec", None), "id", None) or getattr(env.unwrapped.spec, "id", None)
        if spec_id is not None and spec_id != meta["env_id"]:
            raise ValueError(f"{folder}: trained on {meta['env_id']}, refusing env {spec_id}")
        base = env.unwrapped
        layout = getattr(base, "obs_layout", None)
        layout = None if layout is None else {k: [s.start, s.stop] for k, s in layout.items()}
        goal_keys = None
        if layout != meta["obs_layout"]:
            goal_keys = goal_from_flat(meta, base, layout)
            if goal_keys is None:
                raise ValueError(
                    f"{folder}: trained on observation layout {meta['obs_layout']}, env has {layout}"
                )
        dt = getattr(base, "control_dt", None)
        if meta.get("control_dt") is not None and dt is not None and abs(dt - meta["control_dt"]) > 1e-12:
            raise ValueError(
                f"{folder}: trained at control_dt={meta['control_dt']} s, env has {dt} s "
                f"(make the env with env_kwargs {meta.get('env_kwargs')})"
            )
        if not np.allclose(as_box(base.action_space).high, meta["env_action_high"]):
            raise ValueError(
                f"{folder}: trained for action bounds {meta['env_action_high']}, "
                f"env has {as_box(base.action_space).high.tolist()}"
            )
        if bool(meta.get("residual")) != residual:
            kind = (
                "a residual model (use baselines.rl.ResidualPolicy)"
                if meta.get("residual")
                else "not a residual model (use SB3Policy)"
            )
            raise ValueError(f"{folder}: {kind}")
        check_file_hashes(folder, meta)  # before SB3/pickle read anything from the files
        custom: dict[str, Any] = {}
        if meta["algo"] in OFF_POLICY:  # inference only: no replay memory, no HER (it needs an env)
            from stable_baselines3.common.buffers import DictReplayBuffer, ReplayBuffer

            buffer = DictReplayBuffer if meta.get("her") or meta.get("goal_conditioned") else ReplayBuffer
            custom = {"buffer_size": 1, "replay_buffer_class": buffer, "replay_buffer_kwargs": {}}
        try:
            model = algo_class(meta["algo"]).load(folder / "model.zip", device="cpu", custom_objects=custom)
        except Exception as exc:
            raise ValueError(
                f"{folder / 'model.zip'}: corrupt or unreadable SB3 model ({type(exc).__name__}: {exc})"
            ) from exc
        normalizer = None
        if meta.get("normalize"):
            try:
                with open(folder / "vecnormalize.pkl", "rb") as fh:
                    normalizer = pickle.load(fh)  # our own file, as VecNormalize.load does
            except Exception as exc:
                raise ValueError(f"{folder / 'vecnormalize.pkl'}: missing or corrupt ({exc})") from exc
        return cls(model, meta, normalizer, goal_keys)

    @classmethod
    def from_env(cls, env: gym.Env, path: str | Path | None = None, **overrides: Any) -> SB3Policy:
        """``SB3Policy.load(path, env)``; ``path`` (a model folder) is required."""
        if path is None:
            raise ValueError("SB3Policy.from_env needs path=<model folder>")
        if overrides:
            raise TypeError(f"unknown argument(s) {sorted(overrides)}; allowed: path")
        return cls.load(path, env)

    @property
    def stateful(self) -> bool:
        """True with frame stacking or the error integral (both are per plant); otherwise one instance takes an
        ``(N, obs_dim)`` batch of N plants (``evaluate(..., backend="batched")``)."""
        return self.n_stack > 1 or self.integral is not None

    def reset(self) -> None:
        self._stack = None
        if self.integral is not None:
            self.integral.reset()

    def _stacked(self, obs: NDArray[np.float64]) -> NDArray[np.float64]:
        if self.n_stack <= 1:
            return obs
        if self._stack is None:  # VecFrameStack: zeros, newest frame last
            self._stack = np.zeros((*obs.shape[:-1], obs.shape[-1] * self.n_stack))
        d = obs.shape[-1]
        self._stack = np.concatenate([self._stack[..., d:], obs], axis=-1)
        return self._stack

    def predict(
        self, observation: Any, state: Any = None, episode_start: Any = None, deterministic: bool = True
    ) -> tuple[NDArray[np.float32], Any]:
        if self.goal_keys is not None and not isinstance(observation, Mapping):
            flat = finite_observation(observation, "SB3Policy")
            rest, achieved, desired = self.goal_keys
            observation = {"observation": flat[..., rest], "achieved_goal": flat[..., achieved],
                           "desired_goal": flat[..., desired]}
        if isinstance(observation, Mapping):
            for key, value in observation.items():
                finite_observation(value, f"SB3Policy (observation[{key!r}])")
            obs: Any = {k: np.asarray(v, np.float32) for k, v in observation.items()}
        else:
            obs = finite_observation(observation, "SB3Policy").astype(np.float32)
            if self.integral is not None:
                obs = self.integral.augment(obs)
        if self.normalizer is not None:
            obs = self.normalizer.normalize_obs(obs)
        if not isinstance(obs, Mapping):
            obs = self._stacked(np.asarray(obs, float)).astype(np.float32)
        action, _ = self.model.predict(obs, deterministic=True)
        a = np.asarray(action, float)
        if self.low is not None and self.high is not None:  # undo RescaleAction
            a = self.low + (np.clip(a, -1.0, 1.0) + 1.0) * 0.5 * (self.high - self.low)
        return a.astype(np.float32), None


def goal_from_flat(
    meta: Mapping[str, Any], env: Any, layout: Mapping[str, list[int]] | None
) -> tuple[NDArray[np.int64], slice, slice] | None:
    """Where a goal-conditioned model's ``Dict`` observation lies in a flat reach observation, or None.

    A model trained on ``gym.make(<arm>Reach-v0, goal_conditioned=True)`` (``observation`` = the flat
    layout's ``q, qd, ee_pos``; ``achieved_goal`` = ``ee_pos``; ``desired_goal`` = the target) acts on the plain
    reach env, whose ``ee_ref`` is that target (constant over a reach episode), so both score on the same env
    by the same evaluation code. None unless the model is goal-conditioned, ``env`` is a reach task and every
    key of the model's layout sits at the same place in ``layout``.
    """
    trained = meta.get("obs_layout") or {}
    if not meta.get("goal_conditioned") or layout is None or getattr(env, "task", None) != "reach":
        return None
    if "ee_ref" not in layout or "ee_pos" not in trained or any(layout.get(k) != v for k, v in trained.items()):
        return None
    rest = np.concatenate([np.arange(*trained[k]) for k in sorted(trained, key=lambda k: trained[k][0])])
    return rest, slice(*trained["ee_pos"]), slice(*layout["ee_ref"])

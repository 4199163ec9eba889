"""Residual reinforcement learning on top of any base controller (Johannink et al. 2019,
"Residual Reinforcement Learning for Robot Control", ICRA; Silver et al. 2018, "Residual Policy
Learning"): the applied input is the base policy's plus a bounded learned correction,

    u = π_base(o) + δ,    |δ_i| ≤ f_i · u_half,i,    u_half = (u_max − u_min)/2,

so with δ = 0 the closed loop *is* the base controller, and a learner can only move the input
by a fraction ``f`` of the actuator range (default f = 0.2: ±2 V on the ±10 V planar2 motors,
±30/±3 N·m on direct_drive2) — enough to cancel an unmodelled payload or friction without being
able to destabilise the loop with full-range exploratory inputs. The env still clips the sum to
its actuator limits.

A **correction cost** ``c ≥ 0`` (default 0: the env's reward as it is) subtracts
``c · mean_i((δ_i / bound_i)²)`` from each step's reward: the learner pays for every correction, so a correction
has to earn its price in tracking (over CTC, c = 0.2 did not keep the residual from correcting an absent payload;
with the error integral in the observation, :mod:`baselines.rl.features`, c = 1 / 5 / 20 trade the gain at the payload
for the loss without it, the loss reaching zero on one training seed of three at c = 20; with c = 5 and 90 % of the
training episodes nominal, the batched env's ``nominal_fraction``, it is better than CTC in every benchmark
condition: ``hyperparams/residual_ppo_batched.yml``). It changes the training reward only; the deployed
:class:`ResidualPolicy` is the same ``π_base + δ``.

A **dead zone** ``d ∈ [0, 1)`` (default 0: none) maps the learner's correction ``a`` to the applied one,

    δ_i = sign(a_i) · max(|a_i| − d · bound_i, 0) / (1 − d),

so every |a_i| ≤ d · bound_i applies exactly zero — the base itself, with no round-off of a near-zero
correction — and the full bound is still reached (|a_i| = bound_i → |δ_i| = bound_i). A residual over an
exact-model base (CTC) can then *be* its base where the model is right instead of a small correction from
it. The cost prices the applied δ; training wrappers and the deployed :class:`ResidualPolicy` apply the same
map (recorded in the metadata as ``residual.deadzone``).

* :class:`ResidualAction` — the gymnasium wrapper used for training. Its action space is the
  correction ``Box(−f·u_half, +f·u_half)`` in physical units (put ``RescaleAction(−1, 1)``
  on top, as for any env here).
* :class:`ResidualVectorAction` — the same for a gymnasium ``VectorEnv`` (the batched envs of
  :mod:`fuzzy_envs.vector`, training backend ``batched``): one base instance for the whole
  ``(N, obs_dim)`` batch if the base is stateless, else one instance per env, each reset when its
  own env's episode ends (or, for a stateful base with a ``batch(N)`` method (the SOFC's, the AFC's), one
  object holding the N per-env states as arrays).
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
from gymnasium.vector import AutoresetMode, VectorEnv, VectorWrapper
from gymnasium.vector.utils import batch_space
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


def _cost(cost: float) -> float:
    if isinstance(cost, bool) or not isinstance(cost, (int, float, np.floating)) or not np.isfinite(cost) \
            or cost < 0:
        raise ValueError(f"correction cost must be a finite number >= 0 (reward per step at the full bound), "
                         f"got {cost!r}")
    return float(cost)


def _deadzone(deadzone: float) -> float:
    if isinstance(deadzone, bool) or not isinstance(deadzone, (int, float, np.floating)) \
            or not 0.0 <= float(deadzone) < 1.0:
        raise ValueError(f"correction dead zone must be a number in [0, 1) (of the correction bound), got {deadzone!r}")
    return float(deadzone)


def gate(delta: NDArray[np.float64], bound: NDArray[np.float64], deadzone: float) -> NDArray[np.float64]:
    """The applied correction [physical units] for the learner's ``delta`` (clipped to ±``bound``) under the
    dead zone ``deadzone`` (module docstring); ``deadzone = 0`` returns ``delta`` itself."""
    if deadzone == 0.0:
        return delta
    magnitude = np.maximum(np.abs(delta) - deadzone * bound, 0.0) / (1.0 - deadzone)
    return np.sign(delta) * np.minimum(magnitude, bound)  # the bound exactly, not a rounding beyond it


def _penalty(delta: NDArray[np.float64], bound: NDArray[np.float64], cost: float) -> NDArray[np.float64]:
    """``cost · mean_i((δ_i / bound_i)²)`` over the last axis (module docstring)."""
    return cost * np.mean((delta / bound) ** 2, axis=-1)


def correction_space(
    space: gym.Space, fraction: float | Sequence[float], who: str
) -> tuple[NDArray[np.float64], NDArray[np.float64], gym.spaces.Box]:
    """(fraction per joint, bound per joint [physical units], the correction ``Box(−bound, bound)``) for an
    env's action ``space``: ``bound = fraction · (high − low) / 2``. A space that is not a Box with finite
    bounds is refused (``TypeError`` naming ``who``)."""
    if not isinstance(space, gym.spaces.Box) or not (np.all(np.isfinite(space.low))
                                                     and np.all(np.isfinite(space.high))):
        raise TypeError(f"{who} needs a bounded Box action space, got {space}")
    frac = _fraction(fraction, space.shape[0])
    bound = frac * (space.high.astype(float) - space.low.astype(float)) / 2.0
    return frac, bound, gym.spaces.Box(-bound.astype(np.float32), bound.astype(np.float32), dtype=np.float32)


class ResidualAction(gym.Wrapper):
    """Apply ``base(obs) + δ``; δ ∈ ``Box(−f·u_half, f·u_half)`` in the env's physical unit (V or N·m).

    ``info`` gains ``base_action`` and ``residual_action`` (the applied correction, after the ``deadzone``)
    [physical units] and, with a ``cost`` > 0 (module docstring), ``correction_cost`` (what was subtracted from
    the reward). The base policy is reset at every ``reset`` and reads the raw (unnormalised) observation.
    """

    def __init__(
        self, env: gym.Env, base_policy: BaseLike, fraction: float | Sequence[float] = DEFAULT_FRACTION,
        cost: float = 0.0, deadzone: float = 0.0,
    ):
        super().__init__(env)
        self.cost = _cost(cost)
        self.deadzone = _deadzone(deadzone)
        self.fraction, self.bound, self.action_space = correction_space(env.action_space, fraction, "ResidualAction")
        self.base = resolve_base(base_policy, env)
        self.base_name = base_policy if isinstance(base_policy, str) else policy_name(self.base)
        self._obs: Any = None

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        self.base.reset()
        self._obs = obs
        return obs, info

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        delta = np.clip(np.asarray(action, dtype=float).reshape(self.bound.shape), -self.bound, self.bound)
        delta = gate(delta, self.bound, self.deadzone)
        u_base, _ = self.base.predict(self._obs, deterministic=True)
        u = (np.asarray(u_base, dtype=float).reshape(delta.shape) + delta).astype(np.float32)
        obs, reward, terminated, truncated, info = self.env.step(u)
        info["base_action"] = np.asarray(u_base, dtype=float)
        info["residual_action"] = delta
        self._obs = obs
        if self.cost:
            penalty = float(_penalty(delta, self.bound, self.cost))
            info["correction_cost"] = penalty
            reward = float(reward) - penalty
        return obs, float(reward), terminated, truncated, info


class ResidualVectorAction(VectorWrapper):
    """:class:`ResidualAction` for a vector env of N plants: apply ``clip(base(obs_i) + δ_i, u_min, u_max)``
    with δ_i ∈ ``Box(−f·u_half, f·u_half)`` [the env's physical unit, V or N·m] per env.

    The base reads the raw observation of the wrapped env (so put this wrapper below any observation
    normalisation and below the ``[−1, 1]`` rescale of the correction). A stateless base (one that declares
    ``stateful = False``: PD, CTC, LyapunovFuzzyPD) is one instance fed the ``(N, obs_dim)`` batch; any other
    base (AFC, SOFC, ...) is one instance per env, built by the factory on ``single_env`` — a single env of the
    same id and kwargs (``from_env`` reads its layout and bounds) — and reset when that env's episode ends.
    A stateful base whose instance has ``batch(N)`` (``agents.SelfOrganizingFuzzy``,
    ``agents.AdaptiveFuzzyCTC``) drives the N plants as one
    batch object instead (``predict`` on ``(N, obs_dim)``, ``reset(envs)``): the same law row by row, without a
    Python loop over the envs (:attr:`batch`; :attr:`bases` then holds the one instance it copied).

    The wrapped env must autoreset in the same step (``AutoresetMode.SAME_STEP``, what
    :class:`fuzzy_envs.vector.sb3.SB3VecEnv` needs): the observation returned at a done step is the next
    episode's first, so the base of that env is reset before it acts on it. ``reset(options={"reset_mask": m})``
    resets the bases of the envs in ``m`` only, any other reset all of them.

    ``info`` gains ``base_action`` and ``residual_action`` ((N, n) [physical units], the applied correction, with
    all-true ``_`` masks) and, with a ``cost`` > 0 (module docstring), ``correction_cost`` ((N,), subtracted from
    the rewards).

    Args:
        env: the vector env (Box action space with finite bounds, ``SAME_STEP`` autoreset).
        base_policy: a Policy, a factory ``env -> Policy`` or a dotted class name (:func:`resolve_base`);
            a stateful Policy *instance* cannot drive N > 1 plants and is refused.
        fraction: the correction bound, a fraction in (0, 1] of the half actuator range (per joint or one).
        single_env: the single env the factory builds the bases on (required unless ``base_policy`` is a Policy).
        cost: the correction cost ``c`` (module docstring); 0 leaves the rewards as they are.
        deadzone: the correction's dead zone ``d`` in [0, 1) of the bound (module docstring); 0: none.
    """

    def __init__(
        self,
        env: VectorEnv,
        base_policy: BaseLike,
        fraction: float | Sequence[float] = DEFAULT_FRACTION,
        single_env: gym.Env | None = None,
        cost: float = 0.0,
        deadzone: float = 0.0,
    ) -> None:
        super().__init__(env)
        self.cost = _cost(cost)
        self.deadzone = _deadzone(deadzone)
        mode = env.metadata.get("autoreset_mode")
        if mode != AutoresetMode.SAME_STEP:
            raise ValueError(
                f"ResidualVectorAction needs a vector env with AutoresetMode.SAME_STEP (the base of an env is reset "
                f"when its episode ends, before it acts on the next episode's first observation), got {mode!r}"
            )
        space = env.single_action_space
        self.fraction, self.bound, correction = correction_space(space, fraction, "ResidualVectorAction")
        is_policy = hasattr(base_policy, "predict") and hasattr(base_policy, "reset")
        if single_env is None and not is_policy:
            raise ValueError("ResidualVectorAction needs single_env to build the base policy from a factory or name")
        n_envs, n = self.num_envs, space.shape[0]
        first = resolve_base(base_policy, single_env)  # type: ignore[arg-type]
        self.shared = getattr(first, "stateful", True) is False
        if not self.shared and n_envs > 1 and is_policy:
            raise ValueError(
                f"ResidualVectorAction: the base {type(first).__name__} is stateful (or does not declare "
                "stateful = False), so one instance cannot drive N plants; pass a factory env -> Policy "
                "(e.g. Cls.from_env) or a dotted class name"
            )
        #: the N per-env states of a stateful base as one batch object (``None``: per-env instances or shared)
        self.batch: Any = None
        if not self.shared and n_envs > 1 and callable(getattr(first, "batch", None)):
            self.batch = first.batch(n_envs)  # type: ignore[attr-defined]
        #: the base policies: one (stateless, shared by the batch) or one per env
        self.bases: list[Policy] = (
            [first] if self.shared or self.batch is not None
            else [first, *(resolve_base(base_policy, single_env) for _ in range(n_envs - 1))]  # type: ignore[arg-type]
        )  # fmt: skip
        self.low, self.high = space.low.astype(float), space.high.astype(float)
        self.single_action_space = correction
        self.action_space = batch_space(correction, n_envs)
        self.base_name = base_policy if isinstance(base_policy, str) else policy_name(first)
        self._n = n
        self._all = np.ones(n_envs, dtype=bool)
        self._all.flags.writeable = False
        self._obs: Any = None

    def reset(
        self, *, seed: int | list[int] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Any, dict[str, Any]]:
        obs, info = self.env.reset(seed=seed, options=options)
        mask = None if not options or options.get("reset_mask") is None else np.asarray(options["reset_mask"], bool)
        self._reset_bases(np.flatnonzero(self._all if mask is None else mask))
        self._obs = np.array(obs, copy=True)
        return obs, info

    def _reset_bases(self, envs: NDArray[np.intp]) -> None:
        if envs.size == 0:
            return
        if self.shared:
            self.bases[0].reset()  # stateless: a no-op, kept for a shared base of a single env
        elif self.batch is not None:
            self.batch.reset(envs)
        else:
            for i in envs.tolist():
                self.bases[i].reset()

    def base_actions(self, obs: NDArray[Any]) -> NDArray[np.float64]:
        """The bases' actions (N, n) [physical units] for the raw batched observation ``obs`` (N, obs_dim)."""
        if self.shared or self.batch is not None:
            u, _ = (self.bases[0] if self.shared else self.batch).predict(obs, deterministic=True)
            return np.asarray(u, dtype=float).reshape(self.num_envs, self._n)
        out = np.empty((self.num_envs, self._n))
        for i, base in enumerate(self.bases):
            u, _ = base.predict(obs[i], deterministic=True)
            out[i] = np.asarray(u, dtype=float).reshape(-1)
        return out

    def step(self, actions: Any) -> tuple[Any, Any, Any, Any, dict[str, Any]]:
        if self._obs is None:
            raise RuntimeError("ResidualVectorAction: reset() must come before step()")
        delta = np.clip(np.asarray(actions, dtype=float).reshape(self.num_envs, self._n), -self.bound, self.bound)
        delta = gate(delta, self.bound, self.deadzone)
        u_base = self.base_actions(self._obs)
        u = np.clip(u_base + delta, self.low, self.high).astype(np.float32)
        obs, reward, terminated, truncated, info = self.env.step(u)
        # SAME_STEP: a done env's observation is already its next episode's first
        self._reset_bases(np.flatnonzero(np.logical_or(terminated, truncated)))
        self._obs = np.array(obs, copy=True)
        info = {**info, "base_action": u_base, "_base_action": self._all,
                "residual_action": delta, "_residual_action": self._all}  # fmt: skip
        if self.cost:
            penalty = _penalty(delta, self.bound, self.cost)
            info["correction_cost"], info["_correction_cost"] = penalty, self._all
            reward = np.asarray(reward) - penalty.astype(np.asarray(reward).dtype)
        return obs, reward, terminated, truncated, info


class ResidualPolicy:
    """Base policy + trained SB3 correction, a deterministic Policy in physical units.

    ``predict`` returns clip(π_base(o) + δ(o), u_min, u_max) — the input the training wrapper
    applied (the env clips the same sum), δ after the training's dead zone (``deadzone`` of ``bound``, module
    docstring). Build with :meth:`load` / :meth:`from_env`.
    """

    def __init__(self, base: Policy, correction: SB3Policy, action_low: Any, action_high: Any,
                 bound: Any = None, deadzone: float = 0.0) -> None:
        self.base, self.correction = base, correction
        self.low, self.high = np.asarray(action_low, float), np.asarray(action_high, float)
        self.deadzone = _deadzone(deadzone)
        if self.deadzone and bound is None:
            raise ValueError("ResidualPolicy: a dead zone needs the correction bound [physical units]")
        self.bound = None if bound is None else np.asarray(bound, float)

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
        bound = correction_space(space, meta["fraction"], "ResidualPolicy")[1]
        return cls(base_policy, correction, space.low, space.high, bound, float(meta.get("deadzone", 0.0)))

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

    @property
    def stateful(self) -> bool:
        """False only if base and correction both declare ``stateful = False``: then one instance takes an
        ``(N, obs_dim)`` batch of N plants (``evaluate(..., backend="batched")``); otherwise build one per plant."""
        parts = (self.base, self.correction)
        return not all(getattr(part, "stateful", True) is False for part in parts)

    def reset(self) -> None:
        self.base.reset()
        self.correction.reset()

    def parts(self, observation: Any) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The base's input and the applied correction (after the dead zone) [physical units] for one step —
        what :meth:`predict` sums and clips (a stateful base advances by one step)."""
        u_base, _ = self.base.predict(observation, deterministic=True)
        delta, _ = self.correction.predict(observation, deterministic=True)
        delta = np.asarray(delta, float)
        if self.deadzone:
            delta = gate(np.clip(delta, -self.bound, self.bound), self.bound, self.deadzone)  # type: ignore[arg-type]
        return np.asarray(u_base, float), delta

    def predict(
        self, observation: Any, state: Any = None, episode_start: Any = None, deterministic: bool = True
    ) -> tuple[NDArray[np.float32], Any]:
        u_base, delta = self.parts(observation)
        return np.clip(u_base + delta, self.low, self.high).astype(np.float32), None

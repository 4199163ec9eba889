"""One base for every controller of this project: the ``predict`` scaffolding, written once.

:class:`Controller` is a template method in the manner of stable-baselines3's ``BasePolicy.predict``:
``predict(observation, state=None, episode_start=None, deterministic=True) -> (action, state)`` (the
:class:`~fuzzy_envs.policy.Policy` signature) does, in this order,

1. **shape** — one observation ``(obs_dim,)`` → one action ``(n,)``, or a batch ``(N, obs_dim)`` →
   ``(N, n)``; ``obs_dim`` must be at least :attr:`Controller.obs_dim`, the extent of the
   ``obs_layout`` fields the controller reads. Anything else is a ``ValueError`` naming the shape.
   Lists and tuples are accepted (as SB3 does); an env's float32 array is read without a copy.
2. **finiteness** — a NaN or inf entry is a ``ValueError`` naming the entries
   (:func:`fuzzy_envs.validation.finite_observation`), before anything is computed or learned. One
   observation is checked by ``math.isfinite(sum(obs.tolist()))`` first — a sum of finite floats is
   finite unless it overflows, and then the full check decides — because that list is what scalar
   control laws read anyway (0.3 µs, against ~2 µs for ``np.isfinite`` on a 10-entry array).
3. **episode start** — a *stateful* controller (:attr:`Controller.stateful`: adaptive parameters,
   a learned rule table, filters) calls :meth:`reset` first when any entry of ``episode_start`` is
   true (SB3's convention). A stateful controller drives one plant, so it takes ``(obs_dim,)`` or
   ``(1, obs_dim)`` and refuses larger batches: the whole ``episode_start`` then refers to that one
   plant. A stateless controller has nothing to reset, so ``episode_start`` changes nothing and
   batches of any size are allowed.
4. **the control law** — the subclass's :meth:`Controller._act` for one observation (it gets the
   row and its entries as Python floats) and, optionally, :meth:`Controller._act_batch` for ``N``
   rows (default: ``_act`` row by row).
5. **the action** — clipped to [``action_low``, ``action_high``] if the controller has bounds,
   refused with a ``ValueError`` if it is not finite (the observation was: the law or the model
   overflowed), returned as a fresh :attr:`Controller.action_dtype` array; ``state`` is ``None``.

A subclass calls ``Controller.__init__`` with its ``obs_dim``, action size and bounds (after its own
argument checks) and writes the control law; it keeps ``reset`` for whatever state it has.
"""

from __future__ import annotations

import math
import sys
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzy_envs.validation import all_finite, finite_observation

Array = NDArray[np.float64]

__all__ = ["Controller", "any_true"]


def any_true(flag: Any) -> bool:
    """Whether any entry of an SB3 ``episode_start`` (a bool, an array or a sequence of bools) is true.

    A one-entry array (what :func:`fuzzy_envs.evaluation.rollout` passes every step) is read
    without a numpy reduction: ``np.any`` costs ~2.5 µs, ``bool`` of a size-1 array 0.02 µs.
    """
    if type(flag) is bool:
        return flag
    if type(flag) is np.ndarray and flag.size == 1:
        return bool(flag)
    return bool(np.any(flag))


class Controller:
    """Base of a deterministic controller that is a :class:`~fuzzy_envs.policy.Policy` (module docstring).

    Args:
        obs_dim: the least observation length the controller reads [entries] (the largest ``stop``
            of its ``obs_layout`` fields); ``None`` — built without an observation contract (e.g.
            an IK method used through its own ``step``): ``predict`` then refuses every call.
        n_actions: the action size n.
        action_low, action_high: bounds the action is clipped to [the env's action unit: N·m, V or
            rad], a scalar or ``n_actions`` values each; ``None`` on both sides: no clipping (one
            side ``None``: unbounded on that side).
    """

    #: Whether the controller carries state across ``predict`` calls (then: one plant, resets on
    #: episode_start); stateless controllers have a no-op :meth:`reset`.
    stateful: ClassVar[bool] = False
    #: dtype of the returned action.
    action_dtype: ClassVar[type[np.floating[Any]]] = np.float32
    #: What a non-finite action after a finite observation points to, for the error message.
    overflow_hint: ClassVar[str] = (
        "the control law or the model overflowed (observation far outside the robot's range?)"
    )

    def __init__(
        self,
        obs_dim: int | None,
        n_actions: int,
        action_low: ArrayLike | None = None,
        action_high: ArrayLike | None = None,
    ) -> None:
        if obs_dim is not None and (isinstance(obs_dim, bool) or not isinstance(obs_dim, int) or obs_dim < 1):
            raise ValueError(f"obs_dim must be an integer >= 1 or None, got {obs_dim!r}")
        if isinstance(n_actions, bool) or not isinstance(n_actions, int) or n_actions < 1:
            raise ValueError(f"n_actions must be an integer >= 1, got {n_actions!r}")
        self.obs_dim = obs_dim
        self._min_dim = sys.maxsize if obs_dim is None else obs_dim  # None: every call takes the checking path
        self.n_actions = n_actions
        self.action_low = self._bound("action_low", action_low)
        self.action_high = self._bound("action_high", action_high)
        if action_low is None and action_high is None:
            self._clip: list[tuple[float, float]] | None = None
        else:
            lo, hi = self._bound_values(self.action_low, -math.inf), self._bound_values(self.action_high, math.inf)
            if any(a > b for a, b in zip(lo, hi, strict=True)):
                raise ValueError(f"action_low={lo} must be <= action_high={hi}")
            self._clip = list(zip(lo, hi, strict=True))
        # the bounds as arrays with ±inf for an open side, for numpy's clip (same values as None there)
        self._clip_low = np.full(n_actions, -math.inf) if self.action_low is None else self.action_low
        self._clip_high = np.full(n_actions, math.inf) if self.action_high is None else self.action_high
        self._finite_clip = self._clip is not None and all(map(math.isfinite, (b for pair in self._clip for b in pair)))
        self._clip_rows = tuple((i, lo, hi) for i, (lo, hi) in enumerate(self._clip or ()))
        self._who = f"{type(self).__name__}.predict"
        # per-instance copies for the hot path: np.array(out, dtype) with a dtype instance is ~0.04 µs
        # faster than with the scalar type, an instance attribute ~0.01 µs faster than a class one
        self._dtype = np.dtype(self.action_dtype)
        self._stateful = self.stateful

    def _bound(self, name: str, value: ArrayLike | None) -> Array | None:
        if value is None:
            return None
        arr = np.asarray(value, dtype=np.float64)
        if arr.ndim == 0:
            arr = np.full(self.n_actions, float(arr))
        if arr.shape != (self.n_actions,) or np.any(np.isnan(arr)):
            raise ValueError(f"{name} must be a number or {self.n_actions} numbers (not NaN), got {value!r}")
        return arr

    def _bound_values(self, arr: Array | None, default: float) -> list[float]:
        return [default] * self.n_actions if arr is None else arr.tolist()

    # ------------------------------------------------------------------ what a subclass writes
    def _act(self, obs: NDArray[Any], values: list[float]) -> list[float] | Array:
        """The control law for one finite observation: ``obs`` the ``(obs_dim,)`` array as given
        (float32 from an env: read fields through :func:`fuzzy_envs.policy.observation_fields`,
        which converts to float64), ``values`` the same entries as Python floats. Returns the
        ``n`` unclipped actions: a new list of floats (the base clips it in place) or a 1-D array."""
        raise NotImplementedError

    def _act_batch(self, obs: Array) -> ArrayLike:
        """The control law for ``N`` finite observations ``(N, obs_dim)`` (float64) → ``(N, n)``
        unclipped; only stateless controllers get batches. Default: :meth:`_act` row by row."""
        return np.array([np.asarray(self._act(row, row.tolist()), dtype=np.float64) for row in obs])

    def reset(self) -> None:
        """Start of an episode; stateless controllers have nothing to reset."""

    # ------------------------------------------------------------------ the scaffolding
    def predict(
        self,
        observation: Any,
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> tuple[NDArray[Any], None]:
        """Action(s) in the env's physical units for one observation ``(obs_dim,)`` or a batch
        ``(N, obs_dim)`` (``(1, obs_dim)`` at most for a stateful controller); see the module
        docstring for the checks. ``state`` and ``deterministic`` are accepted for the SB3
        signature (every controller here is deterministic and has no recurrent state)."""
        obs = observation if type(observation) is np.ndarray else np.asarray(observation, dtype=np.float64)
        if obs.ndim != 1 or obs.shape[0] < self._min_dim:
            return self._predict_rows(obs, episode_start), None
        values = obs.tolist()
        if not math.isfinite(sum(values)):
            finite_observation(obs, self._who)  # raises, naming the entries (unless the sum only overflowed)
        if episode_start is not None and self._stateful and any_true(episode_start):
            self.reset()
        out = self._act(obs, values)
        # The action, clipped in Python and in place: on a few entries two comparisons each cost less
        # than numpy's call overhead or a comprehension's frame (this path is ~1 µs in all for the
        # fuzzy PD). Finite bounds clip ±inf, so only a NaN survives them, and the chained comparison
        # catches it; without finite bounds a sum decides.
        if type(out) is not list:
            out = np.asarray(out).tolist()
        if self._finite_clip:
            for i, lo, hi in self._clip_rows:
                x = out[i]
                if not lo <= x <= hi:  # outside the bounds, or NaN
                    if x < lo:
                        out[i] = lo
                    elif x > hi:
                        out[i] = hi
                    else:
                        self._refuse_action(out)
        else:
            if self._clip is not None:
                out = [lo if x < lo else hi if x > hi else x for x, (lo, hi) in zip(out, self._clip)]
            if not math.isfinite(sum(out)) and not all(map(math.isfinite, out)):
                self._refuse_action(out)
        return np.array(out, self._dtype), None

    def _predict_rows(self, obs: NDArray[Any], episode_start: Any) -> NDArray[Any]:
        """Everything but one well-shaped observation: the shape errors, ``(1, obs_dim)`` for a
        stateful controller, ``(N, obs_dim)`` batches for a stateless one."""
        if self.obs_dim is None:
            raise ValueError(
                f"{self._who} needs obs_layout (name → slice); build the policy with "
                f"{type(self).__name__}.from_env(env)"
            )
        if obs.ndim not in (1, 2) or obs.shape[-1] < self.obs_dim:
            rows = "1" if self._stateful else "N"
            raise ValueError(
                f"{self._who}: observation shape {obs.shape} not allowed; expected (obs_dim,) or ({rows}, obs_dim) "
                f"with obs_dim >= {self.obs_dim} (from obs_layout)"
            )
        arr = finite_observation(obs, self._who)
        if self._stateful:
            if arr.shape[0] != 1:
                raise ValueError(
                    f"{self._who}: observation batch of shape {arr.shape} not allowed: {type(self).__name__} is "
                    "stateful and drives one plant, so it takes one observation, (obs_dim,) or (1, obs_dim)"
                )
            return self.predict(arr[0], episode_start=episode_start)[0][None]
        u = self._act_batch(arr)
        if type(u) is not np.ndarray:
            u = np.asarray(u, dtype=np.float64)
        if self._clip is not None:
            u = u.clip(self._clip_low, self._clip_high)  # the method: same ufunc, ~0.9 µs less than np.clip
        if not all_finite(u):
            self._refuse_action(u.tolist())
        return u.astype(self._dtype)

    def clip_action(self, u: Array) -> Array:
        """``u`` [action unit] clipped to the bounds (unchanged without bounds), for a control law
        whose own bookkeeping needs the action that is actually applied."""
        return u if self._clip is None else u.clip(self._clip_low, self._clip_high)

    def _refuse_action(self, action: Any) -> None:
        raise ValueError(
            f"{self._who}: the action is not finite ({action}) although the observation is; {self.overflow_hint}"
        )

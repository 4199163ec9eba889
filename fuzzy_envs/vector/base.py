"""What every batched env of :mod:`fuzzy_envs.vector` shares: seeding like ``SyncVectorEnv``, reset options,
the two autoreset modes and gymnasium's vector info convention (an array per key with a ``_key`` mask).

A subclass implements four hooks — :meth:`BatchedArmEnv._reset_envs` (the single env's ``reset`` for a set of
envs, drawing from each env's own generator), :meth:`BatchedArmEnv._advance` (one control step of every env),
:meth:`BatchedArmEnv._observations` and :meth:`BatchedArmEnv._final_observation` — and the base orders them:
``reset(seed=s)`` seeds env i with s + i (a list gives one seed per env, ``None`` keeps the generators, random
entropy at the first reset); ``options["reset_mask"]`` resets only some envs. With
``AutoresetMode.NEXT_STEP`` the step after an episode ends resets that env, ignores its action and returns
the first observation with reward 0; with ``AutoresetMode.SAME_STEP`` the step that ends it resets it and
puts the last observation in ``info["final_obs"]`` and its info in ``info["final_info"]``. Either way the info
of a reset env holds the single env's reset info only (as ``SyncVectorEnv`` merges it).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from numpy.typing import NDArray

Array = NDArray[np.float64]


class BatchedArmEnv(VectorEnv):
    """Base of the batched envs (module docstring). Subclasses call :meth:`_init_batch` first."""

    #: reset options a subclass accepts besides ``reset_mask``
    reset_option_names: tuple[str, ...] = ()

    def _init_batch(self, num_envs: Any, autoreset_mode: AutoresetMode | str, render_fps: int) -> None:
        if not (isinstance(num_envs, int | np.integer) and not isinstance(num_envs, bool) and num_envs >= 1):
            raise ValueError(f"num_envs must be an integer >= 1, got {num_envs!r}")
        mode = AutoresetMode(autoreset_mode)
        if mode not in (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP):
            raise ValueError(f"autoreset_mode must be NEXT_STEP or SAME_STEP, got {mode}")
        self.num_envs = int(num_envs)
        self.metadata = {"autoreset_mode": mode, "render_modes": [], "render_fps": render_fps}
        self.render_mode = None
        self.autoreset_mode = mode
        self._rngs: list[np.random.Generator | None] = [None] * self.num_envs
        self._autoreset = np.zeros(self.num_envs, dtype=bool)
        self._all = np.ones(self.num_envs, dtype=bool)
        self._all.flags.writeable = False  # the shared "every env" mask of the info dict
        self._ready = False
        self.closed = False

    # --- hooks -----------------------------------------------------------------------------------------------
    def _reset_envs(self, idx: NDArray[np.intp], options: dict[str, Any] | None) -> dict[str, Any]:
        """Reset the envs ``idx`` (options: the validated reset options of this call, or ``None`` at an
        autoreset) and return their reset info as full (N, ...) arrays with ``_key`` masks."""
        raise NotImplementedError

    def _advance(
        self, actions: Any, stepping: NDArray[np.bool_] | None
    ) -> tuple[Array, NDArray[np.bool_], NDArray[np.bool_], dict[str, Any]]:
        """One step of every env (``stepping``: the envs that really step, ``None`` = all; the others are reset
        right after and must not draw from their generators): (reward, terminated, truncated, info)."""
        raise NotImplementedError

    def _observations(self) -> Any:
        """A copy of the current batched observation."""
        raise NotImplementedError

    def _final_observation(self, i: int) -> Any:
        """A copy of env ``i``'s current observation."""
        raise NotImplementedError

    def _actions(self, actions: Any, n: int, allowed: str) -> Array:
        """``actions`` as a float (num_envs, n) array: a (num_envs·n)-sized input is reshaped, anything else
        or a non-finite entry is a ``ValueError`` (``allowed`` says the bounds, for the message)."""
        n_envs = self.num_envs
        u = np.asarray(actions, dtype=float)
        if u.shape != (n_envs, n):
            u = u.reshape(n_envs, n) if u.size == n_envs * n else u
            if u.shape != (n_envs, n):
                raise ValueError(f"actions must have shape ({n_envs}, {n}), got {np.shape(actions)}")
        if not np.isfinite(u).all():
            raise ValueError(f"actions must be finite (allowed: {allowed})")
        return u

    def _check_options(self, options: dict[str, Any]) -> dict[str, Any]:
        """Validate this call's reset options (``reset_mask`` removed); the default accepts them as given."""
        return options

    def _reseed(self, i: int, seed: int | None) -> None:
        """Give env ``i`` the generator of ``seed`` (``None``: random entropy)."""
        self._rngs[i], _ = seeding.np_random(seed)

    # --- gymnasium API ---------------------------------------------------------------------------------------
    def _rng(self, i: int) -> np.random.Generator:
        if self._rngs[i] is None:
            self._reseed(i, None)
        rng = self._rngs[i]
        assert rng is not None
        return rng

    def reset(
        self, *, seed: int | Sequence[int | None] | None = None, options: Mapping[str, Any] | None = None
    ) -> tuple[Any, dict[str, Any]]:
        name = type(self).__name__
        if self.closed:
            raise RuntimeError(f"{name}: reset() after close(); make a new env")
        n_envs = self.num_envs
        opts = dict(options or {})
        mask = opts.pop("reset_mask", None)
        if mask is None:
            mask = np.ones(n_envs, dtype=bool)
        elif not (isinstance(mask, np.ndarray) and mask.dtype == np.bool_ and mask.shape == (n_envs,) and mask.any()):
            raise ValueError(f"options['reset_mask'] must be a bool array of shape ({n_envs},) with a True entry")
        unknown = sorted(set(opts) - set(self.reset_option_names))
        if unknown:
            allowed = [*self.reset_option_names, "reset_mask"]
            raise ValueError(f"{name}: unknown reset option(s) {unknown}; allowed: {allowed}")
        checked = self._check_options(opts)
        seeds = _seeds(seed, n_envs)
        idx = np.flatnonzero(mask)
        for i in idx.tolist():
            if seeds[i] is not None:
                self._reseed(i, seeds[i])
        info = self._reset_envs(idx, checked)
        self._autoreset = self._autoreset & ~mask
        self._ready = True
        return self._observations(), info

    def step(self, actions: Any) -> tuple[Any, Array, NDArray[np.bool_], NDArray[np.bool_], dict[str, Any]]:
        name = type(self).__name__
        if self.closed:
            raise RuntimeError(f"{name}: step() after close(); make a new env")
        if not self._ready:
            raise RuntimeError(f"{name}: call reset() before step()")
        next_step = self.autoreset_mode == AutoresetMode.NEXT_STEP
        resetting = self._autoreset if next_step and self._autoreset.any() else None
        reward, terminated, truncated, info = self._advance(actions, None if resetting is None else ~resetting)
        if resetting is not None:
            ridx = np.flatnonzero(resetting)
            reset_info = self._reset_envs(ridx, None)
            reward[ridx] = 0.0
            terminated[ridx] = truncated[ridx] = False
            info = _merge_reset(info, reset_info, resetting)
        done = terminated | truncated
        if not next_step and done.any():
            didx = np.flatnonzero(done)
            final_obs = np.full(self.num_envs, None, dtype=object)
            for i in didx.tolist():
                final_obs[i] = self._final_observation(i)
            final_info = _select(info, done)
            info = _merge_reset(info, self._reset_envs(didx, None), done)
            info["final_obs"], info["_final_obs"] = final_obs, done.copy()
            info["final_info"], info["_final_info"] = final_info, done.copy()
        elif next_step:
            self._autoreset = done
        return self._observations(), reward, terminated, truncated, info

    def close_extras(self, **kwargs: Any) -> None:
        self._ready = False


# --- the info convention -----------------------------------------------------------------------------------------
def _seeds(seed: Any, n_envs: int) -> list[int | None]:
    if seed is None:
        return [None] * n_envs
    if isinstance(seed, int | np.integer):
        return [int(seed) + i for i in range(n_envs)]
    seeds = list(seed)
    if len(seeds) != n_envs:
        raise ValueError(f"a list of seeds must have num_envs={n_envs} entries, got {len(seeds)}")
    return seeds


def env_mask(idx: NDArray[np.intp], n_envs: int) -> NDArray[np.bool_]:
    """A bool mask (N,) that is True at ``idx``."""
    m = np.zeros(n_envs, dtype=bool)
    m[idx] = True
    return m


def scatter_info(info: dict[str, Any], idx: NDArray[np.intp], n_envs: int) -> dict[str, Any]:
    """Per-env arrays of the envs ``idx`` (k, ...) as full (N, ...) arrays with ``_key`` masks."""
    out: dict[str, Any] = {}
    mask = env_mask(idx, n_envs)
    for key, value in info.items():
        value = np.asarray(value)
        full = np.zeros((n_envs, *value.shape[1:]), dtype=value.dtype)
        full[idx] = value
        out[key], out[f"_{key}"] = full, mask.copy()
    return out


def masked_info(info: dict[str, Any], every: NDArray[np.bool_]) -> dict[str, Any]:
    """``info`` with the all-True ``_key`` mask ``every`` (shared, read-only) for each key, nested dicts too."""
    out: dict[str, Any] = {}
    for key, value in info.items():
        out[key] = masked_info(value, every) if isinstance(value, dict) else value
        out[f"_{key}"] = every
    return out


def _select(info: dict[str, Any], mask: NDArray[np.bool_]) -> dict[str, Any]:
    """A copy of ``info`` whose masks are restricted to ``mask`` (the ``final_info`` of the ended envs)."""
    out: dict[str, Any] = {}
    for key, value in info.items():
        if key.startswith("_"):
            out[key] = value & mask
        elif isinstance(value, dict):
            out[key] = _select(value, mask)
        else:
            out[key] = value.copy()
    return out


def _merge_reset(info: dict[str, Any], reset_info: dict[str, Any], mask: NDArray[np.bool_]) -> dict[str, Any]:
    """``info`` where the envs in ``mask`` carry their reset info instead (as ``SyncVectorEnv`` merges)."""
    out: dict[str, Any] = {}
    for key, value in info.items():
        if key.startswith("_"):
            continue
        if key in reset_info:
            merged = value.copy()
            merged[mask] = reset_info[key][mask]
            out[key], out[f"_{key}"] = merged, info[f"_{key}"] | mask
        else:
            out[key] = value
            out[f"_{key}"] = info[f"_{key}"] & ~mask
            if isinstance(value, dict):
                out[key] = {k: (v & ~mask if k.startswith("_") else v) for k, v in value.items()}
    for key, value in reset_info.items():
        if not key.startswith("_") and key not in info:
            out[key], out[f"_{key}"] = value, reset_info[f"_{key}"] & mask
    return out

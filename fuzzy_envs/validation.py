"""One validation path for every env family and every policy: numbers, per-joint values, observations.

Every check raises ``ValueError`` naming the argument, the bad value and what is allowed. Numbers
may be Python or numpy reals (``np.float32(0.1)`` is a number, ``True`` is not); non-finite values
are refused unless a bound admits them explicitly.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


def _is_real(value: Any) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool | np.bool_)


def _bound_text(lo: float | None, hi: float | None, lo_open: bool, hi_open: bool) -> str:
    parts = []
    if lo is not None:
        parts.append(f"{'>' if lo_open else '>='} {lo:g}")
    if hi is not None:
        parts.append(f"{'<' if hi_open else '<='} {hi:g}")
    return " and ".join(parts)


def real_number(
    name: str,
    value: Any,
    lo: float | None = None,
    hi: float | None = None,
    *,
    lo_open: bool = False,
    hi_open: bool = False,
    unit: str = "",
) -> float:
    """``value`` as a finite float inside the bounds, or ``ValueError`` naming ``name`` and the bounds.

    Args:
        name: the argument's name, for the message.
        value: a Python or numpy real (not a bool).
        lo, hi: bounds (``None``: unbounded on that side).
        lo_open, hi_open: exclude the bound itself.
        unit: the unit for the message (e.g. ``"s"``, ``"kg"``).
    """
    ok = _is_real(value) and math.isfinite(float(value))
    x = float(value) if ok else math.nan
    if ok and lo is not None:
        ok = x > lo if lo_open else x >= lo
    if ok and hi is not None:
        ok = x < hi if hi_open else x <= hi
    if not ok:
        bounds = _bound_text(lo, hi, lo_open, hi_open)
        what = "a finite number" + (f" {bounds}" if bounds else "") + (f" [{unit}]" if unit else "")
        raise ValueError(f"{name} must be {what}, got {value!r}")
    return x


def positive(name: str, value: Any, *, allow_zero: bool = False, hi: float | None = None, unit: str = "") -> float:
    """A finite number > 0 (or >= 0 with ``allow_zero``), optionally ≤ ``hi``."""
    return real_number(name, value, 0.0, hi, lo_open=not allow_zero, unit=unit)


def integer(name: str, value: Any, lo: int | None = None, hi: int | None = None) -> int:
    """A Python or numpy integer (not a bool) inside [lo, hi]."""
    ok = isinstance(value, numbers.Integral) and not isinstance(value, bool | np.bool_)
    if ok and lo is not None:
        ok = value >= lo
    if ok and hi is not None:
        ok = value <= hi
    if not ok:
        bounds = _bound_text(lo, hi, False, False)
        raise ValueError(f"{name} must be an integer{' ' + bounds if bounds else ''}, got {value!r}")
    return int(value)


def per_joint(
    name: str,
    value: Any,
    n: int,
    lo: float | None = None,
    hi: float | None = None,
    *,
    lo_open: bool = False,
    unit: str = "",
) -> Array:
    """A scalar or one-element sequence (broadcast), or ``n`` finite values inside the bounds, as a
    fresh float array of shape (n,)."""
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        arr = None
    if arr is not None and (arr.ndim == 0 or arr.shape == (1,)):
        arr = np.full(n, float(arr.reshape(-1)[0]))
    ok = arr is not None and arr.shape == (n,) and bool(np.all(np.isfinite(arr)))
    if ok and lo is not None:
        ok = bool(np.all(arr > lo) if lo_open else np.all(arr >= lo))
    if ok and hi is not None:
        ok = bool(np.all(arr <= hi))
    if not ok:
        bounds = _bound_text(lo, hi, lo_open, False)
        what = f"a finite scalar or {n} finite values" + (f" {bounds}" if bounds else "")
        raise ValueError(f"{name} must be {what}{f' [{unit}]' if unit else ''}, got {value!r}")
    assert arr is not None
    return arr


def choice(name: str, value: Any, allowed: Any) -> Any:
    """``value`` if it is one of ``allowed``, else ``ValueError`` listing them."""
    if value not in allowed:
        raise ValueError(f"{name} must be one of {sorted(allowed, key=str)}, got {value!r}")
    return value


def render_mode(value: str | None, metadata: Mapping[str, Any]) -> str | None:
    """A render mode the env's ``metadata["render_modes"]`` lists, or ``None``."""
    modes = list(metadata.get("render_modes", []))
    if value is not None and value not in modes:
        raise ValueError(f"render_mode must be one of {modes} or None, got {value!r}")
    return value


#: The most physics steps one control step may take: beyond this a ``physics_dt`` far below the
#: control period would make ``step()`` run for minutes (or forever); 10 s of control at 1 µs.
MAX_SUBSTEPS = 10_000


def substeps(control_dt: float, physics_dt: float) -> int:
    """Physics steps per control step: ``control_dt / physics_dt``, which must be a whole number
    between 1 and :data:`MAX_SUBSTEPS`."""
    ratio = control_dt / physics_dt
    if ratio < 1 - 1e-9 or abs(ratio - round(ratio)) > 1e-6:
        raise ValueError(f"control_dt ({control_dt} s) must be a whole multiple of physics_dt ({physics_dt} s)")
    n = round(ratio)
    if n > MAX_SUBSTEPS:
        raise ValueError(
            f"control_dt / physics_dt = {n} physics steps per control step; at most {MAX_SUBSTEPS} are allowed "
            f"(physics_dt={physics_dt} s is too small for control_dt={control_dt} s)"
        )
    return n


def reset_options(options: Mapping[str, Any] | None, allowed: tuple[str, ...]) -> dict[str, Any]:
    """``options`` as a dict, refusing names not in ``allowed``."""
    if options is None:
        return {}
    if not isinstance(options, Mapping):
        raise TypeError(f"reset options must be a mapping or None, got {type(options).__name__}")
    unknown = sorted(set(options) - set(allowed))
    if unknown:
        raise ValueError(f"unknown reset option(s) {unknown}; allowed: {sorted(allowed)}")
    return dict(options)


#: Up to this many entries, a 1-D array's finiteness is tried by a Python sum before ``np.isfinite``.
_SUM_CHECK_MAX = 64


def all_finite(x: NDArray[Any]) -> bool:
    """Whether every entry of the float array ``x`` is finite.

    A 1-D array of up to 64 entries is tried by ``math.isfinite(sum(x.tolist()))`` first: a sum of
    finite floats is finite unless it overflows (then numpy decides); for an env's 10-entry
    observation that is ~0.3 µs against ~2 µs for ``np.all(np.isfinite(x))``.
    """
    if x.ndim == 1 and x.shape[0] <= _SUM_CHECK_MAX and math.isfinite(sum(x.tolist())):
        return True
    return bool(np.isfinite(x).all())


def finite_observation(observation: Any, who: str = "policy") -> NDArray[Any]:
    """``observation`` as a float64 array if every entry is finite (:func:`all_finite`), else
    ``ValueError`` naming the bad entries (a NaN or inf observation would otherwise become a NaN
    action without a word)."""
    obs = np.asarray(observation, dtype=float)
    if not all_finite(obs):
        bad = np.argwhere(~np.isfinite(obs))
        shown = [tuple(int(i) for i in b) for b in bad[:5]]
        raise ValueError(
            f"{who}: the observation must be finite; non-finite entries at index {shown}"
            f"{' ...' if len(bad) > 5 else ''} (values {obs[tuple(bad[:5].T)].tolist()})"
        )
    return obs


def batch_observation(observation: Any, num_envs: int, obs_dim: int, who: str = "policy") -> NDArray[np.float64]:
    """A batched policy's input ``(num_envs, >= obs_dim)`` as float64, else ``ValueError`` naming the wrong
    shape or the first non-finite entry (its row and column)."""
    obs = np.asarray(observation)
    if obs.ndim != 2 or obs.shape[0] != num_envs or obs.shape[1] < obs_dim:
        raise ValueError(f"{who}: observation shape {obs.shape} must be ({num_envs}, >= {obs_dim})")
    v = obs.astype(np.float64)
    if not np.all(np.isfinite(v)):
        row, col = np.argwhere(~np.isfinite(v))[0]
        raise ValueError(f"{who}: observation[{row}, {col}] = {v[row, col]} is not finite")
    return v


def marked_rows(episode_start: Any) -> NDArray[np.intp]:
    """The row indices an ``episode_start`` mask ``(N,)`` marks (``None``: none)."""
    if episode_start is None:
        return np.empty(0, dtype=np.intp)
    return np.flatnonzero(np.asarray(episode_start, dtype=bool).reshape(-1))

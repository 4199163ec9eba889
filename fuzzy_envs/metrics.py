"""Tracking metrics: pure array functions, the one metric set used for every policy.

Conventions: ``t`` has shape (T,) [s]; joint signals ``e``, ``u`` have shape (T, n); errors are
e = q_d − q [rad]; inputs in the actuator's unit (V or N·m). A window ``t0`` [s] keeps samples
with t ≥ t0. Functions return one value per joint (shape (n,)) unless stated otherwise.
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


def _window(t: Array, x: Array, t0: float) -> Array:
    keep = np.asarray(t) >= t0 - 1e-12
    return np.asarray(x)[keep]


def rms_error(t: Array, e: Array, t0: float = 0.0) -> Array:
    """Root-mean-square error per joint after ``t0`` [rad]."""
    w = _window(t, e, t0)
    return np.sqrt(np.mean(w**2, axis=0))


def l2_norm(t: Array, e: Array, t0: float = 0.0) -> Array:
    """‖e‖₂ = √∫ e² dt per joint after ``t0`` (trapezoidal rule) [rad·√s]."""
    keep = np.asarray(t) >= t0 - 1e-12
    tw, ew = np.asarray(t)[keep], np.asarray(e)[keep]
    if len(tw) < 2:
        return np.sqrt(np.sum(ew**2, axis=0) * 0.0)
    return np.sqrt(np.trapezoid(ew**2, tw, axis=0))


def resample(t: Array, x: Array, dt: float) -> tuple[Array, Array]:
    """Linear interpolation of ``x`` onto a uniform grid of period ``dt`` over [t[0], t[-1]]."""
    t = np.asarray(t, float)
    grid = np.arange(t[0], t[-1] + 1e-12, dt)
    x = np.asarray(x, float)
    return grid, np.stack([np.interp(grid, t, x[:, j]) for j in range(x.shape[1])], axis=1)


def paper002_norm(t: Array, e: Array, t0: float = 2.0, sample_dt: float = 1e-3) -> Array:
    """Paper 002's discrete norm ‖error_i‖ = √Σ_j e_i(j)² over samples at ``sample_dt`` = 1 ms after
    ``t0`` = 2 s (eq. 17) [rad]. Signals at another period are linearly resampled to 1 ms first."""
    grid, er = resample(t, e, sample_dt)
    w = _window(grid, er, t0)
    return np.sqrt(np.sum(w**2, axis=0))


def max_abs_error(t: Array, e: Array, t0: float = 0.0) -> Array:
    """max |e_i| after ``t0`` (seed 002 eq. 18) [rad]."""
    w = _window(t, e, t0)
    return np.max(np.abs(w), axis=0)


def paper004_l2(t: Array, e: Array, t0: float = 0.0) -> tuple[float, Array]:
    """Paper 004's index L2[q̃] = √( 1/(T − t0) ∫_{t0}^{T} q̃ᵀq̃ dt ) in **degrees**: the total over
    all joints and the per-joint values (eq. 4.2)."""
    keep = np.asarray(t) >= t0 - 1e-12
    tw, ew = np.asarray(t)[keep], np.degrees(np.asarray(e)[keep])
    span = tw[-1] - tw[0]
    if span <= 0:
        return float("nan"), np.full(ew.shape[1], np.nan)
    per_joint = np.trapezoid(ew**2, tw, axis=0) / span
    return float(np.sqrt(per_joint.sum())), np.sqrt(per_joint)


def steady_state_error(t: Array, e: Array, window: float = 0.2) -> Array:
    """Mean |e_i| over the last ``window`` seconds of the episode (seed 003's steady-state error) [rad]:
    the samples with t > t_end − window (200 samples for 0.2 s at 1 ms)."""
    t = np.asarray(t)
    if t.size == 0:
        raise ValueError("empty trajectory: no steady-state error")
    return np.mean(np.abs(np.asarray(e)[t >= t[-1] - window + 1e-9]), axis=0)


def settling_time(t: Array, e: Array, tol: float) -> Array:
    """Time [s] after which |e_i| stays within ``tol`` [rad] to the end (NaN if it never settles)."""
    t = np.asarray(t)
    outside = np.abs(np.asarray(e)) > tol
    out = np.full(outside.shape[1], np.nan)
    for j in range(outside.shape[1]):
        idx = np.flatnonzero(outside[:, j])
        if idx.size == 0:
            out[j] = t[0]
        elif idx[-1] < len(t) - 1:
            out[j] = t[idx[-1] + 1]
    return out


def overshoot(q: Array, q_start: Array, q_final: Array) -> Array:
    """Percent overshoot of a move from ``q_start`` to ``q_final`` per joint: the largest excursion
    beyond ``q_final`` in the direction of the move, relative to the move size (NaN for no move)."""
    q = np.asarray(q)
    step = np.asarray(q_final) - np.asarray(q_start)
    with np.errstate(invalid="ignore", divide="ignore"):
        beyond = np.max((q - q_final) * np.sign(step), axis=0)
        pct = 100.0 * np.maximum(beyond, 0.0) / np.abs(step)
    return np.where(np.abs(step) > 1e-9, pct, np.nan)


def control_effort(t: Array, u: Array) -> Array:
    """∫ u² dt per input (rectangle rule over the control periods) [unit²·s]."""
    t = np.asarray(t)
    dt = np.diff(t, prepend=t[0] - (t[1] - t[0] if len(t) > 1 else 0.0))
    return np.sum(np.asarray(u) ** 2 * dt[:, None], axis=0)


def peak_input(u: Array) -> Array:
    """max |u_i| (V or N·m)."""
    return np.max(np.abs(np.asarray(u)), axis=0)


def input_variation(u: Array, input_range: Array) -> Array:
    """Mean |u_k − u_(k−1)| over the control periods per input, as a fraction of the input's range
    ``input_range`` = high − low (the actuator's; unit-free, in [0, 1]): 0 for a constant input, 1 for a
    full-range alternation every control period (bang-bang chatter); a smooth command that crosses its range
    once in K periods scores about 1/K. A controller that is unstable in discrete time at its control period
    and saturates shows up here when its tracking error does not (the swings average out). NaN for fewer
    than two samples."""
    u = np.asarray(u, float)
    span = np.asarray(input_range, float).reshape(-1)
    if u.ndim != 2 or span.shape != (u.shape[1],):
        raise ValueError(f"input_variation needs u of shape (T, n) and one range per input, got {u.shape} and "
                         f"{span.shape}")
    if not (np.isfinite(span).all() and (span > 0).all()):
        raise ValueError(f"input_range must be finite and > 0 per input (high - low), got {span.tolist()}")
    if len(u) < 2:
        return np.full(u.shape[1], np.nan)
    return np.mean(np.abs(np.diff(u, axis=0)), axis=0) / span


def saturated_fraction(saturated: Array) -> Array:
    """Fraction of control periods in which input i was clipped to its limit."""
    return np.mean(np.asarray(saturated, dtype=float), axis=0)


# --- Cartesian ----------------------------------------------------------------------------------
def cartesian_error_norm(x: Array, x_ref: Array) -> Array:
    """‖x_ref − x‖ per sample [m] for positions of shape (T, d)."""
    return np.linalg.norm(np.asarray(x_ref) - np.asarray(x), axis=-1)


def cartesian_metrics(t: Array, err: Array, t_stop: float, hold: float = 0.4, tol: float = 1e-3) -> dict[str, float]:
    """Seed 000's measures from the Cartesian error norm ``err`` (T,) [m]: ``e_max`` and ``e_avg``
    over the motion (t ≤ t_stop), ``e_ss`` at ``t_stop + hold`` (0.4 s after the reference stops),
    and ``time_to_tol`` — the first time after which err stays below ``tol`` (1 mm) [s]."""
    t, err = np.asarray(t), np.asarray(err)
    moving = t <= t_stop + 1e-12
    i_ss = int(np.argmin(np.abs(t - (t_stop + hold))))
    above = np.flatnonzero(err > tol)
    if above.size == 0:
        t_tol = float(t[0])
    elif above[-1] < len(t) - 1:
        t_tol = float(t[above[-1] + 1])
    else:
        t_tol = float("nan")
    return {
        "e_max": float(np.max(err[moving])) if moving.any() else float("nan"),
        "e_avg": float(np.mean(err[moving])) if moving.any() else float("nan"),
        "e_ss": float(err[i_ss]),
        "time_to_tol": t_tol,
    }


def timing_stats(seconds: Array) -> dict[str, float]:
    """Mean and 99th percentile of per-step controller compute times, in µs."""
    us = 1e6 * np.asarray(seconds, float)
    return {"compute_mean_us": float(np.mean(us)), "compute_p99_us": float(np.percentile(us, 99))}


def seed002_norm(*args: Any, **kwargs: Any) -> Any:
    """Deprecated name of :func:`paper002_norm` ("seed" means an RNG seed in this project; the papers are "paper")."""
    warnings.warn("seed002_norm is deprecated; use paper002_norm", DeprecationWarning, stacklevel=2)
    return paper002_norm(*args, **kwargs)


def seed004_l2(*args: Any, **kwargs: Any) -> Any:
    """Deprecated name of :func:`paper004_l2` ("seed" means an RNG seed in this project; the papers are "paper")."""
    warnings.warn("seed004_l2 is deprecated; use paper004_l2", DeprecationWarning, stacklevel=2)
    return paper004_l2(*args, **kwargs)

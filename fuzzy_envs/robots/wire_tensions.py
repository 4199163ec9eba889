"""Tension distribution of the wire digger: the wires' joint-torque map A = −J_wᵀ on (q4, q5) and
pull-only tensions T ≥ t_min realising a desired (q4, q5) torque (null-space shift, force closure)."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


def wire_torque_map(wire_jacobian: Array) -> Array:
    """A = −J_wᵀ restricted to (q4, q5): joint torques per unit tension ``(..., 2, 3)`` [N·m/N]."""
    return -np.swapaxes(wire_jacobian[..., :, 2:], -1, -2)


def distribute_tensions(
    torque_map: Array, tau45: Array, t_min: float | Array = 5.0, t_max: Array | None = None
) -> tuple[Array, Array]:
    """Wire tensions T ≥ t_min [N] with A T = τ₄₅ (minimum-norm solution shifted along the null space).

    T = A⁺ τ₄₅ + λ n, with n the unit null vector of A (2 × 3, rank 2) chosen positive and λ the
    smallest shift that lifts every tension to ``t_min`` — the least-squares tensions shifted
    along the null space (no torque change). Batched over leading axes.

    Args:
        torque_map: A ``(..., 2, 3)`` from :func:`wire_torque_map`.
        tau45: desired torques of q4, q5 ``(..., 2)`` [N·m].
        t_min: pre-tension [N], ≥ 0.
        t_max: optional tension limits ``(3,)`` [N]; the result is clipped to them.

    Returns:
        (tensions ``(..., 3)`` [N], feasible ``(...)`` bool — False where force closure is lost
        (n not strictly positive) or a limit clipped the result).
    """
    a = np.asarray(torque_map, float)
    tau = np.asarray(tau45, float)
    if a.shape == (2, 3) and tau.shape == (2,) and np.ndim(t_min) == 0 and t_min >= 0:
        return _distribute_1(a, tau, float(t_min), t_max)
    if a.shape[-2:] != (2, 3) or tau.shape[-1] != 2:
        raise ValueError(f"need torque_map (..., 2, 3) and tau45 (..., 2); got {a.shape} and {tau.shape}")
    t_lo = np.asarray(t_min, float)
    if np.any(t_lo < 0) or not np.all(np.isfinite(t_lo)):
        raise ValueError(f"t_min must be finite and >= 0 [N], got {t_min!r}")
    # null vector of a 2×3 matrix: the cross product of its rows
    n = np.cross(a[..., 0, :], a[..., 1, :])
    n = n / np.linalg.norm(n, axis=-1, keepdims=True)
    n = np.where(np.sum(n, axis=-1, keepdims=True) < 0, -n, n)
    gram = a @ np.swapaxes(a, -1, -2)
    t0 = np.einsum("...ji,...j->...i", a, np.linalg.solve(gram, tau[..., None])[..., 0])
    closure = np.all(n > 1e-9, axis=-1)
    n_safe = np.where(closure[..., None], n, 1.0)
    lam = np.max((t_lo - t0) / n_safe, axis=-1)
    t = t0 + lam[..., None] * n_safe
    t = np.where(closure[..., None], t, np.fmax(t0, t_lo))
    feasible = closure.copy()
    if t_max is not None:
        hi = np.asarray(t_max, float)
        feasible &= np.all(t <= hi + 1e-9, axis=-1)
        t = np.fmin(t, hi)
    return t, feasible


def _distribute_1(a: Array, tau: Array, t_min: float, t_max: Array | None) -> tuple[Array, Array]:
    """:func:`distribute_tensions` for one configuration in plain floats (the per-step hot path)."""
    (a0, a1, a2), (b0, b1, b2) = a.tolist()
    n = [a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0]
    norm = math.sqrt(sum(v * v for v in n))
    if sum(n) < 0:
        norm = -norm
    n = [v / norm for v in n]
    g00, g01, g11 = a0 * a0 + a1 * a1 + a2 * a2, a0 * b0 + a1 * b1 + a2 * b2, b0 * b0 + b1 * b1 + b2 * b2
    det = g00 * g11 - g01 * g01
    t4, t5 = float(tau[0]), float(tau[1])
    y0, y1 = (g11 * t4 - g01 * t5) / det, (g00 * t5 - g01 * t4) / det
    t0 = [a0 * y0 + b0 * y1, a1 * y0 + b1 * y1, a2 * y0 + b2 * y1]
    closure = min(n) > 1e-9
    if closure:
        lam = max((t_min - t0[i]) / n[i] for i in range(3))
        t = np.array([t0[i] + lam * n[i] for i in range(3)])
    else:
        t = np.fmax(np.array(t0), t_min)
    feasible = np.bool_(closure)
    if t_max is not None:
        hi = np.asarray(t_max, float)
        feasible = np.bool_(closure and bool(np.all(t <= hi + 1e-9)))
        t = np.fmin(t, hi)
    return t, np.asarray(feasible)

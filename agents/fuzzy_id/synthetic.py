"""Default synthetic identification data: the seed-004 direct-drive 2-link arm under multisine excitation.

Used by ``scripts/bench_fuzzy_id.py`` and for examples; independent of the PyBullet robots. The
closed-form model is the one SPEC §1 gives for ``direct_drive2`` (seed 004):
M = [[2.351 + 0.168 c2, 0.102 + 0.084 c2], [·, 0.102]] kg·m², Coriolis from M (Christoffel),
g = 9.81·[3.921 s1 + 0.186 s12, 0.186 s12] N·m, f_v = [2.288 q̇1 + 8.049 sgn q̇1, 0.186 q̇2 + 1.734 sgn q̇2]
(sgn smoothed by tanh(q̇/0.01) so that the data are well defined at rest).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


def two_link_inverse_dynamics(q: Array, qd: Array, qdd: Array) -> Array:
    """τ [N·m] of the seed-004 arm for states ``(..., 2)`` (rad, rad/s, rad/s²)."""
    c2, s2 = np.cos(q[..., 1]), np.sin(q[..., 1])
    s1, s12 = np.sin(q[..., 0]), np.sin(q[..., 0] + q[..., 1])
    m11, m12, m22 = 2.351 + 0.168 * c2, 0.102 + 0.084 * c2, 0.102
    h = -0.084 * s2  # Christoffel coefficient of M: ∂m12/∂q2
    tau1 = (
        m11 * qdd[..., 0]
        + m12 * qdd[..., 1]
        + h * (2.0 * qd[..., 0] * qd[..., 1] + qd[..., 1] ** 2)
        + 9.81 * (3.921 * s1 + 0.186 * s12)
        + 2.288 * qd[..., 0]
        + 8.049 * np.tanh(qd[..., 0] / 0.01)
    )
    tau2 = (
        m12 * qdd[..., 0]
        + m22 * qdd[..., 1]
        - h * qd[..., 0] ** 2
        + 9.81 * 0.186 * s12
        + 0.186 * qd[..., 1]
        + 1.734 * np.tanh(qd[..., 1] / 0.01)
    )
    return np.stack([tau1, tau2], axis=-1)


def multisine_trajectory(
    n_samples: int, dt: float = 1e-3, *, n_dof: int = 2, n_harmonics: int = 4, seed: int = 0
) -> tuple[Array, Array, Array]:
    """Random multisine joint trajectories with analytic derivatives (seed 001's harmonic excitation).

    Each joint is Σ_h A_h sin(ω_h t + φ_h) with A_h ∈ [0.2, 0.5]/h rad and ω_h = π f_h h,
    f_h ∈ [0.1, 1] Hz, all drawn from ``numpy.random.default_rng(seed)``.

    Returns:
        ``(q, qd, qdd)`` each ``(n_samples, n_dof)``.
    """
    rng = np.random.default_rng(seed)
    t = np.arange(int(n_samples))[:, None, None] * dt
    h = np.arange(1, n_harmonics + 1)[None, :]
    amp = rng.uniform(0.2, 0.5, (n_dof, n_harmonics)) / h
    omega = np.pi * rng.uniform(0.1, 1.0, (n_dof, n_harmonics)) * h
    phase = rng.uniform(0.0, 2.0 * np.pi, (n_dof, n_harmonics))
    arg = omega * t + phase  # (N, n_dof, n_harmonics)
    q = (amp * np.sin(arg)).sum(axis=-1)
    qd = (amp * omega * np.cos(arg)).sum(axis=-1)
    qdd = -(amp * omega**2 * np.sin(arg)).sum(axis=-1)
    return q, qd, qdd


def default_dataset(
    n_samples: int = 20_000, seed: int = 0, n_segments: int = 5
) -> tuple[Array, Array, Array, Array]:
    """``(q, qd, qdd, tau)`` of the seed-004 arm: ``n_segments`` multisines (seeds seed, seed+1, …)
    of ``n_samples // n_segments`` samples each at 1 kHz, concatenated (exact, noise-free)."""
    parts = [multisine_trajectory(n_samples // n_segments, seed=seed + s) for s in range(n_segments)]
    q, qd, qdd = (np.concatenate([p[i] for p in parts]) for i in range(3))
    return q, qd, qdd, two_link_inverse_dynamics(q, qd, qdd)

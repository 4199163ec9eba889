"""Identification-data preparation of seed 001 (§2.1): low-pass filtering, differencing, data split.

The test-bed of the seed has encoders only, so velocities and accelerations are computed from
positions by central differences,

    q̇(k) = (q(k+1) − q(k−1)) / 2T,        q̈(k) = (q(k+1) − 2 q(k) + q(k−1)) / T²,

after a digital low-pass Butterworth filter (35 Hz for joint positions, 30 Hz for wire lengths,
found by the seed from the power spectra of the actuator torques). The seed filters online; here
the data are processed offline, so the filter is applied forward and backward (``filtfilt``),
which doubles the attenuation but removes the phase lag that would otherwise misalign q̈ and τ.

The collected data are split about 80 / 10 / 10 % into structure-identification, tuning (rule
weights) and validation sets (§2.1). The split is deterministic for a seed; samples can be kept
in contiguous blocks so that neighbouring (strongly correlated) samples do not leak from the
structure set into the validation set.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy import signal

Array = NDArray[np.float64]

JOINT_CUTOFF_HZ = 35.0
"""Seed-001 cut-off frequency for joint positions [Hz] (§2.1)."""
WIRE_CUTOFF_HZ = 30.0
"""Seed-001 cut-off frequency for wire lengths [Hz] (§2.1)."""


def butter_lowpass(x: Array, dt: float, cutoff_hz: float, order: int = 4) -> Array:
    """Zero-phase Butterworth low-pass filter along axis 0 (seed 001, §2.1).

    Args:
        x: signal of shape ``(N,)`` or ``(N, channels)`` sampled every ``dt``.
        dt: sampling period T [s], > 0.
        cutoff_hz: −3 dB cut-off frequency of the single-pass filter [Hz], 0 < f_c < 1/(2T).
        order: Butterworth order (≥ 1); ``filtfilt`` doubles the effective order.

    Returns:
        The filtered signal, same shape as ``x``.
    """
    x = np.asarray(x, dtype=np.float64)
    if not np.isfinite(dt) or dt <= 0.0:
        raise ValueError(f"dt={dt!r} s: the sampling period must be a finite number > 0")
    nyquist = 0.5 / dt
    if not 0.0 < cutoff_hz < nyquist:
        raise ValueError(
            f"cutoff_hz={cutoff_hz!r}: must lie in (0, {nyquist:g}) Hz, the Nyquist range for dt={dt:g} s"
        )
    if int(order) != order or order < 1:
        raise ValueError(f"order={order!r}: the filter order must be an integer ≥ 1")
    sos = signal.butter(int(order), cutoff_hz, btype="low", fs=1.0 / dt, output="sos")
    min_len = 3 * (2 * sos.shape[0] + 1)
    if x.shape[0] <= min_len:
        raise ValueError(f"signal length {x.shape[0]}: filtfilt of order {order} needs more than {min_len}")
    return np.asarray(signal.sosfiltfilt(sos, x, axis=0), dtype=np.float64)


def central_differences(q: Array, dt: float) -> tuple[Array, Array, Array]:
    """Velocity and acceleration by the seed's central differences (§2.1).

    Args:
        q: positions of shape ``(N, n)`` (or ``(N,)``), N ≥ 3, sampled every ``dt`` [rad or m].
        dt: sampling period T [s], > 0.

    Returns:
        ``(q, qd, qdd)`` for the interior samples k = 1 … N−2 (the end samples have no central
        difference and are dropped), units [rad], [rad/s], [rad/s²] (or m-based).
    """
    q = np.asarray(q, dtype=np.float64)
    if not np.isfinite(dt) or dt <= 0.0:
        raise ValueError(f"dt={dt!r} s: the sampling period must be a finite number > 0")
    if q.shape[0] < 3:
        raise ValueError(f"{q.shape[0]} samples: central differences need at least 3")
    qd = (q[2:] - q[:-2]) / (2.0 * dt)
    qdd = (q[2:] - 2.0 * q[1:-1] + q[:-2]) / dt**2
    return q[1:-1].copy(), qd, qdd


@dataclass(frozen=True)
class PreparedData:
    """Filtered, differenced identification data (interior samples only).

    Attributes:
        q, qd, qdd: joint positions [rad], velocities [rad/s], accelerations [rad/s²], ``(N−2, n)``.
        tau: actuator torques/forces aligned with ``q`` [N·m or N], ``(N−2, n_out)``.
        wire, wire_d, wire_dd: wire lengths [m] and their derivatives, or ``None``.
    """

    q: Array
    qd: Array
    qdd: Array
    tau: Array
    wire: Array | None = None
    wire_d: Array | None = None
    wire_dd: Array | None = None


def prepare_identification_data(
    q: Array,
    tau: Array,
    dt: float,
    *,
    wire_lengths: Array | None = None,
    joint_cutoff_hz: float = JOINT_CUTOFF_HZ,
    wire_cutoff_hz: float = WIRE_CUTOFF_HZ,
    tau_cutoff_hz: float | None = None,
    order: int = 4,
) -> PreparedData:
    """Filter measured positions (and wire lengths), difference them and align the torques (§2.1).

    Args:
        q: measured joint positions ``(N, n)`` [rad].
        tau: measured actuator torques ``(N, n_out)`` [N·m or N], same N.
        dt: sampling period [s].
        wire_lengths: optional measured wire lengths ``(N, n_w)`` [m], filtered at ``wire_cutoff_hz``.
        joint_cutoff_hz: cut-off for joint positions [Hz]; seed 001: 35 Hz.
        wire_cutoff_hz: cut-off for wire lengths [Hz]; seed 001: 30 Hz.
        tau_cutoff_hz: optional cut-off for the torques [Hz]; the seed does not filter them (None).
        order: Butterworth order of each pass.
    """
    q2 = np.atleast_2d(np.asarray(q, dtype=np.float64).T).T
    tau2 = np.atleast_2d(np.asarray(tau, dtype=np.float64).T).T
    if tau2.shape[0] != q2.shape[0]:
        raise ValueError(f"tau has {tau2.shape[0]} samples but q has {q2.shape[0]}: they must match")
    qf, qd, qdd = central_differences(butter_lowpass(q2, dt, joint_cutoff_hz, order), dt)
    tauf = butter_lowpass(tau2, dt, tau_cutoff_hz, order) if tau_cutoff_hz is not None else tau2
    wire = wire_d = wire_dd = None
    if wire_lengths is not None:
        w2 = np.atleast_2d(np.asarray(wire_lengths, dtype=np.float64).T).T
        if w2.shape[0] != q2.shape[0]:
            raise ValueError(
                f"wire_lengths has {w2.shape[0]} samples but q has {q2.shape[0]}: they must match"
            )
        wire, wire_d, wire_dd = central_differences(butter_lowpass(w2, dt, wire_cutoff_hz, order), dt)
    return PreparedData(qf, qd, qdd, tauf[1:-1].copy(), wire, wire_d, wire_dd)


def split_indices(
    n_samples: int,
    fractions: tuple[float, float, float] = (0.8, 0.1, 0.1),
    *,
    seed: int = 0,
    block_size: int = 1,
) -> tuple[NDArray[np.intp], NDArray[np.intp], NDArray[np.intp]]:
    """Deterministic structure / tuning / validation split (seed 001, §2.1: about 80/10/10 %).

    Args:
        n_samples: number of samples N.
        fractions: shares of the three sets, each ≥ 0 and summing to 1.
        seed: seed of the permutation (``numpy.random.default_rng``).
        block_size: samples are permuted in contiguous blocks of this length (1 = sample-wise).

    Returns:
        Three sorted index arrays (structure, tuning, validation) that partition ``range(N)``.
    """
    fr = np.asarray(fractions, dtype=np.float64)
    if fr.shape != (3,) or np.any(fr < 0) or not np.isclose(fr.sum(), 1.0):
        raise ValueError(f"fractions={fractions!r}: need three shares ≥ 0 that sum to 1")
    if int(block_size) != block_size or block_size < 1:
        raise ValueError(f"block_size={block_size!r}: must be an integer ≥ 1")
    n_blocks = -(-int(n_samples) // int(block_size))
    if n_blocks < 3:
        raise ValueError(f"n_samples={n_samples!r} with block_size={block_size}: need at least 3 blocks")
    order = np.random.default_rng(seed).permutation(n_blocks)
    cuts = np.round(np.cumsum(fr)[:2] * n_blocks).astype(int)
    parts = np.split(order, cuts)
    out = []
    for blocks in parts:
        idx = (np.sort(blocks)[:, None] * block_size + np.arange(block_size)[None, :]).ravel()
        out.append(idx[idx < n_samples].astype(np.intp))
    return out[0], out[1], out[2]

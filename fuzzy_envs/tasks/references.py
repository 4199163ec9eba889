"""Joint references: pure functions of time with analytic derivatives.

Every reference is a frozen dataclass ``ref(t) -> (q_d, q̇_d, q̈_d)``; ``t`` [s] is a scalar (returns
arrays of shape ``(n,)``) or an array of shape ``(T,)`` (returns ``(T, n)``). Units: rad, rad/s,
rad/s². Per-joint parameters are tuples of length ``n``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]
Triple = tuple[Array, Array, Array]


class JointReference(Protocol):
    n_dof: int

    def __call__(self, t: float | Array) -> Triple: ...


def _t(t: float | Array) -> tuple[Array, bool]:
    arr = np.asarray(t, dtype=float)
    return arr.reshape(-1, 1), arr.ndim == 0


def _out(values: tuple[Array, Array, Array], scalar: bool) -> Triple:
    if scalar:
        return values[0][0], values[1][0], values[2][0]
    return values


@dataclass(frozen=True)
class ParabolicBlend:
    """Linear segment with parabolic blends (LSPB) from ``q0`` to ``qf`` [rad] in ``t_final`` [s]
    with blend duration ``t_blend`` [s] at each end (Spong et al., §5.2); continuous in position and
    velocity, constant acceleration ±a in the blends. Holds ``qf`` after ``t_final``.

    Seed 002 uses 0 → 45° with blends 0–3.42 s and 6.58–10 s. (Its printed blend polynomials are not
    mutually consistent — 1.28 t² reaches 15° at 3.42 s at 8.8 °/s while its linear segment climbs at
    4.75 °/s — so the C¹ LSPB with the seed's blend times is used.)
    """

    q0: tuple[float, ...]
    qf: tuple[float, ...]
    t_blend: float
    t_final: float
    n_dof: int = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "n_dof", len(self.q0))
        if not 0 < self.t_blend <= self.t_final / 2:
            raise ValueError(f"t_blend must be in (0, t_final/2], got {self.t_blend} with t_final {self.t_final}")

    def __call__(self, t: float | Array) -> Triple:
        tt, scalar = _t(t)
        q0, qf = np.asarray(self.q0), np.asarray(self.qf)
        tb, tf = self.t_blend, self.t_final
        v = (qf - q0) / (tf - tb)
        a = v / tb
        tc = np.clip(tt, 0.0, tf)
        first, last = tc < tb, tc > tf - tb
        q = np.where(first, q0 + 0.5 * a * tc**2, q0 + v * (tc - tb / 2))
        q = np.where(last, qf - 0.5 * a * (tf - tc) ** 2, q)
        qd = np.where(first, a * tc, v)
        qd = np.where(last, a * (tf - tc), qd)
        qdd = np.where(first, a, 0.0 * a)
        qdd = np.where(last, -a, qdd)
        after = tt > tf
        return _out((q, np.where(after, 0.0, qd), np.where(after, 0.0, qdd)), scalar)


@dataclass(frozen=True)
class Cubic:
    """Cubic polynomial from ``q0`` to ``qf`` [rad] in ``t_final`` [s], at rest at both ends; holds
    ``qf`` afterwards. Seed 002: 0 → 45° in 10 s, q_d = 1.35 t² − 0.09 t³ [deg]."""

    q0: tuple[float, ...]
    qf: tuple[float, ...]
    t_final: float
    n_dof: int = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "n_dof", len(self.q0))
        if not self.t_final > 0:
            raise ValueError(f"t_final must be > 0, got {self.t_final}")

    def __call__(self, t: float | Array) -> Triple:
        tt, scalar = _t(t)
        q0, dq = np.asarray(self.q0), np.asarray(self.qf) - np.asarray(self.q0)
        tf = self.t_final
        s = np.clip(tt, 0.0, tf) / tf
        q = q0 + dq * (3 * s**2 - 2 * s**3)
        qd = dq * (6 * s - 6 * s**2) / tf
        qdd = np.where(tt <= tf, dq * (6 - 12 * s) / tf**2, 0.0 * dq)
        return _out((q, qd, qdd), scalar)


@dataclass(frozen=True)
class Sinusoid:
    """q_d = offset + amplitude·sin(2π f t + phase) per joint [rad, Hz, rad].
    Seed 002: q1 = (π/9) sin(2π·0.05 t), q2 = (π/6) sin(2π·0.1 t)."""

    amplitude: tuple[float, ...]
    frequency_hz: tuple[float, ...]
    phase: tuple[float, ...] | None = None
    offset: tuple[float, ...] | None = None
    n_dof: int = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "n_dof", len(self.amplitude))

    def __call__(self, t: float | Array) -> Triple:
        tt, scalar = _t(t)
        n = self.n_dof
        a, w = np.asarray(self.amplitude), 2 * np.pi * np.asarray(self.frequency_hz)
        ph = np.zeros(n) if self.phase is None else np.asarray(self.phase)
        off = np.zeros(n) if self.offset is None else np.asarray(self.offset)
        arg = w * tt + ph
        s, c = np.sin(arg), np.cos(arg)
        return _out((off + a * s, a * w * c, -a * w**2 * s), scalar)


@dataclass(frozen=True)
class ExpSinusoid:
    """Seed 004's reference  q_d,i = b_i(1 − e^{−d_i t³}) + c_i(1 − e^{−d_i t³}) sin(ω_i t)
    [rad] with b, c [rad], d [s⁻³], ω [rad/s]; starts at rest at 0 and is C^∞."""

    b: tuple[float, ...]
    c: tuple[float, ...]
    d: tuple[float, ...]
    omega: tuple[float, ...]
    n_dof: int = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "n_dof", len(self.b))

    def __call__(self, t: float | Array) -> Triple:
        tt, scalar = _t(t)
        b, c, d, w = (np.asarray(x) for x in (self.b, self.c, self.d, self.omega))
        e = np.exp(-d * tt**3)
        h, h1, h2 = 1 - e, 3 * d * tt**2 * e, (6 * d * tt - 9 * d**2 * tt**4) * e
        s, co = np.sin(w * tt), np.cos(w * tt)
        g, g1, g2 = b + c * s, c * w * co, -c * w**2 * s
        return _out((h * g, h1 * g + h * g1, h2 * g + 2 * h1 * g1 + h * g2), scalar)


@dataclass(frozen=True)
class Step:
    """Step to ``amplitude`` [rad] at ``t0`` [s] (q̇_d = q̈_d = 0): the seed-003 step input."""

    amplitude: tuple[float, ...]
    t0: float = 0.0
    n_dof: int = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "n_dof", len(self.amplitude))

    @property
    def start_position(self) -> Array:
        """Where the arm rests before the step [rad] (the env starts it here, not at q_d(0))."""
        return np.zeros(self.n_dof)

    def __call__(self, t: float | Array) -> Triple:
        tt, scalar = _t(t)
        a = np.asarray(self.amplitude)
        zero = 0.0 * tt * a
        return _out((np.where(tt >= self.t0, a, 0.0 * a) + zero, zero, zero.copy()), scalar)


@dataclass(frozen=True)
class Ramp:
    """Ramp of ``slope`` [rad/s] starting at ``t0`` [s] (the seed-003 ramp input)."""

    slope: tuple[float, ...]
    t0: float = 0.0
    n_dof: int = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "n_dof", len(self.slope))

    def __call__(self, t: float | Array) -> Triple:
        tt, scalar = _t(t)
        k = np.asarray(self.slope)
        on = tt >= self.t0
        return _out((np.where(on, k * (tt - self.t0), 0.0 * k), np.where(on, k, 0.0 * k), 0.0 * tt * k), scalar)


@dataclass(frozen=True)
class SumOfSines:
    """A smooth random-looking reference: q_d = q_c + Σ_k A_k [sin(2π f_k t + φ_k) − sin φ_k]
    per joint, so q_d(0) = q_c. Arrays ``amplitude``, ``frequency_hz``, ``phase`` have shape (K, n)."""

    center: tuple[float, ...]
    amplitude: tuple[tuple[float, ...], ...]
    frequency_hz: tuple[tuple[float, ...], ...]
    phase: tuple[tuple[float, ...], ...]
    n_dof: int = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "n_dof", len(self.center))

    @classmethod
    def sample(
        cls,
        rng: np.random.Generator,
        center: Array,
        max_amplitude: Array,
        max_frequency_hz: float,
        n_terms: int = 3,
    ) -> SumOfSines:
        """Draw a reference from ``rng``: K terms whose amplitudes sum to at most ``max_amplitude``
        [rad] per joint and whose frequencies lie in [0.05, ``max_frequency_hz``] Hz."""
        n = len(center)
        weights = rng.dirichlet(np.ones(n_terms), size=n).T  # (K, n), columns sum to 1
        amp = weights * rng.uniform(0.5, 1.0, size=(1, n)) * np.asarray(max_amplitude)
        freq = rng.uniform(0.05, max_frequency_hz, size=(n_terms, n))
        phase = rng.uniform(0, 2 * math.pi, size=(n_terms, n))
        as_t = lambda a: tuple(tuple(float(x) for x in row) for row in a)  # noqa: E731
        return cls(tuple(float(c) for c in center), as_t(amp), as_t(freq), as_t(phase))

    def __call__(self, t: float | Array) -> Triple:
        tt, scalar = _t(t)
        a, w, ph = (np.asarray(x)[None] for x in (self.amplitude, self.frequency_hz, self.phase))
        w = 2 * np.pi * w
        arg = w * tt[:, :, None].transpose(0, 2, 1) + ph  # (T, K, n)
        s, c = np.sin(arg), np.cos(arg)
        q = np.asarray(self.center) + np.sum(a * (s - np.sin(ph)), axis=1)
        return _out((q, np.sum(a * w * c, axis=1), np.sum(-a * w**2 * s, axis=1)), scalar)


@dataclass(frozen=True)
class StepsAndSines:
    """Held steps over a smooth reference: q_d(t) = s(t) + Σ_j Δ_j·[t ≥ t_j], s a :class:`SumOfSines`.

    q̇_d and q̈_d are s's (a step's impulse is not fed forward, as for :class:`Step`); between steps of a
    reference whose sines have zero amplitude the target stands still. The arm starts where it rests before
    a step at t_0 = 0: s(0) = q_c (:attr:`start_position`).

    Args:
        sines: the smooth part s.
        step_times: t_j [s] (M,), non-decreasing.
        step_sizes: Δ_j [rad] (M, n).
    """

    sines: SumOfSines
    step_times: tuple[float, ...]
    step_sizes: tuple[tuple[float, ...], ...]
    n_dof: int = field(init=False)

    def __post_init__(self) -> None:
        n = self.sines.n_dof
        if np.shape(self.step_sizes) != (len(self.step_times), n):
            raise ValueError(
                f"step_sizes must have shape (len(step_times), n) = ({len(self.step_times)}, {n}), "
                f"got {np.shape(self.step_sizes)}"
            )
        object.__setattr__(self, "n_dof", n)

    @property
    def start_position(self) -> Array:
        """Where the arm rests at t = 0 before a step [rad]: the sines' centre."""
        return np.asarray(self.sines.center, float)

    def __call__(self, t: float | Array) -> Triple:
        tt, scalar = _t(t)
        q, qd, qdd = self.sines(tt[:, 0])
        for tj, dj in zip(self.step_times, self.step_sizes, strict=True):
            q = q + np.asarray(dj) * (tt >= tj)
        return _out((q, qd, qdd), scalar)

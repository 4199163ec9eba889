"""Membership functions: small frozen dataclasses with a vectorised ``__call__``.

Every function maps a crisp value ``x`` (any shape, in the physical unit of the variable it
belongs to: rad, rad/s, V, ...) to a degree of membership in ``[0, 1]`` of the same shape.
The shapes are the textbook ones (Passino & Yurkovich, *Fuzzy Control*, 1998, ch. 2; Wang,
*A Course in Fuzzy Systems and Control*, 1997, ch. 3); the Gaussian is the set the seed-002
paper uses for its Lyapunov fuzzy PD (Table 2 and eq. (11)).

The piecewise-linear shapes expose their ``breakpoints`` so that a
:class:`~agents.fuzzy.variable.FuzzyVariable` can tabulate a whole partition once and evaluate
it by one interpolation (no Python loop over sets per call).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]

__all__ = [
    "Gaussian",
    "LeftShoulder",
    "MembershipFunction",
    "PiecewiseLinear",
    "Polyline",
    "RightShoulder",
    "TrapezoidBank",
    "Trapezoidal",
    "Triangular",
]


def _check_finite(name: str, **values: float) -> None:
    for key, value in values.items():
        if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer):
            raise TypeError(f"{name}: parameter {key}={value!r} must be a real number")
        if not math.isfinite(float(value)):
            raise ValueError(f"{name}: parameter {key}={value!r} must be finite")


def _check_ordered(name: str, **values: float) -> None:
    _check_finite(name, **values)
    keys = list(values)
    for lo, hi in itertools.pairwise(keys):
        if values[lo] > values[hi]:
            order = " <= ".join(keys)
            raise ValueError(
                f"{name}: parameters must satisfy {order}; got "
                + ", ".join(f"{k}={values[k]!r}" for k in keys)
            )
    if values[keys[0]] == values[keys[-1]]:
        raise ValueError(
            f"{name}: degenerate set, {keys[0]} == {keys[-1]} == {values[keys[0]]!r}; "
            f"need {keys[0]} < {keys[-1]}"
        )


@runtime_checkable
class MembershipFunction(Protocol):
    """A fuzzy set on the real line: ``mu = mf(x)`` with ``mu`` in ``[0, 1]``, shape of ``x``."""

    def __call__(self, x: ArrayLike) -> Array: ...

    @property
    def peak(self) -> float:
        """A point of full membership [unit of the variable] (the centre used by centre-average)."""
        ...


@runtime_checkable
class PiecewiseLinear(MembershipFunction, Protocol):
    """A membership function that is linear between its ``breakpoints`` and constant outside them."""

    @property
    def breakpoints(self) -> tuple[tuple[float, float], ...]:
        """``((x0, mu0), (x1, mu1), ...)`` with ``x`` non-decreasing; constant beyond both ends."""
        ...


def _ramp_up(x: Array, a: float, b: float) -> Array:
    """0 for x <= a, 1 for x >= b, linear between (a vertical edge when a == b)."""
    if a == b:
        return (x >= a).astype(np.float64)
    return np.clip((x - a) / (b - a), 0.0, 1.0)


def _ramp_down(x: Array, c: float, d: float) -> Array:
    """1 for x <= c, 0 for x >= d, linear between (a vertical edge when c == d)."""
    if c == d:
        return (x <= d).astype(np.float64)
    return np.clip((d - x) / (d - c), 0.0, 1.0)


@dataclass(frozen=True, slots=True)
class Triangular:
    """Triangle with feet ``a``, ``c`` and peak ``b`` (``a <= b <= c``, ``a < c``).

    ``a == b`` or ``b == c`` give a right-angled triangle (a vertical edge at the peak).
    """

    a: float
    b: float
    c: float

    def __post_init__(self) -> None:
        _check_ordered("Triangular", a=self.a, b=self.b, c=self.c)

    def __call__(self, x: ArrayLike) -> Array:
        x = np.asarray(x, dtype=np.float64)
        return np.minimum(_ramp_up(x, self.a, self.b), _ramp_down(x, self.b, self.c))

    @property
    def peak(self) -> float:
        return float(self.b)

    @property
    def breakpoints(self) -> tuple[tuple[float, float], ...]:
        return ((self.a, 0.0), (self.b, 1.0), (self.c, 0.0))


@dataclass(frozen=True, slots=True)
class Trapezoidal:
    """Trapezoid with feet ``a``, ``d`` and plateau ``[b, c]`` (``a <= b <= c <= d``, ``a < d``)."""

    a: float
    b: float
    c: float
    d: float

    def __post_init__(self) -> None:
        _check_ordered("Trapezoidal", a=self.a, b=self.b, c=self.c, d=self.d)

    def __call__(self, x: ArrayLike) -> Array:
        x = np.asarray(x, dtype=np.float64)
        return np.minimum(_ramp_up(x, self.a, self.b), _ramp_down(x, self.c, self.d))

    @property
    def peak(self) -> float:
        return 0.5 * (float(self.b) + float(self.c))

    @property
    def breakpoints(self) -> tuple[tuple[float, float], ...]:
        return ((self.a, 0.0), (self.b, 1.0), (self.c, 1.0), (self.d, 0.0))


@dataclass(frozen=True, slots=True)
class LeftShoulder:
    """Open to the left: 1 for ``x <= a``, falling linearly to 0 at ``b`` (``a < b``).

    The usual left end of a partition ("negative big"): every reading below the universe
    keeps full membership instead of dropping to zero.
    """

    a: float
    b: float

    def __post_init__(self) -> None:
        _check_ordered("LeftShoulder", a=self.a, b=self.b)

    def __call__(self, x: ArrayLike) -> Array:
        return _ramp_down(np.asarray(x, dtype=np.float64), self.a, self.b)

    @property
    def peak(self) -> float:
        return float(self.a)

    @property
    def breakpoints(self) -> tuple[tuple[float, float], ...]:
        return ((self.a, 1.0), (self.b, 0.0))


@dataclass(frozen=True, slots=True)
class RightShoulder:
    """Open to the right: 0 for ``x <= a``, rising linearly to 1 at ``b`` and staying there (``a < b``)."""

    a: float
    b: float

    def __post_init__(self) -> None:
        _check_ordered("RightShoulder", a=self.a, b=self.b)

    def __call__(self, x: ArrayLike) -> Array:
        return _ramp_up(np.asarray(x, dtype=np.float64), self.a, self.b)

    @property
    def peak(self) -> float:
        return float(self.b)

    @property
    def breakpoints(self) -> tuple[tuple[float, float], ...]:
        return ((self.a, 0.0), (self.b, 1.0))


@dataclass(frozen=True, slots=True)
class Polyline:
    """A set given by its grades at breakpoints: ``points = ((x0, mu0), (x1, mu1), ...)`` with ``x``
    strictly increasing and every grade in ``[0, 1]``, linear in between and constant beyond both
    ends — for sets a paper prints as a table of grades (seed 003, Table 4.1), which need not be
    triangles. ``peak`` is the first point of the largest grade.
    """

    points: tuple[tuple[float, float], ...]

    def __post_init__(self) -> None:
        try:
            pts = tuple((float(x), float(mu)) for x, mu in self.points)
        except (TypeError, ValueError) as exc:
            raise TypeError(f"Polyline: points={self.points!r} must be pairs (x, grade)") from exc
        if len(pts) < 2:
            raise ValueError(f"Polyline: need >= 2 points, got {len(pts)}")
        xs, mus = [p[0] for p in pts], [p[1] for p in pts]
        if not all(map(math.isfinite, xs + mus)):
            raise ValueError(f"Polyline: points must be finite, got {pts}")
        if any(x1 <= x0 for x0, x1 in itertools.pairwise(xs)):
            raise ValueError(f"Polyline: breakpoints x must be strictly increasing, got {xs}")
        if any(not 0.0 <= mu <= 1.0 for mu in mus) or max(mus) == 0.0:
            raise ValueError(f"Polyline: grades must lie in [0, 1], not all 0; got {mus}")
        object.__setattr__(self, "points", pts)

    def __call__(self, x: ArrayLike) -> Array:
        xs, mus = zip(*self.points, strict=True)
        return np.interp(np.asarray(x, dtype=np.float64), xs, mus)

    @property
    def peak(self) -> float:
        grades = [mu for _, mu in self.points]
        return self.points[grades.index(max(grades))][0]

    @property
    def breakpoints(self) -> tuple[tuple[float, float], ...]:
        return self.points


@dataclass(frozen=True, slots=True)
class Gaussian:
    """Gaussian ``exp(-(x - mean)² / (2 sigma²))`` with ``sigma > 0`` (same unit as ``x``).

    The seed-002 paper (section 4) writes its sets as ``G(x, a) = exp(-(x - a)²)``, i.e.
    ``sigma = 1/sqrt(2)`` in the paper's normalised error; here the width is explicit.
    """

    mean: float
    sigma: float

    def __post_init__(self) -> None:
        _check_finite("Gaussian", mean=self.mean, sigma=self.sigma)
        if self.sigma <= 0.0:
            raise ValueError(f"Gaussian: sigma={self.sigma!r} must be > 0")

    def __call__(self, x: ArrayLike) -> Array:
        z = (np.asarray(x, dtype=np.float64) - self.mean) / self.sigma
        return np.exp(-0.5 * z * z)

    @property
    def peak(self) -> float:
        return float(self.mean)


class TrapezoidBank:
    """Many trapezoids evaluated at once: the array form of :class:`Trapezoidal`,
    :class:`LeftShoulder` and :class:`RightShoulder` (the same arithmetic, element by element).

    Args:
        corners: corners ``a <= b <= c <= d`` per set: ``(n_sets, 4)`` for sets on one axis, or
            ``(n_rules, n_inputs, 4)`` for rules that each carry their own set per input (seed 001).
            ``a = −inf`` opens the left side (membership 1 for every x <= c, as a left shoulder),
            ``d = +inf`` the right side; ``a == b`` / ``c == d`` are vertical edges, as in
            :class:`Trapezoidal`.

    ``bank(x)``: ``x`` of any shape → ``(..., n_sets)``; or ``x`` ``(..., n_inputs)`` →
    ``(..., n_rules, n_inputs)``; memberships in [0, 1].
    """

    def __init__(self, corners: ArrayLike) -> None:
        c = np.array(corners, dtype=np.float64)
        if c.ndim not in (2, 3) or c.shape[-1] != 4:
            raise ValueError(
                f"TrapezoidBank: corners must have shape (n_sets, 4) or (n_rules, n_inputs, 4), got {c.shape}"
            )
        a, b, cc, d = (c[..., i] for i in range(4))
        if np.any(np.isnan(c)) or not (np.all(a <= b) and np.all(b <= cc) and np.all(cc <= d)):
            raise ValueError("TrapezoidBank: corners must satisfy a <= b <= c <= d, without NaN")
        if not (np.all(np.isfinite(b) | ~np.isfinite(a)) and np.all(np.isfinite(cc) | ~np.isfinite(d))):
            raise ValueError("TrapezoidBank: b (c) may be infinite only on an open left (right) side")
        self.corners = c
        self._vert_l = np.isfinite(a) & (a == b)
        self._vert_r = np.isfinite(d) & (cc == d)
        # An open side keeps its infinite corner with width 1: (x + inf) / 1 clips to 1 for every
        # finite x, so shoulders need no pass of their own; a vertical edge gets width 1 and a step.
        plain_l, plain_r = np.isfinite(a) & ~self._vert_l, np.isfinite(d) & ~self._vert_r
        with np.errstate(invalid="ignore"):  # inf − inf on open sides, not used
            self._width_l, self._width_r = np.where(plain_l, b - a, 1.0), np.where(plain_r, d - cc, 1.0)
        self._a, self._d = a.copy(), d.copy()
        self._any_vert_l, self._any_vert_r = bool(self._vert_l.any()), bool(self._vert_r.any())

    def __call__(self, x: ArrayLike) -> Array:
        x = np.asarray(x, dtype=np.float64)
        xe = x[..., None, :] if self.corners.ndim == 3 else x[..., None]
        rise = xe - self._a  # in place from here on: this is the hot loop of a fuzzy model's evaluation
        rise /= self._width_l
        np.clip(rise, 0.0, 1.0, out=rise)
        if self._any_vert_l:
            rise = np.where(self._vert_l, (xe >= self._a).astype(np.float64), rise)
        fall = self._d - xe
        fall /= self._width_r
        np.clip(fall, 0.0, 1.0, out=fall)
        if self._any_vert_r:
            fall = np.where(self._vert_r, (xe <= self._d).astype(np.float64), fall)
        return np.minimum(rise, fall, out=rise)

"""Linguistic variables: named fuzzy sets over a bounded universe of discourse.

A :class:`FuzzyVariable` evaluates *all* its sets at once, ``memberships(x) -> (..., n_sets)``,
with a fixed number of numpy operations whatever the number of sets:

* continuous piecewise-linear sets (triangles, trapezoids, shoulders) are tabulated at the
  union of their breakpoints once; each call is then one interpolation (each set is exactly
  linear between consecutive union breakpoints, so this is exact, not an approximation);
* Gaussian sets are evaluated as one stacked ``exp``;
* anything else (sets with a vertical edge, user callables) falls back to calling each set.

References: Wang, *A Course in Fuzzy Systems and Control* (1997), ch. 3 (linguistic
variables, complete partitions); Passino & Yurkovich, *Fuzzy Control* (1998), ch. 2.
"""

from __future__ import annotations

import bisect
import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np
from numpy.typing import ArrayLike, NDArray

from agents.fuzzy.membership import (
    Gaussian,
    LeftShoulder,
    MembershipFunction,
    RightShoulder,
    Triangular,
)

Array = NDArray[np.float64]

__all__ = ["FuzzyVariable", "default_set_names", "partition_segment", "partition_segments", "uniform_triangular"]

_DEFAULT_NAMES: dict[int, tuple[str, ...]] = {
    2: ("N", "P"),
    3: ("N", "Z", "P"),
    5: ("NB", "NS", "ZE", "PS", "PB"),
    7: ("NB", "NM", "NS", "ZE", "PS", "PM", "PB"),
}


def default_set_names(n: int) -> tuple[str, ...]:
    """Conventional labels for ``n`` ordered sets (NB … PB for 5 and 7; ``S0 … S{n-1}`` otherwise)."""
    return _DEFAULT_NAMES.get(n, tuple(f"S{i}" for i in range(n)))


def partition_segment(breakpoints: Sequence[float], x: float) -> tuple[int, float]:
    """The interval ``[b_k, b_k+1]`` of the sorted ``breakpoints`` (≥ 2) that holds ``x``, clamped to
    their range, and the fraction ``t = (x − b_k) / (b_k+1 − b_k)`` ∈ [0, 1] of the way along it.

    For a triangular partition with these centres (:func:`uniform_triangular`) the two active sets
    are k and k+1, with memberships 1 − t and t; for any piecewise-linear variable tabulated at these
    breakpoints the memberships are (1 − t)·μ(b_k) + t·μ(b_k+1). One Python float, no numpy.
    """
    if x <= breakpoints[0]:
        return 0, 0.0
    last = len(breakpoints) - 2
    if x >= breakpoints[-1]:
        return last, 1.0
    k = bisect.bisect_right(breakpoints, x) - 1  # <= last, since x < breakpoints[-1]
    return k, (x - breakpoints[k]) / (breakpoints[k + 1] - breakpoints[k])


def partition_segments(breakpoints: ArrayLike, x: ArrayLike) -> tuple[NDArray[np.intp], Array]:
    """:func:`partition_segment` for an array ``x`` (any shape): interval indices and fractions."""
    b = np.asarray(breakpoints, dtype=np.float64)
    xc = np.clip(np.asarray(x, dtype=np.float64), b[0], b[-1])
    k = np.clip(np.searchsorted(b, xc, side="right") - 1, 0, b.size - 2)
    return k, (xc - b[k]) / (b[k + 1] - b[k])


def _continuous_breakpoints(mf: MembershipFunction) -> tuple[tuple[float, float], ...] | None:
    """The breakpoints of a *continuous* piecewise-linear set, else ``None`` (use direct calls)."""
    bps = getattr(mf, "breakpoints", None)
    if bps is None:
        return None
    xs = [float(p[0]) for p in bps]
    if any(x1 == x0 for x0, x1 in itertools.pairwise(xs)):
        return None  # vertical edge: a jump that interpolation cannot represent at the jump point
    return tuple(bps)


@dataclass(frozen=True, eq=False)
class FuzzyVariable:
    """A named partition: ordered fuzzy sets over the universe ``[low, high]`` (physical unit).

    Args:
        name: variable name used by rules (e.g. ``"e_p"``).
        universe: ``(low, high)`` with ``low < high``, both finite. Rule bases clip crisp inputs
            into this interval (the usual input saturation of fuzzy controllers); Mamdani
            inference discretises an output variable on it.
        sets: ordered mapping set name → membership function (at least one set).
    """

    name: str
    universe: tuple[float, float]
    sets: Mapping[str, MembershipFunction]
    _lin_idx: tuple[int, ...] = field(init=False, repr=False)
    _bp_x: Array = field(init=False, repr=False)
    _bp_x_list: list[float] = field(init=False, repr=False)
    _table: Array = field(init=False, repr=False)
    _tabulated: bool = field(init=False, repr=False)
    _bp_width: list[float] = field(init=False, repr=False)
    _sum_change: list[float] = field(init=False, repr=False)
    _table_sum: list[float] = field(init=False, repr=False)
    _gauss_idx: tuple[int, ...] = field(init=False, repr=False)
    _gauss_mean: Array = field(init=False, repr=False)
    _gauss_inv_sigma: Array = field(init=False, repr=False)
    _other_idx: tuple[int, ...] = field(init=False, repr=False)
    _gauss_pairs: tuple[tuple[float, float], ...] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise TypeError(f"FuzzyVariable: name={self.name!r} must be a non-empty str")
        try:
            low, high = (float(v) for v in self.universe)
        except (TypeError, ValueError) as exc:
            raise TypeError(
                f"FuzzyVariable {self.name!r}: universe={self.universe!r} must be a pair (low, high)"
            ) from exc
        if not (math.isfinite(low) and math.isfinite(high)) or not low < high:
            raise ValueError(
                f"FuzzyVariable {self.name!r}: universe={self.universe!r} is empty or degenerate; "
                "need finite low < high"
            )
        if not isinstance(self.sets, Mapping) or len(self.sets) == 0:
            raise ValueError(f"FuzzyVariable {self.name!r}: sets must be a non-empty mapping name -> MF")
        for key, mf in self.sets.items():
            if not isinstance(key, str) or not key:
                raise TypeError(f"FuzzyVariable {self.name!r}: set name {key!r} must be a non-empty str")
            if not callable(mf):
                raise TypeError(f"FuzzyVariable {self.name!r}: set {key!r}={mf!r} is not callable")
        sets = MappingProxyType(dict(self.sets))
        object.__setattr__(self, "universe", (low, high))
        object.__setattr__(self, "sets", sets)
        self._build_tables(list(sets.values()))

    def _build_tables(self, mfs: list[MembershipFunction]) -> None:
        lin, gauss, other = [], [], []
        for i, mf in enumerate(mfs):
            if _continuous_breakpoints(mf) is not None:
                lin.append(i)
            elif isinstance(mf, Gaussian):
                gauss.append(i)
            else:
                other.append(i)
        xs = sorted({float(p[0]) for i in lin for p in mfs[i].breakpoints})  # type: ignore[attr-defined]
        bp_x = np.asarray(xs, dtype=np.float64)
        table = np.stack([mfs[i](bp_x) for i in lin], axis=-1) if lin else np.zeros((len(xs), 0))
        slope = np.zeros_like(table)  # dμ/dx per segment (the last row: past the last breakpoint)
        if len(xs) > 1:
            slope[:-1] = np.diff(table, axis=0) / np.diff(bp_x)[:, None]
        set_ = object.__setattr__
        set_(self, "_lin_idx", tuple(lin))
        set_(self, "_bp_x", bp_x)
        set_(self, "_bp_x_list", xs)
        set_(self, "_table", table)
        set_(self, "_tabulated", len(lin) == len(mfs) and len(xs) >= 2)
        set_(self, "_bp_width", np.diff(bp_x).tolist())
        set_(self, "_table_sum", table.sum(axis=1).tolist())
        # change of Σ_sets μ across each segment (width × slope of the sum; 0 past the last breakpoint)
        set_(self, "_sum_change", (np.append(np.diff(bp_x), 0.0) * slope.sum(axis=1)).tolist())
        set_(self, "_gauss_idx", tuple(gauss))
        set_(self, "_gauss_mean", np.array([mfs[i].mean for i in gauss], dtype=np.float64))  # type: ignore[attr-defined]
        set_(self, "_gauss_inv_sigma", np.array([1.0 / mfs[i].sigma for i in gauss], dtype=np.float64))  # type: ignore[attr-defined]
        set_(self, "_other_idx", tuple(other))
        only_few_gauss = len(gauss) == len(mfs) <= 8
        pairs = (
            tuple((float(mfs[i].mean), 1.0 / float(mfs[i].sigma)) for i in gauss) if only_few_gauss else ()
        )  # type: ignore[attr-defined]
        set_(self, "_gauss_pairs", pairs)

    # ------------------------------------------------------------------ inspection
    @property
    def names(self) -> tuple[str, ...]:
        """Set names in partition order."""
        return tuple(self.sets)

    @property
    def n_sets(self) -> int:
        return len(self.sets)

    @property
    def peaks(self) -> Array:
        """Points of full membership of each set [unit of the variable]."""
        return np.array([mf.peak for mf in self.sets.values()], dtype=np.float64)

    def index(self, set_name: str) -> int:
        """Position of ``set_name`` in the partition; unknown names raise ``ValueError``."""
        try:
            return self.names.index(set_name)
        except ValueError:
            raise ValueError(
                f"variable {self.name!r} has no fuzzy set {set_name!r}; allowed: {list(self.names)}"
            ) from None

    def __getitem__(self, set_name: str) -> MembershipFunction:
        return self.sets[self.names[self.index(set_name)]]

    # ------------------------------------------------------------------ evaluation
    def memberships(self, x: ArrayLike) -> Array:
        """Degrees of membership of ``x`` (any shape) in every set: shape ``(*x.shape, n_sets)``.

        ``x`` is *not* clipped to the universe here (rule bases do that).
        """
        x = np.asarray(x, dtype=np.float64)
        if len(self._lin_idx) == self.n_sets:
            return self._linear(x)
        out = np.empty((*x.shape, self.n_sets), dtype=np.float64)
        if self._lin_idx:
            out[..., list(self._lin_idx)] = self._linear(x)
        if self._gauss_idx:
            z = (x[..., None] - self._gauss_mean) * self._gauss_inv_sigma
            out[..., list(self._gauss_idx)] = np.exp(-0.5 * z * z)
        mfs = list(self.sets.values())
        for i in self._other_idx:
            out[..., i] = mfs[i](x)
        return out

    def memberships_scalar(self, x: float) -> Array:
        """Fast path of :meth:`memberships` for one Python float: shape ``(n_sets,)``."""
        if self._tabulated:
            xs = self._bp_x_list
            if x <= xs[0]:
                return self._table[0].copy()
            if x >= xs[-1]:
                return self._table[-1].copy()
            k = bisect.bisect_right(xs, x) - 1
            t = (x - xs[k]) / self._bp_width[k]
            return (1.0 - t) * self._table[k] + t * self._table[k + 1]
        if len(self._gauss_idx) == self.n_sets:
            z = (x - self._gauss_mean) * self._gauss_inv_sigma
            return np.exp(-0.5 * z * z)
        return self.memberships(np.float64(x))

    def memberships_total_scalar(self, x: float) -> tuple[Array, float]:
        """``(memberships_scalar(x), their sum)`` — the sum without a numpy reduction when tabulated."""
        if self._tabulated:
            xs = self._bp_x_list
            if x <= xs[0]:
                return self._table[0].copy(), self._table_sum[0]
            if x >= xs[-1]:
                return self._table[-1].copy(), self._table_sum[-1]
            k = bisect.bisect_right(xs, x) - 1
            t = (x - xs[k]) / self._bp_width[k]
            mu = (1.0 - t) * self._table[k] + t * self._table[k + 1]
            return mu, self._table_sum[k] + t * self._sum_change[k]
        if self._gauss_pairs:  # few Gaussian sets: scalar math beats numpy's per-call overhead
            vals = [math.exp(-0.5 * ((x - m) * s) ** 2) for m, s in self._gauss_pairs]
            return np.array(vals), math.fsum(vals)
        mu = self.memberships_scalar(x)
        return mu, float(mu.sum())

    def _require_tabulated(self, what: str) -> None:
        if not self._tabulated:
            raise ValueError(f"variable {self.name!r}: {what} needs every set piecewise linear and continuous")

    def segment(self, x: float) -> tuple[int, float]:
        """The breakpoint interval holding one Python float ``x`` and the fraction along it
        (:func:`partition_segment` over the union of the sets' breakpoints); piecewise-linear
        variables only. For :func:`uniform_triangular` the active sets are k, k+1 (grades 1 − t, t)."""
        self._require_tabulated("segment")
        return partition_segment(self._bp_x_list, x)

    def normalised_memberships_of(self, values: Sequence[float]) -> Array:
        """Memberships of several Python floats, each row divided by its sum: ``(len(values), n_sets)``.

        The fast path of a controller that fuzzifies a handful of scalars per step (seed 003's 2n
        normalised inputs): each value becomes a row of interpolation weights on the breakpoints,
        ((1 − t)/S, t/S) at (b_k, b_k+1) (:func:`partition_segment`, inlined: this runs every control
        step) with S = Σ_sets μ(x), linear in x within a segment, and one product with the tabulated
        grades gives all rows. Piecewise-linear variables only.
        """
        if not self._tabulated:
            self._require_tabulated("normalised_memberships_of")
        xs, widths, sums, deltas = self._bp_x_list, self._bp_width, self._table_sum, self._sum_change
        first, end, last = xs[0], xs[-1], len(xs) - 2
        hat = np.zeros((len(values), len(xs)))
        for row, x in enumerate(values):
            if x <= first:
                k, t = 0, 0.0
            elif x >= end:
                k, t = last, 1.0
            else:  # xs[0] < x < xs[-1]: k <= last
                k = bisect.bisect_right(xs, x) - 1
                t = (x - xs[k]) / widths[k]
            inv = 1.0 / (sums[k] + t * deltas[k])
            hat[row, k] = (1.0 - t) * inv
            hat[row, k + 1] = t * inv
        return hat @ self._table

    def normalised_memberships_batch(self, values: Array) -> Array:
        """:meth:`normalised_memberships_of` for a float64 array ``values`` of any shape, vectorised:
        ``values.shape + (n_sets,)``, equal bit for bit to the scalar path's rows (the same operations in
        the same order per value; a batched controller relies on it, ``tests/agents/test_sofc_batch.py``)."""
        if not self._tabulated:
            self._require_tabulated("normalised_memberships_batch")
        x = np.asarray(values, dtype=np.float64)
        if not np.all(np.isfinite(x)):
            bad = x[~np.isfinite(x)][:3].tolist()
            raise ValueError(f"{self.name}: normalised_memberships_batch needs finite values, got {bad}")
        flat = x.reshape(-1)
        xs, last = self._bp_x, len(self._bp_x_list) - 2
        widths, sums, deltas = (np.asarray(a) for a in (self._bp_width, self._table_sum, self._sum_change))
        below, above = flat <= xs[0], flat >= xs[-1]
        k = np.clip(np.searchsorted(xs, flat, side="right") - 1, 0, last)  # bisect_right − 1 inside the range
        k[below], k[above] = 0, last
        t = (flat - xs[k]) / widths[k]
        t[below], t[above] = 0.0, 1.0
        inv = 1.0 / (sums[k] + t * deltas[k])
        hat = np.zeros((flat.shape[0], len(xs)))
        rows = np.arange(flat.shape[0])
        hat[rows, k] = (1.0 - t) * inv
        hat[rows, k + 1] = t * inv
        return (hat @ self._table).reshape(*x.shape, self._table.shape[1])

    def _linear(self, x: Array) -> Array:
        """The piecewise-linear sets at ``x``: (1 − t)·μ(b_k) + t·μ(b_k+1) on the breakpoint interval
        k holding x (:func:`partition_segments`) — exact at every breakpoint, and for a triangular
        partition exactly the grades 1 − t and t."""
        k, t = partition_segments(self._bp_x, x)
        t = t[..., None]
        return (1.0 - t) * self._table[k] + t * self._table[k + 1]


def uniform_triangular(
    name: str,
    centres: Sequence[float] | ArrayLike,
    universe: tuple[float, float] | None = None,
    set_names: Sequence[str] | None = None,
) -> FuzzyVariable:
    """A complete triangular partition with shouldered ends from the set ``centres``.

    Interior set ``i`` is ``Triangular(c[i-1], c[i], c[i+1])``; the first set is
    ``LeftShoulder(c[0], c[1])`` and the last ``RightShoulder(c[-2], c[-1])``, so memberships sum
    to 1 everywhere (a Ruspini partition) and saturate beyond the end centres. This is the
    partition of the seed-004 adaptive fuzzy controller (5 sets per input) and of most
    textbook fuzzy PD tables.

    Args:
        name: variable name.
        centres: at least 2 strictly increasing finite centres [unit of the variable].
        universe: ``(low, high)``; default ``(centres[0], centres[-1])``.
        set_names: names in order; default :func:`default_set_names`.
    """
    c = np.asarray(centres, dtype=np.float64)
    if c.ndim != 1 or c.size < 2:
        raise ValueError(f"uniform_triangular {name!r}: need >= 2 centres in a 1-D sequence, got {centres!r}")
    if not np.all(np.isfinite(c)) or not np.all(np.diff(c) > 0):
        raise ValueError(
            f"uniform_triangular {name!r}: centres {c.tolist()} must be finite and strictly increasing"
        )
    names = tuple(set_names) if set_names is not None else default_set_names(c.size)
    if len(names) != c.size or len(set(names)) != c.size:
        raise ValueError(
            f"uniform_triangular {name!r}: set_names {list(names)} must be {c.size} distinct names"
        )
    v = c.tolist()
    mfs: list[MembershipFunction] = [LeftShoulder(v[0], v[1])]
    mfs += [Triangular(v[i - 1], v[i], v[i + 1]) for i in range(1, len(v) - 1)]
    mfs.append(RightShoulder(v[-2], v[-1]))
    return FuzzyVariable(name, universe or (v[0], v[-1]), dict(zip(names, mfs, strict=True)))

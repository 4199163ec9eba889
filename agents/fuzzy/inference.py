"""Inference and defuzzification: Takagi–Sugeno (centre-average) and Mamdani (max / centroid).

* :class:`SugenoSystem` — ``y = Σ_r w_r(x) y_r(x) / Σ_r w_r(x)`` with singleton consequents
  ``y_r = c_r`` (order 0, the "centre-average defuzzifier" of Wang 1997, eq. 9.1, which is
  also the centre of gravity of singleton output sets) or first-order
  ``y_r = p_r0 + p_r · x`` (Takagi & Sugeno 1985). The consequent array is public and may be
  updated in place or replaced, which is what adaptive laws do (seed 004: θ̇ = −γ ξ(x) eᵀPb).
* :class:`MamdaniSystem` — each rule clips (``min``) or scales (``product``) its output set,
  the rule outputs are aggregated by ``max`` on a discretised output universe and defuzzified
  by centre of gravity (Mamdani & Assilian 1975). The centroid is the exact centroid of the
  piecewise-linear interpolant of the samples — the same quantity ``skfuzzy.defuzz(...,
  "centroid")`` computes — evaluated as two dot products.

One call evaluates one input ``(n_inputs,)`` (→ a float, or ``(n_out,)``) or a batch
``(N, n_inputs)`` (→ ``(N,)`` or ``(N, n_out)``). Where no rule fires the output is
``empty_value`` (NaN unless set).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from agents.fuzzy.rules import GridRuleBase, ListRuleBase, RuleBase, TNorm
from agents.fuzzy.variable import FuzzyVariable

Array = NDArray[np.float64]
Implication = Literal["min", "product"]

__all__ = ["MamdaniSystem", "Rule", "SugenoSystem", "centre_average", "centroid", "centroid_weights"]


@dataclass(frozen=True)
class Rule:
    """``IF x_i is antecedent[x_i] AND ... THEN y is consequent`` (with a rule ``weight`` ≥ 0).

    ``consequent`` is an output set name (Mamdani) or a number / vector (Sugeno order 0).
    """

    antecedent: Mapping[str, str]
    consequent: str | float | Sequence[float]
    weight: float = field(default=1.0)


def centre_average(weights: ArrayLike, centres: ArrayLike, empty_value: float = math.nan) -> Array:
    """``Σ w_r c_r / Σ w_r`` over the last axis of ``weights`` (``centres``: ``(n_rules,)``)."""
    w = np.asarray(weights, dtype=np.float64)
    den = w.sum(axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        out = (w @ np.asarray(centres, dtype=np.float64)) / den
    return np.where(den > 0, out, empty_value)


def centroid_weights(points: Array) -> tuple[Array, Array]:
    """Weights ``(moment, area)`` such that, for samples ``mu`` at sorted ``points``,
    ``mu @ area`` and ``mu @ moment`` are the area and first moment of the linear interpolant.

    Per segment of width h: area h(μ₀+μ₁)/2, moment h/6·(μ₀(2x₀+x₁) + μ₁(x₀+2x₁)).
    """
    x = np.asarray(points, dtype=np.float64)
    h = np.diff(x)
    area = np.zeros_like(x)
    moment = np.zeros_like(x)
    area[:-1] += h / 2
    area[1:] += h / 2
    moment[:-1] += h / 6 * (2 * x[:-1] + x[1:])
    moment[1:] += h / 6 * (x[:-1] + 2 * x[1:])
    return moment, area


def centroid(points: ArrayLike, mu: ArrayLike, empty_value: float = math.nan) -> Array:
    """Centre of gravity of membership samples ``mu`` (last axis) on sorted ``points`` [unit of y]."""
    x = np.asarray(points, dtype=np.float64)
    m = np.asarray(mu, dtype=np.float64)
    if x.ndim != 1 or x.size < 2 or m.shape[-1:] != x.shape or not np.all(np.diff(x) > 0):
        raise ValueError(
            f"centroid: points must be >= 2 increasing values matching mu's last axis; "
            f"got points {x.shape}, mu {m.shape}"
        )
    moment, area = centroid_weights(x)
    den = m @ area
    with np.errstate(invalid="ignore", divide="ignore"):
        out = (m @ moment) / den
    return np.where(den > 0, out, empty_value)


def _rules_to_base(inputs: Sequence[FuzzyVariable], rules: Sequence[Rule], tnorm: TNorm) -> ListRuleBase:
    for r, rule in enumerate(rules):
        if not isinstance(rule, Rule):
            raise TypeError(f"rule {r}: expected agents.fuzzy.Rule, got {type(rule).__name__}")
    return ListRuleBase(inputs, [r.antecedent for r in rules], tnorm, [r.weight for r in rules])


class SugenoSystem:
    """Takagi–Sugeno fuzzy system of order 0 (singleton consequents) or 1 (affine consequents).

    Args:
        rule_base: a :class:`GridRuleBase` or :class:`ListRuleBase`.
        consequents: order 0: ``(n_rules,)`` or ``(n_rules, n_out)`` (for a grid also the table
            shape ``(n_1, ..., n_k[, n_out])``); order 1: ``(n_rules, n_inputs + 1)`` or
            ``(n_rules, n_out, n_inputs + 1)`` with the constant term first.
        order: 0 or 1.
        empty_value: output where no rule fires.
    """

    def __init__(
        self,
        rule_base: RuleBase,
        consequents: ArrayLike,
        order: Literal[0, 1] = 0,
        empty_value: float = math.nan,
    ) -> None:
        if not isinstance(rule_base, RuleBase):
            raise TypeError(
                f"rule_base must be a GridRuleBase or ListRuleBase, got {type(rule_base).__name__}"
            )
        if order not in (0, 1):
            raise ValueError(f"order={order!r} not supported; allowed: 0 or 1")
        self.rule_base = rule_base
        self.order = order
        self.empty_value = float(empty_value)
        self.consequents = consequents  # type: ignore[assignment]

    @classmethod
    def from_rules(
        cls, inputs: Sequence[FuzzyVariable], rules: Sequence[Rule], tnorm: TNorm = "product", **kw: float
    ) -> SugenoSystem:
        """Order-0 system from explicit :class:`Rule` objects with numeric consequents."""
        return cls(_rules_to_base(inputs, rules, tnorm), [r.consequent for r in rules], **kw)  # type: ignore[arg-type]

    @property
    def consequents(self) -> Array:
        """The consequent array ``(n_rules, ...)`` [output unit]; edit in place or assign anew."""
        return self._c

    @consequents.setter
    def consequents(self, value: ArrayLike) -> None:
        c = np.array(value, dtype=np.float64)  # always a private copy
        nr, rb = self.rule_base.n_rules, self.rule_base
        if isinstance(rb, GridRuleBase) and c.shape[: len(rb.shape)] == rb.shape and len(rb.shape) > 1:
            c = c.reshape(nr, *c.shape[len(rb.shape) :])
        if self.order == 0:
            ok = c.ndim in (1, 2) and c.shape[0] == nr
            want = f"({nr},) or ({nr}, n_out)"
        else:
            ok = c.ndim in (2, 3) and c.shape[0] == nr and c.shape[-1] == rb.n_inputs + 1
            want = f"({nr}, {rb.n_inputs + 1}) or ({nr}, n_out, {rb.n_inputs + 1})"
        if not ok:
            raise ValueError(
                f"consequents shape {c.shape} not allowed for order {self.order}; expected {want}"
            )
        if not np.all(np.isfinite(c)):
            raise ValueError("consequents must be finite")
        self._c = np.ascontiguousarray(c)

    def __call__(self, x: ArrayLike) -> Array | float:
        """Crisp output for one input ``(n_inputs,)`` or a batch ``(N, n_inputs)``."""
        rb = self.rule_base
        if self.order == 0 and np.ndim(x) == 1:
            num, den = rb.weighted_sums_single(rb.clip_single(x), self._c)
            if den > 0.0:
                return num / den if np.ndim(num) else float(num) / den
            return self.empty_value if self._c.ndim == 1 else np.full(self._c.shape[1:], self.empty_value)
        arr, single = rb.check_input(x)
        if self.order == 0:
            num, den = rb.weighted_sums(arr, self._c)
        else:
            w = rb._firing(arr)
            y_r = self._c[..., 0] + np.einsum("nk,r...k->nr...", arr, self._c[..., 1:])
            num, den = np.einsum("nr,nr...->n...", w, y_r), w.sum(axis=-1)
        den_b = den.reshape(den.shape + (1,) * (num.ndim - 1))
        with np.errstate(invalid="ignore", divide="ignore"):
            out = np.where(den_b > 0, num / den_b, self.empty_value)
        return out[0] if single else out

    evaluate = __call__


class MamdaniSystem:
    """Mamdani fuzzy system: min/product implication, max aggregation, centre of gravity.

    Args:
        rule_base: the antecedents.
        output: the output variable; its universe is sampled at ``resolution`` points.
        consequents: per rule, an output set name or index (array ``(n_rules,)`` of int after
            construction; assign to change rules, as self-organising controllers do).
        implication: ``"min"`` (clipping, the Mamdani/skfuzzy default) or ``"product"`` (scaling).
        resolution: number of samples of the output universe (≥ 2).
        empty_value: output where no rule fires.
    """

    def __init__(
        self,
        rule_base: RuleBase,
        output: FuzzyVariable,
        consequents: Sequence[str | int] | ArrayLike,
        implication: Implication = "min",
        resolution: int = 1001,
        empty_value: float = math.nan,
    ) -> None:
        if not isinstance(rule_base, RuleBase):
            raise TypeError(
                f"rule_base must be a GridRuleBase or ListRuleBase, got {type(rule_base).__name__}"
            )
        if not isinstance(output, FuzzyVariable):
            raise TypeError(f"output must be a FuzzyVariable, got {type(output).__name__}")
        if implication not in ("min", "product"):
            raise ValueError(f"implication={implication!r} not supported; allowed: ['min', 'product']")
        if isinstance(resolution, bool) or not isinstance(resolution, int) or resolution < 2:
            raise ValueError(f"resolution={resolution!r} must be an int >= 2")
        self.rule_base = rule_base
        self.output = output
        self.implication = implication
        self.empty_value = float(empty_value)
        self.points = np.linspace(*output.universe, resolution)
        self._mf = output.memberships(self.points).T  # (n_sets, n_points)
        self._moment, self._area = centroid_weights(self.points)
        self.consequents = consequents  # type: ignore[assignment]

    @classmethod
    def from_rules(
        cls,
        inputs: Sequence[FuzzyVariable],
        output: FuzzyVariable,
        rules: Sequence[Rule],
        tnorm: TNorm = "min",
        **kw: object,
    ) -> MamdaniSystem:
        """System from explicit :class:`Rule` objects naming output sets."""
        return cls(_rules_to_base(inputs, rules, tnorm), output, [r.consequent for r in rules], **kw)  # type: ignore[arg-type]

    @property
    def consequents(self) -> NDArray[np.intp]:
        """Output-set index of each rule ``(n_rules,)``."""
        return self._ci

    @consequents.setter
    def consequents(self, value: Sequence[str | int] | ArrayLike) -> None:
        items = list(np.asarray(value).reshape(-1)) if not isinstance(value, list | tuple) else list(value)
        if len(items) != self.rule_base.n_rules:
            raise ValueError(f"need {self.rule_base.n_rules} consequents (one per rule), got {len(items)}")
        idx = np.empty(len(items), dtype=np.intp)
        for r, item in enumerate(items):
            if isinstance(item, str | np.str_):
                idx[r] = self.output.index(str(item))
            elif isinstance(item, int | np.integer) and 0 <= int(item) < self.output.n_sets:
                idx[r] = int(item)
            else:
                raise ValueError(
                    f"rule {r}: consequent {item!r} must be a set name of {self.output.name!r} "
                    f"{list(self.output.names)} or an index in [0, {self.output.n_sets})"
                )
        self._ci = idx
        self._mask = idx[:, None] == np.arange(self.output.n_sets)[None, :]

    def aggregate(self, x: ArrayLike) -> Array:
        """Aggregated output membership on :attr:`points`: ``(n_points,)`` or ``(N, n_points)``."""
        arr, single = self.rule_base.check_input(x)
        agg = np.concatenate([self._aggregate(arr[i : i + 512]) for i in range(0, arr.shape[0], 512)])
        return agg[0] if single else agg

    def _aggregate(self, arr: Array) -> Array:
        w = self.rule_base._firing(arr)  # (n, n_rules)
        strength = np.where(self._mask, w[:, :, None], 0.0).max(axis=1)  # (n, n_sets)
        if self.implication == "min":
            return np.minimum(strength[:, :, None], self._mf).max(axis=1)
        return (strength[:, :, None] * self._mf).max(axis=1)

    def __call__(self, x: ArrayLike) -> Array | float:
        """Crisp output [unit of the output variable] for one input or a batch."""
        arr, single = self.rule_base.check_input(x)
        out = np.empty(arr.shape[0])
        for i in range(0, arr.shape[0], 512):
            agg = self._aggregate(arr[i : i + 512])
            den = agg @ self._area
            with np.errstate(invalid="ignore", divide="ignore"):
                out[i : i + 512] = np.where(den > 0, (agg @ self._moment) / den, self.empty_value)
        return float(out[0]) if single else out

    evaluate = __call__

"""Rule bases: the antecedent side of a fuzzy system (which sets each rule combines, and how).

Three shapes cover every method of the project:

* :class:`GridRuleBase` — one rule per combination of input sets (C order: the first input
  varies slowest), the lookup-table rule base of fuzzy PD controllers, of the seed-003
  self-organizing table and of the seed-004 adaptive fuzzy systems (5 × 5 = 25 rules on each pair
  of inputs);
* :class:`ListRuleBase` — explicit rules naming sets by name, e.g. the four rules of the
  seed-002 Table 2, with optional don't-care inputs and rule weights;
* :class:`ClusterRuleBase` — every rule with its own trapezoid on every input, the antecedents of
  a fuzzy model identified by clustering (seed 001: each rule is a cluster projected on the inputs).

Both return firing strengths ``(..., n_rules)`` for one input ``(n_inputs,)`` or a batch
``(N, n_inputs)``, with a fixed number of numpy operations per *input* (never a Python loop over
rules). T-norms are the algebraic product and the minimum (Wang 1997, ch. 3; Zadeh 1973).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from types import MappingProxyType
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from agents.fuzzy.membership import TrapezoidBank
from agents.fuzzy.variable import FuzzyVariable

Array = NDArray[np.float64]
TNorm = Literal["product", "min"]

__all__ = ["ClusterRuleBase", "GridRuleBase", "ListRuleBase", "RuleBase", "TNorm"]

_TNORMS = ("product", "min")


class RuleBase:
    """Common machinery: input validation, clipping to the universes, t-norm, normalisation."""

    inputs: tuple[FuzzyVariable, ...]
    tnorm: TNorm

    def __init__(self, inputs: Sequence[FuzzyVariable], tnorm: TNorm = "product") -> None:
        inputs = tuple(inputs)
        if not inputs:
            raise ValueError("a rule base needs at least one input variable")
        for v in inputs:
            if not isinstance(v, FuzzyVariable):
                raise TypeError(f"rule-base inputs must be FuzzyVariable, got {type(v).__name__}")
        names = [v.name for v in inputs]
        if len(set(names)) != len(names):
            raise ValueError(f"input variable names must be distinct, got {names}")
        if tnorm not in _TNORMS:
            raise ValueError(f"tnorm={tnorm!r} not supported; allowed: {list(_TNORMS)}")
        self.inputs = inputs
        self.tnorm = tnorm
        self._low = np.array([v.universe[0] for v in inputs])
        self._high = np.array([v.universe[1] for v in inputs])
        self._bounds = [v.universe for v in inputs]

    @property
    def n_inputs(self) -> int:
        return len(self.inputs)

    @property
    def input_names(self) -> tuple[str, ...]:
        return tuple(v.name for v in self.inputs)

    @property
    def n_rules(self) -> int:
        raise NotImplementedError

    def check_input(self, x: ArrayLike) -> tuple[Array, bool]:
        """``x`` as a clipped float array ``(N, n_inputs)`` and whether it was a single input.

        Raises ``ValueError`` naming the shape when it is neither ``(n_inputs,)`` nor
        ``(N, n_inputs)``, and for non-finite values.
        """
        arr = np.asarray(x, dtype=np.float64)
        n = self.n_inputs
        if arr.ndim == 1 and arr.shape[0] == n:
            single = True
            arr = arr[None, :]
        elif arr.ndim == 2 and arr.shape[1] == n:
            single = False
        else:
            raise ValueError(
                f"input shape {arr.shape} not allowed; expected ({n},) or (N, {n}) "
                f"for inputs {list(self.input_names)}"
            )
        if not np.all(np.isfinite(arr)):
            raise ValueError(
                f"inputs must be finite, got {arr.tolist() if arr.size < 20 else 'non-finite values'}"
            )
        return np.clip(arr, self._low, self._high), single

    def memberships(self, x: ArrayLike) -> list[Array]:
        """Per-input membership arrays ``[(N, n_sets_i), ...]`` (or ``(n_sets_i,)`` for one input)."""
        arr, single = self.check_input(x)
        mus = [v.memberships(arr[:, i]) for i, v in enumerate(self.inputs)]
        return [m[0] for m in mus] if single else mus

    def _firing(self, arr: Array) -> Array:
        raise NotImplementedError

    def firing_strengths(self, x: ArrayLike) -> Array:
        """Rule firing strengths ``(n_rules,)`` or ``(N, n_rules)``, each in ``[0, 1]``."""
        arr, single = self.check_input(x)
        w = self._firing(arr)
        return w[0] if single else w

    def activations(self, x: ArrayLike) -> Array:
        """Normalised firing strengths (the fuzzy basis functions ξ(x), Wang 1997, eq. 9.6).

        They sum to 1 over the rules; where no rule fires they are all NaN.
        """
        arr, single = self.check_input(x)
        w = self._firing(arr)
        total = w.sum(axis=-1, keepdims=True)
        with np.errstate(invalid="ignore", divide="ignore"):
            phi = w / total
        return phi[0] if single else phi

    def weighted_sums(self, arr: Array, consequents: Array) -> tuple[Array, Array]:
        """``(Σ_r w_r c_r, Σ_r w_r)`` for a clipped batch ``arr`` ``(N, n_inputs)``.

        ``consequents`` is ``(n_rules,)`` or ``(n_rules, n_out)``; results are ``(N[, n_out])``, ``(N,)``.
        """
        w = self._firing(arr)
        return w @ consequents, w.sum(axis=-1)

    def weighted_sums_single(self, x: Sequence[float], consequents: Array) -> tuple[Array | float, float]:
        """Same as :meth:`weighted_sums` for one already-clipped input given as Python floats."""
        num, den = self.weighted_sums(np.asarray(x, dtype=np.float64)[None, :], consequents)
        return num[0], float(den[0])

    def clip_single(self, x: ArrayLike) -> list[float]:
        """Validate one input ``(n_inputs,)`` and clip it, as Python floats (cheap path)."""
        if type(x) is np.ndarray and x.shape == (self.n_inputs,):
            vals = x.tolist()
        else:
            arr, single = self.check_input(x)
            if not single:
                raise ValueError(f"expected one input of shape ({self.n_inputs},), got {np.shape(x)}")
            return arr[0].tolist()
        out = []
        for v, (lo, hi) in zip(vals, self._bounds, strict=True):
            if not math.isfinite(v):
                raise ValueError(f"inputs must be finite, got {vals}")
            out.append(lo if v < lo else hi if v > hi else v)
        return out


class GridRuleBase(RuleBase):
    """All combinations of the input sets: ``n_rules = Π n_sets_i``, first input slowest.

    Rule ``r`` of inputs with sets ``(A_j, B_k)`` has ``r = j * n_B + k``, so a consequent table
    of shape ``(n_A, n_B)`` flattens (C order) to the rule vector. With the product t-norm the
    weighted sums factor per input (``Σ_jk μ_j ν_k c_jk = μᵀ C ν``; ``Σ_jk μ_j ν_k = Σμ Σν``),
    which is how they are computed — exact, and free of the ``(N, n_rules)`` intermediate.
    """

    def __init__(self, inputs: Sequence[FuzzyVariable], tnorm: TNorm = "product") -> None:
        super().__init__(inputs, tnorm)
        self.shape = tuple(v.n_sets for v in self.inputs)

    @property
    def n_rules(self) -> int:
        return math.prod(self.shape)

    def labels(self) -> list[tuple[str, ...]]:
        """Set names of every rule's antecedent, in rule order."""
        return list(itertools.product(*(v.names for v in self.inputs)))

    def rule_index(self, antecedent: Mapping[str, str]) -> int:
        """Rule number of the antecedent ``{input name: set name}`` (all inputs required)."""
        missing = set(self.input_names) - set(antecedent)
        extra = set(antecedent) - set(self.input_names)
        if missing or extra:
            raise ValueError(
                f"antecedent {dict(antecedent)} must name every input {list(self.input_names)} exactly once"
            )
        idx = tuple(v.index(antecedent[v.name]) for v in self.inputs)
        return int(np.ravel_multi_index(idx, self.shape))

    def _firing(self, arr: Array) -> Array:
        mus = [v.memberships(arr[:, i]) for i, v in enumerate(self.inputs)]
        w = mus[0]
        for m in mus[1:]:
            if self.tnorm == "product":
                w = (w[:, :, None] * m[:, None, :]).reshape(w.shape[0], -1)
            else:
                w = np.minimum(w[:, :, None], m[:, None, :]).reshape(w.shape[0], -1)
        return w

    def weighted_sums(self, arr: Array, consequents: Array) -> tuple[Array, Array]:
        if self.tnorm != "product":
            return super().weighted_sums(arr, consequents)
        n = arr.shape[0]
        mus = [v.memberships(arr[:, i]) for i, v in enumerate(self.inputs)]
        out_shape = consequents.shape[1:]
        t = mus[0] @ consequents.reshape(self.shape[0], -1)  # (N, rest)
        for m, ni in zip(mus[1:], self.shape[1:], strict=True):
            t = np.einsum("nj,njr->nr", m, t.reshape(n, ni, -1))
        den = mus[0].sum(axis=-1)
        for m in mus[1:]:
            den = den * m.sum(axis=-1)
        return t.reshape(n, *out_shape), den

    def weighted_sums_single(self, x: Sequence[float], consequents: Array) -> tuple[Array | float, float]:
        if self.tnorm != "product":
            return super().weighted_sums_single(x, consequents)
        inputs = self.inputs
        mu, den = inputs[0].memberships_total_scalar(x[0])
        t = mu @ consequents.reshape(self.shape[0], -1)
        for v, xi in zip(inputs[1:], x[1:], strict=True):
            mu, s = v.memberships_total_scalar(xi)
            den *= s
            t = mu @ t if t.shape[0] == mu.shape[0] else mu @ t.reshape(mu.shape[0], -1)
        return t, den


class ListRuleBase(RuleBase):
    """Explicit rules: ``antecedents[r]`` maps input names to set names, combined by the t-norm.

    An input a rule does not mention is a don't-care (membership 1). ``weights`` (default 1)
    scale each rule's firing strength — the rule weights of the seed-001 fuzzy identification.
    Unknown input or set names raise ``ValueError`` listing what is allowed.
    """

    def __init__(
        self,
        inputs: Sequence[FuzzyVariable],
        antecedents: Sequence[Mapping[str, str]],
        tnorm: TNorm = "product",
        weights: ArrayLike | None = None,
    ) -> None:
        super().__init__(inputs, tnorm)
        if len(antecedents) == 0:
            raise ValueError("a ListRuleBase needs at least one rule")
        by_name = {v.name: (i, v) for i, v in enumerate(self.inputs)}
        idx = np.array([[v.n_sets for v in self.inputs]] * len(antecedents), dtype=np.intp)
        for r, ante in enumerate(antecedents):
            if not isinstance(ante, Mapping) or not ante:
                raise ValueError(f"rule {r}: antecedent {ante!r} must be a non-empty mapping input -> set")
            for key, set_name in ante.items():
                if key not in by_name:
                    raise ValueError(f"rule {r}: unknown input {key!r}; allowed: {list(by_name)}")
                i, v = by_name[key]
                idx[r, i] = v.index(set_name)
        self._idx = idx
        self.antecedents = tuple(MappingProxyType(dict(a)) for a in antecedents)
        self.weights = np.ones(len(antecedents)) if weights is None else np.asarray(weights, dtype=np.float64)
        if self.weights.shape != (len(antecedents),) or np.any(self.weights < 0):
            raise ValueError(
                f"weights must be {len(antecedents)} non-negative numbers, got shape {self.weights.shape}"
            )

    @property
    def n_rules(self) -> int:
        return self._idx.shape[0]

    def _firing(self, arr: Array) -> Array:
        w: Array | None = None
        for i, v in enumerate(self.inputs):
            mu = v.memberships(arr[:, i])
            mu = np.concatenate([mu, np.ones((mu.shape[0], 1))], axis=1)  # last column: don't care
            m = mu[:, self._idx[:, i]]
            if w is None:
                w = m
            elif self.tnorm == "product":
                w = w * m
            else:
                w = np.minimum(w, m)
        assert w is not None
        return w * self.weights


class ClusterRuleBase:
    """Rules that each carry their own set on every input: rule i is "x_1 is A_i1 and … and x_r is
    A_ir" with trapezoids A_ij (:class:`~agents.fuzzy.membership.TrapezoidBank`), product t-norm.

    The rule base of a fuzzy model identified by clustering (seed 001, eqs. 5 and 9: A_ij is the
    projection of output cluster i on input j), where no two rules need share a partition.

    Args:
        corners: ``(n_rules, n_inputs, 4)`` trapezoids (a, b, c, d) in input units; ``a = −inf`` /
            ``d = +inf`` open a side (shoulders).
        floor: lower bound of every membership before the product (≥ 0), so that Σ ω > 0 even far
            outside all supports (the rules then share according to how many of their sets miss).

    Inputs are not clipped: beyond the outermost corners every membership is constant anyway.
    """

    def __init__(self, corners: ArrayLike, floor: float = 0.0) -> None:
        self.sets = TrapezoidBank(corners)
        if self.sets.corners.ndim != 3:
            raise ValueError(f"corners must have shape (n_rules, n_inputs, 4), got {self.sets.corners.shape}")
        if not (math.isfinite(floor) and 0.0 <= floor < 1.0):
            raise ValueError(f"floor={floor!r} must lie in [0, 1)")
        self.floor = float(floor)

    @property
    def n_rules(self) -> int:
        return int(self.sets.corners.shape[0])

    @property
    def n_inputs(self) -> int:
        return int(self.sets.corners.shape[1])

    def memberships(self, x: ArrayLike) -> Array:
        """Floored memberships of every rule's sets ``(..., n_rules, n_inputs)`` for ``x`` ``(..., n_inputs)``."""
        mu = self.sets(x)
        return np.fmax(mu, self.floor, out=mu) if self.floor > 0.0 else mu

    def firing_strengths(self, x: ArrayLike) -> Array:
        """ω_i = Π_j μ_ij(x_j) ``(..., n_rules)``."""
        return np.prod(self.memberships(x), axis=-1)

    def activations(self, x: ArrayLike) -> Array:
        """Normalised firing strengths ξ_i = ω_i / Σ_l ω_l ``(..., n_rules)`` (the fuzzy basis
        functions); NaN where no rule fires (impossible with ``floor > 0``)."""
        w = self.firing_strengths(x)
        with np.errstate(invalid="ignore", divide="ignore"):
            w /= w.sum(axis=-1, keepdims=True)
        return w

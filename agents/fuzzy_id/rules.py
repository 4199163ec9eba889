"""Weighted fuzzy reasoning and gradient-descent rule weights of seed 001 (eqs. 10–13).

Rule i (eq. 5): IF x_1 is A_i1 AND … AND x_r is A_ir THEN τ is B_i. With product AND, firing
strength ω_i = Π_j A_ij(x_j); the normalised defuzzified output of rule i is
y*_i = ω_i y°_i / Σ_l ω_l (y°_i: crisp representative of B_i, here the output cluster centre), and
the model output is the weighted sum (eq. 10)

    ŷ = Σ_i W_i y*_i ,   W_i ≥ 0.

W minimises PI(W) = (1/N) Σ_k (y_k − ŷ_k)² (eq. 11) by gradient descent (eqs. 12–13):

    W_i ← W_i + (2 α / N) Σ_k e_k y*_ik ,   e_k = y_k − ŷ_k ,

applied to a batch (offline) or to each new sample with N = 1 (online, at the control rate).
Weights are projected back onto W ≥ 0 after every step. To make the seed's learning rate
0 < α ≤ 1 meaningful for torques of any size, targets and y° are divided by a fixed output
scale s (max |y| of the structure data): then ‖y*_k‖ ≤ 1 and the iteration is stable for α ≤ 1.

The antecedents and their evaluation (trapezoids, product AND, normalisation) are agents.fuzzy's
:class:`~agents.fuzzy.ClusterRuleBase`; this module adds the seed's membership floor and the
weight tuning.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from agents.fuzzy import ClusterRuleBase

Array = NDArray[np.float64]

MEMBERSHIP_FLOOR = 1e-12
"""Lower bound of every antecedent membership, so that Σ ω > 0 even far outside all supports
(the rules then share the output according to how many of their sets are missed)."""


def antecedents(corners: Array) -> ClusterRuleBase:
    """The antecedents of eq. 5 as an :class:`agents.fuzzy.ClusterRuleBase`: rule i's trapezoid on
    every selected input (``corners`` ``(c, r, 4)``, a = −inf / d = +inf: shoulders), product AND,
    memberships floored at :data:`MEMBERSHIP_FLOOR`."""
    return ClusterRuleBase(corners, MEMBERSHIP_FLOOR)


def normalized_rule_outputs(x: Array, corners: Array, y_rep: Array) -> Array:
    """y*_i = ω_i y°_i / Σ_l ω_l for every sample (the terms of eq. 10).

    Args:
        x: selected inputs ``(..., r)``.
        corners: antecedent trapezoids ``(c, r, 4)``.
        y_rep: crisp consequents y°_i ``(c,)``.

    Returns:
        ``(..., c)``.
    """
    out = antecedents(corners).activations(x)
    out *= y_rep
    return out


def tune_weights_batch(
    y_star: Array,
    y: Array,
    weights: Array | None = None,
    *,
    learning_rate: float = 0.5,
    n_epochs: int = 2000,
    tol: float = 1e-12,
) -> tuple[Array, Array]:
    """Offline (batch) gradient descent on the rule weights (eqs. 11–13), with W ≥ 0.

    Args:
        y_star: normalised rule outputs ``(N, c)`` in scaled units (‖y*_k‖ ≤ 1 recommended).
        y: targets ``(N,)`` in the same scaled units.
        weights: initial W ``(c,)``; default all ones (eq. 10 without weighting).
        learning_rate: α in (0, 1] (eq. 12).
        n_epochs: maximum number of batch steps z.
        tol: stop when PI decreases by less than this (relative) between steps.

    Returns:
        ``(W, PI history)``.
    """
    if not 0.0 < learning_rate <= 1.0:
        raise ValueError(f"learning_rate={learning_rate!r}: the seed's α must lie in (0, 1]")
    if int(n_epochs) != n_epochs or n_epochs < 0:
        raise ValueError(f"n_epochs={n_epochs!r}: must be an integer ≥ 0")
    ys = np.asarray(y_star, dtype=np.float64)
    yt = np.asarray(y, dtype=np.float64)
    w = np.ones(ys.shape[1]) if weights is None else np.array(weights, dtype=np.float64)
    n = ys.shape[0]
    # PI is quadratic in W: the batch gradient and PI need only these three moments of the data
    gram = ys.T @ ys / n
    cross = ys.T @ yt / n
    mean_sq = float(yt @ yt / n)
    history = [float(np.mean((yt - ys @ w) ** 2))]
    for _ in range(int(n_epochs)):
        w = np.fmax(w + 2.0 * learning_rate * (cross - gram @ w), 0.0)  # eq. 13, projected
        pi = max(mean_sq - 2.0 * float(w @ cross) + float(w @ gram @ w), 0.0)
        history.append(pi)
        if history[-2] - pi <= tol * max(history[-2], 1e-300):
            break
    return w, np.asarray(history)


def tune_weights_online(
    y_star: Array, y: Array, weights: Array, *, learning_rate: float = 0.05
) -> tuple[Array, Array]:
    """Online update of the rule weights: eq. 13 with N = 1, one step per sample, in time order.

    Args:
        y_star: ``(N, c)`` normalised rule outputs of consecutive samples (scaled units).
        y: ``(N,)`` measured outputs (scaled units).
        weights: current W ``(c,)``.
        learning_rate: α in (0, 1].

    Returns:
        ``(W after the last sample, prediction errors e_k before each update)``.
    """
    if not 0.0 < learning_rate <= 1.0:
        raise ValueError(f"learning_rate={learning_rate!r}: the seed's α must lie in (0, 1]")
    w = np.array(weights, dtype=np.float64)
    ys = np.atleast_2d(np.asarray(y_star, dtype=np.float64))
    yt = np.atleast_1d(np.asarray(y, dtype=np.float64))
    errors = np.empty(yt.shape[0])
    for k in range(yt.shape[0]):  # inherently sequential: each sample sees the previous update
        errors[k] = yt[k] - ys[k] @ w
        w = np.fmax(w + 2.0 * learning_rate * errors[k] * ys[k], 0.0)
    return w, errors

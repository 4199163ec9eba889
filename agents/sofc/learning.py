"""The self-organisation of the seed-003 SOFC (:mod:`agents.sofc`, steps 2–4 of its docstring):
the gated performance-table penalty, the delay-in-penalty rule modification and the
scaling-factor modification. Plain functions on the controller's arrays; the controller keeps the
state (rule table, firing-strength history, peak inputs)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from agents.sofc.tables import _interp5

Array = NDArray[np.float64]


def penalty(e_n: float, ed_n: float, gate: float, gamma_corr: float) -> float:
    """γ × the performance table's correction [levels] at the clipped normalised error ``e_n``
    (``gamma_corr`` = γ · correction fraction · 6); 0 while the error is already shrinking
    (e·ė < 0) and |e_n| exceeds ``gate`` (the convergence gate; ``math.inf``: none)."""
    if e_n * ed_n < 0.0 and (e_n > gate or -e_n > gate):
        return 0.0
    return gamma_corr * _interp5(e_n)


def modify_rules(table: Array, responsible: Array, p: list[float], pcol: Array, tmp: Array) -> None:
    """Rule modification in place: r_kl ← sat₆(r_kl + w_kl p) per joint, with ``responsible`` the
    ``(n, 7, 7)`` firing strengths w of d samples earlier and ``p`` the n penalties [levels];
    ``pcol`` ``(n, 1, 1)`` and ``tmp`` ``(n, 7, 7)`` are scratch buffers."""
    pcol[:, 0, 0] = p
    np.add(table, np.multiply(responsible, pcol, out=tmp), out=table)
    # w >= 0, so entries move in the sign of p: only that bound can be crossed
    if min(p) >= 0.0:
        np.minimum(table, 6.0, out=table)
    elif max(p) <= 0.0:
        np.maximum(table, -6.0, out=table)
    else:
        np.clip(table, -6.0, 6.0, out=table)


def rescaled_gains(
    ge: Array,
    gc: Array,
    ge0: Array,
    gc0: Array,
    peak: Sequence[float],
    target: float,
    step: float,
    bounds: tuple[float, float],
    rate_bounds: tuple[float, float],
) -> tuple[Array, Array]:
    """Scaling-factor modification: (GE, GC) with the peak normalised inputs ``peak`` (|GE·e| of
    the n joints, then |GC·ė|) mapped to ``target`` levels, each factor limited to [1/κ, κ]
    (κ = ``step``), GE kept in GE₀·``bounds`` and GC in GC₀·``rate_bounds``."""
    n, k = ge.shape[0], step
    peak_arr = np.maximum(np.array(peak), 1e-12)
    factor = np.clip(target / peak_arr, 1.0 / k, k)
    (lo, hi), (rlo, rhi) = bounds, rate_bounds
    return np.clip(ge * factor[:n], ge0 * lo, ge0 * hi), np.clip(gc * factor[n:], gc0 * rlo, gc0 * rhi)

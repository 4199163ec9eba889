"""Input partitions and argument checks of the seed-004 adaptive fuzzy controller.

The five shouldered triangular sets NB..PB per input (seed 004, section 4.2, Fig. 3.1) form a
Ruspini partition: memberships sum to 1 and only two adjacent sets are non-zero at any input,
which is what lets :class:`agents.adaptive_ctc.AdaptiveFuzzyCTC` evaluate just the four firing rules.
"""

from __future__ import annotations

import bisect
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]

__all__ = ["centres_5", "memberships", "segment", "vector"]


def memberships(x: ArrayLike, centres: ArrayLike) -> Array:
    """Memberships of the shouldered triangular partition with ``centres`` (sorted) at ``x``.

    Shape ``x.shape + (n_sets,)``; rows sum to 1; beyond the end centres the end set is 1.
    """
    c = np.asarray(centres, dtype=np.float64)
    xa = np.clip(np.asarray(x, dtype=np.float64), c[0], c[-1])
    k = np.clip(np.searchsorted(c, xa, side="right") - 1, 0, c.size - 2)
    frac = (xa - c[k]) / (c[k + 1] - c[k])
    mu = np.zeros((*xa.shape, c.size))
    np.put_along_axis(mu, k[..., None], (1.0 - frac)[..., None], axis=-1)
    np.put_along_axis(mu, (k + 1)[..., None], frac[..., None], axis=-1)
    return mu


def vector(name: str, value: Any, n: int, positive: bool = True, allow_zero: bool = False) -> Array:
    arr = np.asarray(value, dtype=np.float64)
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}={np.asarray(value).tolist()} must be a finite scalar or {n} values")
    if positive and not (np.all(arr >= 0) if allow_zero else np.all(arr > 0)):
        raise ValueError(f"{name}={arr.tolist()} must be {'>= 0' if allow_zero else '> 0'}")
    return arr


def centres_5(name: str, value: Any) -> Array:
    c = np.asarray(value, dtype=np.float64)
    if c.shape != (5,) or not np.all(np.isfinite(c)) or not np.all(np.diff(c) > 0):
        raise ValueError(f"{name}={np.asarray(value).tolist()} must be 5 strictly increasing finite centres")
    return c


def segment(x: float, c: list[float]) -> tuple[int, float]:
    """Active pair (k, k+1) and the membership of set k+1, for one clipped scalar input."""
    if x <= c[0]:
        return 0, 0.0
    if x >= c[-1]:
        return len(c) - 2, 1.0
    k = min(bisect.bisect_right(c, x) - 1, len(c) - 2)
    return k, (x - c[k]) / (c[k + 1] - c[k])

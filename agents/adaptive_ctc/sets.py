"""Input partitions and argument checks of the seed-004 adaptive fuzzy controller.

The five shouldered triangular sets NB..PB per input (seed 004, section 4.2, Fig. 3.1) are
:func:`agents.fuzzy.uniform_triangular` partitions: memberships sum to 1 and only two adjacent sets
are non-zero at any input (:func:`agents.fuzzy.partition_segment` names them), which is what lets
:class:`agents.adaptive_ctc.AdaptiveFuzzyCTC` evaluate just the four firing rules.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from agents.fuzzy import uniform_triangular

Array = NDArray[np.float64]

__all__ = ["centres_5", "memberships"]


def memberships(x: ArrayLike, centres: ArrayLike) -> Array:
    """Memberships of the shouldered triangular partition with ``centres`` (sorted) at ``x``
    (:func:`agents.fuzzy.uniform_triangular`). Shape ``x.shape + (n_sets,)``; rows sum to 1;
    beyond the end centres the end set is 1."""
    return uniform_triangular("x", centres).memberships(np.asarray(x, dtype=np.float64))


def centres_5(name: str, value: Any) -> Array:
    c = np.asarray(value, dtype=np.float64)
    if c.shape != (5,) or not np.all(np.isfinite(c)) or not np.all(np.diff(c) > 0):
        raise ValueError(f"{name}={np.asarray(value).tolist()} must be 5 strictly increasing finite centres")
    return c

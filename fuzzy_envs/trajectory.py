"""One recorded episode as arrays: what :func:`fuzzy_envs.evaluation.rollout` records and
:mod:`fuzzy_envs.plotting` draws (its own module so that neither of the two imports the other)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


@dataclass
class Trajectory:
    """One recorded episode; joint arrays have shape (T, n)."""

    t: Array
    q: Array
    q_ref: Array
    error: Array
    action: Array
    applied: Array
    saturated: Array
    compute_s: Array
    rewards: Array
    failure: str | None = None
    extra: dict[str, Array] = field(default_factory=dict)

"""Timing of the cost benchmarks (``scripts/bench_*.py``): best-of-repeats mean time per ``predict`` call."""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import numpy as np


def time_predict(policy: Any, observations: Sequence[Any], repeats: int) -> float:
    """Best-of-``repeats`` mean µs per ``policy.predict(obs)`` call over ``observations``, ``policy.reset()``
    before each repeat (the best repeat is the one least disturbed on a shared machine)."""
    best = np.inf
    for _ in range(repeats):
        policy.reset()
        t0 = time.perf_counter()
        for obs in observations:
            policy.predict(obs)
        best = min(best, (time.perf_counter() - t0) / len(observations))
    return 1e6 * best

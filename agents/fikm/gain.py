"""Adaptive fuzzy gain, oscillation detection and the two input low-pass filters (seed 000, §II-F).

Per control cycle and per Cartesian component i (the seed's Fig. 5 speaks of "the average error for
dr_i over the last ten control cycles"):

* **error input** x_i = |dr_i| / ē_i − 1 clipped to [−1, 1], ē_i the mean |dr_i| of the previous ten
  cycles.  Fig. 5's three sets on [−1, 1]: S = max(0, −x), M = 1 − |x|, B = max(0, x) — "if the present
  error is greater than the averaged error … we consider the error big (B)", otherwise M or S.  With no
  history yet, x = 0 (M).
* **oscillation input** (Fig. 6): the number of sign changes among the last ten dθ_j of each joint;
  ON = clip(n − 3, 0, 1) so that 4 or more changes is fully ON (the seed's rule), OFF = 1 − ON; the arm
  is as oscillating as its worst joint (max over j).
* **rules** (Table I), product inference, weighted sum (the truth values sum to one):

  =====  ====  ====  ====
  osc     S     M     B
  =====  ====  ====  ====
  OFF    1.00  2.60  0.80
  ON     0.10  0.40  0.03
  =====  ====  ====  ====

* **filters**: K_applied = ⅓ K_fuzzy + ⅔ K_applied,prev (eq. 26), then the model input
  dr_i ← ⅓ K_i dr_i + ⅔ dr_i,prev (eq. 27).  Both start from K = 1 and dr_prev = 0.

Choices the seed leaves open (stated above): the exact normalisation of Fig. 5's input, the ramp of
Fig. 6 and the "worst joint" aggregation.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]

__all__ = ["AdaptiveGain", "GainConfig"]


@dataclass(frozen=True)
class GainConfig:
    """Parameters of the adaptive gain; defaults are the seed's.

    Attributes:
        table: Table I gains, rows (OFF, ON), columns (S, M, B) [1].
        window: number of past cycles for ē_i and for the sign-change count (seed: 10).
        osc_changes: sign changes in the window at which oscillation is fully ON (seed: 4).
        alpha_gain: weight of the new value in eq. 26 (seed: 1/3).
        alpha_input: weight of the new value in eq. 27 (seed: 1/3).
    """

    table: tuple[tuple[float, float, float], tuple[float, float, float]] = ((1.0, 2.6, 0.8), (0.1, 0.4, 0.03))
    window: int = 10
    osc_changes: int = 4
    alpha_gain: float = 1.0 / 3.0
    alpha_input: float = 1.0 / 3.0

    def __post_init__(self) -> None:
        tab = np.asarray(self.table, dtype=float)
        if tab.shape != (2, 3) or not np.all(np.isfinite(tab)) or np.any(tab < 0):
            raise ValueError(f"table = {self.table!r}; need 2 × 3 finite gains ≥ 0 (rows OFF/ON, cols S/M/B)")
        if self.window < 2 or not 1 <= self.osc_changes < self.window:
            raise ValueError(
                f"window = {self.window}, osc_changes = {self.osc_changes}; "
                "need window ≥ 2 and 1 ≤ osc_changes < window"
            )
        for name in ("alpha_gain", "alpha_input"):
            if not 0 < getattr(self, name) <= 1:
                raise ValueError(f"{name} = {getattr(self, name)!r}; must be in (0, 1]")


class AdaptiveGain:
    """Stateful adaptive gain + filters of seed §II-F for ``m`` Cartesian and ``n`` joint components."""

    def __init__(self, m: int, n: int, config: GainConfig = GainConfig()) -> None:
        self.m, self.n, self.config = m, n, config
        self._table = np.asarray(config.table, dtype=float)
        self.reset()

    def reset(self) -> None:
        """Forget the error and sign histories; K = 1 and dr_prev = 0 (start of an episode)."""
        w = self.config.window
        self._errors: deque[Array] = deque(maxlen=w)
        self._signs: deque[Array] = deque(maxlen=w)
        self.k_applied = np.ones(self.m)
        self.dr_filtered = np.zeros(self.m)
        self.oscillation = 0.0

    def fuzzy_gain(self, dr: Array) -> Array:
        """K_fuzzy per Cartesian component (Fig. 5, Fig. 6, Table I) for the raw error ``dr`` [m]."""
        e = np.abs(dr)
        if self._errors:
            mean = np.mean(self._errors, axis=0)
            x = np.divide(e, mean, out=np.ones_like(e), where=mean > 1e-12) - 1.0
            x = np.clip(x, -1.0, 1.0)
        else:
            x = np.zeros_like(e)
        mu_err = np.stack((np.maximum(0.0, -x), 1.0 - np.abs(x), np.maximum(0.0, x)))  # S, M, B
        on = self.oscillation
        return (1.0 - on) * (self._table[0] @ mu_err) + on * (self._table[1] @ mu_err)

    def filter(self, dr: Array) -> Array:
        """Apply eqs. 26–27 to the raw error ``dr`` [m]; returns the fuzzy-model input [m]."""
        cfg = self.config
        self.k_applied = cfg.alpha_gain * self.fuzzy_gain(dr) + (1 - cfg.alpha_gain) * self.k_applied
        self.dr_filtered = cfg.alpha_input * self.k_applied * dr + (1 - cfg.alpha_input) * self.dr_filtered
        self._errors.append(np.abs(dr))
        return self.dr_filtered

    def observe(self, dq: Array) -> None:
        """Record the joint increments of this cycle and update the oscillation degree (Fig. 6)."""
        self._signs.append(np.sign(dq))
        if len(self._signs) < 2:
            self.oscillation = 0.0
            return
        s = np.asarray(self._signs)
        changes = np.sum(s[1:] * s[:-1] < 0, axis=0)  # per joint, zeros do not count as a change
        on = np.clip(changes - (self.config.osc_changes - 1), 0, 1)
        self.oscillation = float(on.max())

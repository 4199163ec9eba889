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
        error_input: how Fig. 5's input is formed from |dr_i| and ē_i — ``"ratio"`` (default):
            x = |dr_i|/ē_i − 1, so M at |dr_i| = ē_i and fully B from 2ē_i on; ``"text"``: x =
            2|dr_i|/ē_i − 1, so fully B as soon as |dr_i| ≥ ē_i (the seed's sentence "if the present
            error is greater than the averaged error … big (B)", M at ē_i/2) — an ablation.
        mean_includes_current: ē_i over the last ten cycles including this one (ablation; default:
            the ten before it).
        error_norm: one gain for all components from ‖dr‖ and its mean (ablation; default: per i).
        input_previous: what eq. 27's dr_i,previous is — ``"filtered"`` (default: the previous
            model input, a first-order IIR low-pass of DC gain K) or ``"raw"`` (the previous raw
            error, a two-tap FIR) — an ablation of the OCR's ambiguity.
    """

    table: tuple[tuple[float, float, float], tuple[float, float, float]] = ((1.0, 2.6, 0.8), (0.1, 0.4, 0.03))
    window: int = 10
    osc_changes: int = 4
    alpha_gain: float = 1.0 / 3.0
    alpha_input: float = 1.0 / 3.0
    error_input: str = "ratio"
    mean_includes_current: bool = False
    error_norm: bool = False
    input_previous: str = "filtered"

    def __post_init__(self) -> None:
        tab = np.asarray(self.table, dtype=float)
        if tab.shape != (2, 3) or not np.all(np.isfinite(tab)) or np.any(tab < 0):
            raise ValueError(f"table = {self.table!r}; need 2 × 3 finite gains ≥ 0 (rows OFF/ON, cols S/M/B)")
        if self.window < 2 or not 1 <= self.osc_changes < self.window:
            raise ValueError(
                f"window = {self.window}, osc_changes = {self.osc_changes}; "
                "need window ≥ 2 and 1 ≤ osc_changes < window"
            )
        if self.input_previous not in ("filtered", "raw"):
            raise ValueError(f"input_previous = {self.input_previous!r}; allowed: 'filtered', 'raw'")
        if self.error_input not in ("ratio", "text"):
            raise ValueError(f"error_input = {self.error_input!r}; allowed: 'ratio', 'text'")
        for name in ("alpha_gain", "alpha_input"):
            if not 0 < getattr(self, name) <= 1:
                raise ValueError(f"{name} = {getattr(self, name)!r}; must be in (0, 1]")


class AdaptiveGain:
    """Stateful adaptive gain + filters of seed §II-F for ``m`` Cartesian and ``n`` joint components.

    The state is kept in Python floats and lists (m ≤ 3, n ≤ 7: scalar arithmetic is several times
    cheaper than numpy's per-call overhead): the last ``window`` |dr_i| per component (ē_i), the
    sign-change flags of the last ``window − 1`` pairs of consecutive dθ_j and their per-joint counts
    (updated incrementally, so the oscillation degree costs O(n) per cycle).  :meth:`filter_list` and
    :meth:`observe_list` are the controller's hot path; :meth:`filter` / :meth:`observe` take arrays.
    K_fuzzy is the Table I weighted sum evaluated left to right in double precision (the earlier
    numpy matmul could round it 1 ulp differently, depending on the BLAS kernel).
    """

    def __init__(self, m: int, n: int, config: GainConfig = GainConfig()) -> None:
        self.m, self.n, self.config = m, n, config
        (self._off_s, self._off_m, self._off_b), (self._on_s, self._on_m, self._on_b) = (
            tuple(float(v) for v in row) for row in config.table
        )
        self._a_gain, self._a_input = float(config.alpha_gain), float(config.alpha_input)
        self._b_gain, self._b_input = 1 - self._a_gain, 1 - self._a_input
        self._window = int(config.window)
        self._on_at = int(config.osc_changes)
        self._raw_previous = config.input_previous == "raw"
        self.reset()

    def reset(self) -> None:
        """Forget the error and sign histories; K = 1 and dr_prev = 0 (start of an episode)."""
        w = self._window
        self._errors: deque[list[float]] = deque(maxlen=w)
        self._pairs: deque[list[bool]] = deque(maxlen=w - 1)
        self._counts = [0] * self.n
        self._last_sign: list[int] | None = None
        self._k = [1.0] * self.m
        self._drf = [0.0] * self.m
        self._prev = self._drf  # eq. 27's dr_previous: the last model input (or raw error, ablation)
        self.oscillation = 0.0

    @property
    def k_applied(self) -> Array:
        """K_applied per Cartesian component (eq. 26) [1]."""
        return np.array(self._k)

    @property
    def dr_filtered(self) -> Array:
        """The filtered fuzzy-model input (eq. 27) [m]."""
        return np.array(self._drf)

    def _fuzzy_gain(self, e: list[float]) -> list[float]:
        cfg = self.config
        if cfg.error_norm or cfg.mean_includes_current or cfg.error_input != "ratio":
            return self._fuzzy_gain_variant(e)
        errs = self._errors
        on = self.oscillation
        off = 1.0 - on
        out = []
        cnt = len(errs)
        for i, ei in enumerate(e):
            x = 0.0
            if cnt:
                total = 0.0
                for row in errs:  # numpy's axis-0 mean: rows added in order, then divided
                    total += row[i]
                mean = total / cnt
                if mean > 1e-12:
                    x = ei / mean - 1.0
                    x = -1.0 if x < -1.0 else 1.0 if x > 1.0 else x
            s = 0.0 if -x < 0.0 else -x
            b = 0.0 if x < 0.0 else x
            mm = 1.0 - abs(x)
            k_off = self._off_s * s + self._off_m * mm + self._off_b * b
            k_on = self._on_s * s + self._on_m * mm + self._on_b * b
            out.append(off * k_off + on * k_on)
        return out

    def _fuzzy_gain_variant(self, e: list[float]) -> list[float]:
        """K_fuzzy under the ablation readings of :class:`GainConfig` (not the hot path)."""
        cfg = self.config
        hist = [list(r) for r in self._errors]
        cur = list(e)
        if cfg.error_norm:
            cur = [sum(v * v for v in e) ** 0.5]
            hist = [[sum(v * v for v in r) ** 0.5] for r in hist]
        if cfg.mean_includes_current:
            hist = [*hist, cur][-self._window :]
        on = self.oscillation
        out = []
        for i, ei in enumerate(cur):
            x = 0.0
            if hist:
                mean = sum(r[i] for r in hist) / len(hist)
                if mean > 1e-12:
                    x = (2.0 * ei / mean - 1.0) if cfg.error_input == "text" else (ei / mean - 1.0)
                    x = min(1.0, max(-1.0, x))
            s, b, mm = max(0.0, -x), max(0.0, x), 1.0 - abs(x)
            k_off = self._off_s * s + self._off_m * mm + self._off_b * b
            k_on = self._on_s * s + self._on_m * mm + self._on_b * b
            out.append((1.0 - on) * k_off + on * k_on)
        return out * len(e) if cfg.error_norm else out

    def fuzzy_gain(self, dr: Array) -> Array:
        """K_fuzzy per Cartesian component (Fig. 5, Fig. 6, Table I) for the raw error ``dr`` [m]."""
        return np.array(self._fuzzy_gain([abs(v) for v in np.asarray(dr, dtype=float).tolist()]))

    def filter_list(self, dr: list[float]) -> list[float]:
        """Eqs. 26–27 on the raw error ``dr`` [m] (Python floats); returns the fuzzy-model input [m]."""
        e = [abs(v) for v in dr]
        kf = self._fuzzy_gain(e)
        ag, bg, ai, bi = self._a_gain, self._b_gain, self._a_input, self._b_input
        k = [ag * f + bg * kp for f, kp in zip(kf, self._k)]
        self._k = k
        self._drf = drf = [ai * ki * d + bi * p for ki, d, p in zip(k, dr, self._prev)]
        self._prev = dr if self._raw_previous else drf
        self._errors.append(e)
        return drf

    def filter(self, dr: Array) -> Array:
        """Apply eqs. 26–27 to the raw error ``dr`` [m]; returns the fuzzy-model input [m]."""
        return np.array(self.filter_list(np.asarray(dr, dtype=float).tolist()))

    def observe_list(self, dq: list[float]) -> None:
        """Record this cycle's joint increments (Python floats); update the oscillation degree (Fig. 6)."""
        sign = [(v > 0.0) - (v < 0.0) for v in dq]  # np.sign (0 for 0, NaN never reaches here)
        last = self._last_sign
        self._last_sign = sign
        if last is None:
            self.oscillation = 0.0
            return
        pairs, counts = self._pairs, self._counts
        if len(pairs) == pairs.maxlen:  # the oldest pair leaves the window
            for j, c in enumerate(pairs[0]):
                if c:
                    counts[j] -= 1
        flags = [a * b < 0 for a, b in zip(last, sign)]  # zeros do not count as a change
        pairs.append(flags)
        for j, c in enumerate(flags):
            if c:
                counts[j] += 1
        # ON = clip(changes − (osc_changes − 1), 0, 1) per joint, the arm as its worst joint
        self.oscillation = 1.0 if max(counts) >= self._on_at else 0.0

    def observe(self, dq: Array) -> None:
        """Record the joint increments of this cycle and update the oscillation degree (Fig. 6)."""
        self.observe_list(np.asarray(dq, dtype=float).tolist())

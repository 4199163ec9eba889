"""One multi-input single-output fuzzy model per actuator and its identification (seed 001, Fig. 2).

The flowchart of the seed, per actuator output y with candidate inputs x (q, q̇, q̈ of all joints):

1. cluster the output data of the structure set by fuzzy c-means; choose c by S_c (eq. 6, Fig. 3);
2. choose the main inputs by the π index (eq. 8, Table 1);
3. build trapezoidal antecedent sets from the clusters projected onto the main inputs (eq. 9);
4. weighted reasoning (eq. 10) with rule weights tuned by gradient descent on the tuning set
   (eqs. 11–13);
5. repeat for a grid of fuzziness values m and keep the m with the smallest tuning PI (Fig. 4).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from agents.fuzzy_id.clustering import select_n_clusters
from agents.fuzzy_id.rules import normalized_rule_outputs, tune_weights_batch
from agents.fuzzy_id.structure import (
    core_bounds,
    peak_masks,
    pi_index,
    select_main_inputs,
    trapezoids_from_cores,
)

Array = NDArray[np.float64]


@dataclass(frozen=True)
class FitSettings:
    """Settings of the identification (all have the seed's meaning; defaults are this project's).

    Attributes:
        cluster_range: candidate numbers of rules c (inclusive) scanned with S_c (seed: c = 5–6).
        n_clusters: fix c instead of choosing it by S_c.
        m_grid: fuzziness values m scanned by the tuning PI (seed: m = 1.5–2).
        inputs: per output, fixed main-input indices into [q, q̇, q̈] (None: choose by π).
        max_inputs: at most this many main inputs per output (seed: 5 of 12).
        peak_threshold: output membership regarded as "one" for the cores of eq. 9.
        core_quantiles: robust extent of the cores (quantiles of the peak points).
        learning_rate: α of eq. 12, in (0, 1].
        n_epochs: batch gradient steps on the tuning set.
        fractions: structure / tuning / validation shares (seed: ≈ 80/10/10 %).
        block_size: the split keeps contiguous blocks of this many samples together.
        seed: seed of the split.
        fcm_tol, fcm_max_iter: stopping rule of fuzzy c-means.
    """

    cluster_range: tuple[int, int] = (2, 8)
    n_clusters: int | None = None
    m_grid: tuple[float, ...] = (1.5, 1.7, 2.0, 2.5)
    inputs: tuple[tuple[int, ...], ...] | None = None
    max_inputs: int | None = 5
    peak_threshold: float = 0.8
    core_quantiles: tuple[float, float] = (0.02, 0.98)
    learning_rate: float = 0.5
    n_epochs: int = 3000
    fractions: tuple[float, float, float] = (0.8, 0.1, 0.1)
    block_size: int = 50
    seed: int = 0
    fcm_tol: float = 1e-5
    fcm_max_iter: int = 300

    def __post_init__(self) -> None:
        if not self.m_grid or any((not np.isfinite(m)) or m <= 1.0 for m in self.m_grid):
            raise ValueError(f"m_grid={self.m_grid!r}: need at least one fuzziness value m > 1")
        if self.n_clusters is not None and (int(self.n_clusters) != self.n_clusters or self.n_clusters < 2):
            raise ValueError(f"n_clusters={self.n_clusters!r}: must be None or an integer ≥ 2")
        if not 0.0 < self.learning_rate <= 1.0:
            raise ValueError(f"learning_rate={self.learning_rate!r}: must lie in (0, 1]")


@dataclass(frozen=True)
class MisoFuzzyModel:
    """A fitted rule base for one actuator output (eqs. 5, 9, 10).

    Attributes:
        inputs: indices of the main inputs into the candidate vector [q, q̇, q̈] ``(r,)``.
        corners: trapezoids (a, b, c, d) of the antecedent sets ``(c, r, 4)`` in input units.
        y_rep: crisp consequents y°_i (output cluster centres) ``(c,)`` [N·m or N].
        weights: rule weights W_i ≥ 0 ``(c,)`` (eq. 10).
        m: fuzziness parameter the structure was built with.
        scale: output scale s used to normalise the gradient descent [N·m or N].
    """

    inputs: NDArray[np.intp]
    corners: Array
    y_rep: Array
    weights: Array
    m: float
    scale: float

    @property
    def n_rules(self) -> int:
        """Number of rules c."""
        return int(self.y_rep.size)

    def rule_outputs(self, x: Array) -> Array:
        """y*_i for candidate inputs ``x`` of shape ``(..., r0)`` → ``(..., c)`` [N·m or N]."""
        return normalized_rule_outputs(np.asarray(x)[..., self.inputs], self.corners, self.y_rep)

    def predict(self, x: Array) -> Array:
        """ŷ = Σ W_i y*_i (eq. 10) for candidate inputs ``(..., r0)`` → ``(...)``."""
        return np.asarray(self.rule_outputs(x) @ self.weights)

    def with_weights(self, weights: Array) -> MisoFuzzyModel:
        """A copy with other rule weights (e.g. after online adaptation)."""
        return MisoFuzzyModel(self.inputs, self.corners, self.y_rep, np.asarray(weights, float), self.m, self.scale)


@dataclass(frozen=True)
class MisoReport:
    """What the identification found for one output (Figs. 3–4, Table 1)."""

    m: float
    n_clusters: int
    validity: dict[float, dict[int, float]] = field(default_factory=dict)
    pi: dict[float, list[float]] = field(default_factory=dict)
    pi_vs_m: dict[float, float] = field(default_factory=dict)
    inputs: list[int] = field(default_factory=list)


def build_structure(
    x: Array, y: Array, m: float, settings: FitSettings, fixed_inputs: tuple[int, ...] | None = None
) -> tuple[MisoFuzzyModel, dict[int, float], Array]:
    """Steps 1–3 of the flowchart on the structure set for one m; all weights one.

    Returns:
        ``(model, {c: S_c}, π indices of all candidates)``.
    """
    if settings.n_clusters is not None:
        rng = (int(settings.n_clusters), int(settings.n_clusters))
    else:
        rng = settings.cluster_range
    c, scores, fits = select_n_clusters(y, m, rng, tol=settings.fcm_tol, max_iter=settings.fcm_max_iter)
    fit = fits[c]
    peaks = peak_masks(fit.u, settings.peak_threshold)
    cores = core_bounds(x, peaks, settings.core_quantiles)
    pi = pi_index(x, cores)
    if fixed_inputs is not None:
        sel = np.asarray(sorted(fixed_inputs), dtype=np.intp)
        if sel.size == 0 or sel.min() < 0 or sel.max() >= x.shape[1]:
            raise ValueError(f"inputs={fixed_inputs!r}: need indices in [0, {x.shape[1]})")
    else:
        max_in = None if settings.max_inputs is None else min(settings.max_inputs, x.shape[1])
        sel = select_main_inputs(pi, max_in)
    corners = trapezoids_from_cores(x[:, sel], cores[:, sel, :], m)
    scale = float(max(np.max(np.abs(y)), 1e-12))
    model = MisoFuzzyModel(sel, corners, fit.centers[:, 0].copy(), np.ones(c), float(m), scale)
    return model, scores, pi


def tune(model: MisoFuzzyModel, x: Array, y: Array, settings: FitSettings) -> tuple[MisoFuzzyModel, float]:
    """Step 4: batch gradient descent of the rule weights on the tuning set; returns (model, PI)."""
    ys = model.rule_outputs(x) / model.scale
    w, hist = tune_weights_batch(
        ys, y / model.scale, model.weights, learning_rate=settings.learning_rate, n_epochs=settings.n_epochs
    )
    return model.with_weights(w), float(hist[-1]) * model.scale**2


def fit_miso(
    x_struct: Array,
    y_struct: Array,
    x_tune: Array,
    y_tune: Array,
    settings: FitSettings,
    fixed_inputs: tuple[int, ...] | None = None,
) -> tuple[MisoFuzzyModel, MisoReport]:
    """Identify one MISO model: structure per m, tuned weights, best m by tuning PI (Fig. 4)."""
    best: tuple[float, MisoFuzzyModel] | None = None
    validity: dict[float, dict[int, float]] = {}
    pis: dict[float, list[float]] = {}
    pi_vs_m: dict[float, float] = {}
    for m in settings.m_grid:
        model, scores, pi = build_structure(x_struct, y_struct, float(m), settings, fixed_inputs)
        model, perf = tune(model, x_tune, y_tune, settings)
        validity[float(m)] = scores
        pis[float(m)] = pi.tolist()
        pi_vs_m[float(m)] = perf
        if best is None or perf < best[0]:
            best = (perf, model)
    assert best is not None  # m_grid is non-empty (FitSettings)
    chosen = best[1]
    report = MisoReport(chosen.m, chosen.n_rules, validity, pis, pi_vs_m, chosen.inputs.tolist())
    return chosen, report

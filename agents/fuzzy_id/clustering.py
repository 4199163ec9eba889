"""Fuzzy c-means on the output data and the cluster validity S_c (seed 001, eqs. 6–7).

The structure of each MISO model starts by clustering the *output* (torque) data with fuzzy
c-means; the number of clusters (= rules) c is the minimiser of the validity index of
Fukuyama and Sugeno (the seed's [13], eq. 6)

    S_c = Σ_k Σ_i u_ik^m ( ‖x_k − v_i‖² − ‖v_i − v̄‖² ),

small for compact (first term) and well-separated (second term) clusters. The iteration of
:func:`fuzzy_c_means` reproduces ``skfuzzy.cmeans`` step for step (same normalisation, same
``eps`` floors, same stopping rule), so that the two agree on the same initial partition.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]
_EPS = float(np.finfo(np.float64).eps)


@dataclass(frozen=True)
class FCMResult:
    """Result of :func:`fuzzy_c_means`.

    Attributes:
        centers: cluster centres v_i, ``(c, features)``.
        u: memberships u_ik (eq. 7) of the final centres, ``(c, N)``; columns sum to 1.
        objective: history of J_m = Σ u^m ‖x − v‖², one entry per iteration.
        n_iter: number of iterations run.
    """

    centers: Array
    u: Array
    objective: Array
    n_iter: int


def _as_samples(x: Array) -> Array:
    """Data as ``(N, features)``; a 1-D array is N scalar samples."""
    x = np.asarray(x, dtype=np.float64)
    if x.ndim == 1:
        x = x[:, None]
    if x.ndim != 2 or x.shape[0] < 1 or not np.all(np.isfinite(x)):
        raise ValueError(f"data of shape {x.shape}: need finite samples of shape (N,) or (N, features)")
    return x


def _inverse_power_partition(d: Array, m: float) -> Array:
    """Columns of d^(−2/(m−1)) normalised to sum 1, computed overflow-safe as skfuzzy does."""
    x = np.fmax(d / d.max(axis=0, keepdims=True), _EPS)
    x = (x / x.min(axis=0, keepdims=True)) ** (-2.0 / (m - 1.0))
    return np.asarray(x / x.sum(axis=0, keepdims=True))


def _check_m(m: float) -> None:
    if not np.isfinite(m) or m <= 1.0:
        raise ValueError(f"m={m!r}: the fuzziness parameter must be a finite number > 1")


def fcm_memberships(x: Array, centers: Array, m: float) -> Array:
    """Memberships u_ik of samples to given centres (seed 001, eq. 7).

    u_ik = [ Σ_j (‖x_k − v_i‖ / ‖x_k − v_j‖)^{2/(m−1)} ]⁻¹, with distances floored at machine eps
    (as skfuzzy) so that a sample on a centre gets membership ≈ 1 there.

    Args:
        x: samples ``(N,)`` or ``(N, features)``.
        centers: ``(c, features)`` (or ``(c,)`` for scalar data).
        m: fuzziness parameter > 1.

    Returns:
        ``(c, N)`` memberships; each column sums to 1.
    """
    _check_m(m)
    xs = _as_samples(x)
    v = np.asarray(centers, dtype=np.float64).reshape(-1, xs.shape[1])
    d = np.fmax(np.sqrt(((v[:, None, :] - xs[None, :, :]) ** 2).sum(axis=2)), _EPS)
    return _inverse_power_partition(d, m)


def fuzzy_c_means(
    x: Array,
    n_clusters: int,
    m: float = 2.0,
    *,
    tol: float = 1e-5,
    max_iter: int = 300,
    init: Array | None = None,
    seed: int | None = 0,
) -> FCMResult:
    """Fuzzy c-means clustering (the seed's [7]; iteration identical to ``skfuzzy.cmeans``).

    Args:
        x: samples ``(N,)`` or ``(N, features)``.
        n_clusters: c ≥ 2 (≤ N).
        m: fuzziness parameter > 1.
        tol: stop when the Frobenius norm of the change of the partition matrix is below this.
        max_iter: maximum number of iterations (≥ 1).
        init: optional initial partition ``(c, N)``; default: random columns from
            ``numpy.random.default_rng(seed)``, normalised to sum to one.
        seed: seed of the random initial partition (ignored when ``init`` is given).
    """
    _check_m(m)
    xs = _as_samples(x)
    n = xs.shape[0]
    if int(n_clusters) != n_clusters or not 2 <= n_clusters <= n:
        raise ValueError(f"n_clusters={n_clusters!r}: must be an integer in [2, N={n}]")
    if int(max_iter) != max_iter or max_iter < 1:
        raise ValueError(f"max_iter={max_iter!r}: must be an integer ≥ 1")
    c = int(n_clusters)
    if init is None:
        u0 = np.random.default_rng(seed).random((c, n))
        u0 /= u0.sum(axis=0, keepdims=True)
    else:
        u0 = np.asarray(init, dtype=np.float64)
        if u0.shape != (c, n) or np.any(~np.isfinite(u0)) or np.any(u0 < 0):
            raise ValueError(f"init of shape {u0.shape}: need finite, non-negative ({c}, {n})")
    u = np.fmax(u0, _EPS)
    history = []
    centers = np.zeros((c, xs.shape[1]))
    it = 0
    for it in range(1, int(max_iter) + 1):  # noqa: B007 - n_iter is reported
        u_old = u
        un = np.fmax(u_old / u_old.sum(axis=0, keepdims=True), _EPS)
        um = un**m
        # einsum/sum rather than BLAS: these products are tiny and BLAS threading only adds overhead
        centers = np.einsum("cn,nf->cf", um, xs) / um.sum(axis=1, keepdims=True)
        d = np.fmax(np.sqrt(((centers[:, None, :] - xs[None, :, :]) ** 2).sum(axis=2)), _EPS)
        history.append(float((um * d**2).sum()))
        u = _inverse_power_partition(d, m)
        diff = u - u_old
        if np.sqrt(np.sum(diff * diff)) < tol:  # Frobenius norm, as skfuzzy
            break
    return FCMResult(centers=centers, u=u, objective=np.asarray(history), n_iter=it)


def quantile_init(x: Array, n_clusters: int, m: float) -> Array:
    """Deterministic initial partition: memberships (eq. 7) to centres at evenly spaced quantiles.

    For the scalar output data of seed 001 this starts FCM close to its solution and makes the
    clustering independent of a random seed. Multi-dimensional data use the quantiles of each
    feature independently.
    """
    xs = _as_samples(x)
    probs = (np.arange(n_clusters) + 0.5) / n_clusters
    centers = np.quantile(xs, probs, axis=0)
    # Spread coincident quantiles (e.g. many repeated values) so that no two centres coincide.
    centers = centers + 1e-9 * (np.std(xs, axis=0) + 1.0) * np.arange(n_clusters)[:, None]
    return fcm_memberships(xs, centers, m)


def cluster_validity(x: Array, u: Array, centers: Array, m: float) -> float:
    """Fukuyama–Sugeno validity index S_c of a fuzzy partition (seed 001, eq. 6).

    v̄ = Σ_i Σ_k u_ik^m x_k / Σ_i Σ_k u_ik^m is the fuzzy total mean. Smaller is better.

    Args:
        x: samples ``(N,)`` or ``(N, features)``.
        u: memberships ``(c, N)``.
        centers: ``(c, features)``.
        m: fuzziness parameter > 1.
    """
    _check_m(m)
    xs = _as_samples(x)
    v = np.asarray(centers, dtype=np.float64).reshape(-1, xs.shape[1])
    um = np.asarray(u, dtype=np.float64) ** m
    if um.shape != (v.shape[0], xs.shape[0]):
        raise ValueError(f"u of shape {um.shape}: need (c={v.shape[0]}, N={xs.shape[0]})")
    v_bar = (um.sum(axis=0) @ xs) / um.sum()
    compact = ((v[:, None, :] - xs[None, :, :]) ** 2).sum(axis=2)
    separate = ((v - v_bar) ** 2).sum(axis=1)[:, None]
    return float((um * (compact - separate)).sum())


def select_n_clusters(
    x: Array,
    m: float,
    cluster_range: tuple[int, int] = (2, 8),
    *,
    tol: float = 1e-5,
    max_iter: int = 300,
) -> tuple[int, dict[int, float], dict[int, FCMResult]]:
    """Number of clusters c minimising S_c over ``cluster_range`` (inclusive; seed 001, Fig. 3).

    Returns:
        ``(c_best, {c: S_c}, {c: FCMResult})``; every run starts from :func:`quantile_init`.
    """
    lo, hi = cluster_range
    if int(lo) != lo or int(hi) != hi or not 2 <= lo <= hi:
        raise ValueError(f"cluster_range={cluster_range!r}: need integers 2 ≤ low ≤ high")
    xs = _as_samples(x)
    scores: dict[int, float] = {}
    fits: dict[int, FCMResult] = {}
    for c in range(int(lo), int(hi) + 1):
        fit = fuzzy_c_means(xs, c, m, tol=tol, max_iter=max_iter, init=quantile_init(xs, c, m))
        fits[c] = fit
        scores[c] = cluster_validity(xs, fit.u, fit.centers, m)
    best = min(scores, key=scores.__getitem__)
    return best, scores, fits

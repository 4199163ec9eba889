"""The benchmark's statistics: the seeds-are-samples check, the bootstrap CI, the IQM and the summary.

The CI is scipy's percentile bootstrap of the mean with a fixed seed, the IQM scipy's 25 % trimmed
mean. A CI (and an IQM) is given only over ≥ 2 distinct episodes: a one-episode cell — or one whose
seeds all gave the same episode — gets its value and no CI.
"""

from __future__ import annotations

from collections.abc import Collection
from typing import Any

import numpy as np
import pandas as pd
import scipy.stats

#: columns of results.csv that identify an episode or measure the machine, not the episode
NON_EPISODE_COLUMNS = ("policy", "condition", "env_id", "seed", "compute_mean_us", "compute_p99_us")
#: bootstrap resamples per CI (scipy's default)
N_RESAMPLES = 9999


class IdenticalSeedsError(RuntimeError):
    """A multi-seed cell whose episodes are all identical: a CI over them would be fake."""


def episode_columns(table: pd.DataFrame) -> list[str]:
    """The columns that describe an episode (every metric; not the ids or measured compute times)."""
    return [c for c in table.columns if c not in NON_EPISODE_COLUMNS]


def distinct_episodes(rows: pd.DataFrame) -> int:
    """How many different episodes ``rows`` holds (rows equal in every episode column, NaN = NaN,
    count once)."""
    cols = episode_columns(rows)
    return len(rows.drop_duplicates(subset=cols)) if cols else min(len(rows), 1)


def identical_seed_groups(table: pd.DataFrame) -> list[tuple[str, str, str, int]]:
    """(env, condition, policy, n) of every cell with n ≥ 2 seeds whose episodes are all identical:
    a deterministic condition dressed up as n samples."""
    return [(env_id, cond, policy, len(grp))
            for (env_id, cond, policy), grp in table.groupby(["env_id", "condition", "policy"], sort=False)
            if len(grp) >= 2 and distinct_episodes(grp) == 1]


def check_seeds_differ(table: pd.DataFrame) -> None:
    """Refuse (:class:`IdenticalSeedsError`) a table in which a multi-seed cell's episodes are all identical."""
    bad = identical_seed_groups(table)
    if bad:
        cells = "; ".join(f"{env} / {cond} / {pol} ({n} seeds)" for env, cond, pol, n in bad)
        raise IdenticalSeedsError(
            f"{len(bad)} multi-seed cell(s) gave identical episodes for every seed, so a CI over them would be "
            f"fake: {cells}. Make the condition draw something per seed (e.g. random_initial_error) or run it "
            "as one episode (Setting.draws=None)."
        )


def bootstrap_ci(values: np.ndarray, n_resamples: int = N_RESAMPLES, seed: int = 0) -> tuple[float, float]:
    """95 % percentile-bootstrap CI of the mean (:func:`scipy.stats.bootstrap`, ``method="percentile"``,
    resampled with ``numpy.random.default_rng(seed)``, so a table is reproducible); non-finite values
    are dropped, a single value gives (v, v), none gives NaNs.

    Percentile rather than BCa: with the benchmark's 5 seeds the jackknife acceleration BCa needs is
    itself noisy, and a metric that is constant over the seeds (a saturated peak input) makes BCa
    return NaN with a warning, where the percentile interval is the honest (v, v)."""
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return float("nan"), float("nan")
    if v.size == 1:
        return float(v[0]), float(v[0])
    res = scipy.stats.bootstrap((v,), np.mean, n_resamples=n_resamples, confidence_level=0.95,
                                method="percentile", rng=np.random.default_rng(seed))
    return float(res.confidence_interval.low), float(res.confidence_interval.high)


def iqm(values: np.ndarray) -> float:
    """Interquartile mean, the robust RL aggregate of Agarwal et al. 2021: :func:`scipy.stats.trim_mean`
    cutting 25 % at each end (of the finite values; NaN if there are none)."""
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    return float(scipy.stats.trim_mean(v, 0.25)) if v.size else float("nan")


def summarize(table: pd.DataFrame, metrics: list[str], rl_policies: Collection[str] = ()) -> pd.DataFrame:
    """Per (env, condition, policy), in order of appearance: ``episodes``, ``distinct_episodes``,
    ``failed`` (count), and per metric its mean, the bounds of its 95 % bootstrap CI of the mean
    (``<metric>_ci_low``, ``<metric>_ci_high``) and, for ``rl_policies``, its IQM (``<metric>_iqm``).
    The CI (and IQM) are given only over ≥ 2 distinct episodes; a one-episode cell gets its value and
    NaN bounds."""
    rows = []
    for (env_id, cond, policy), grp in table.groupby(["env_id", "condition", "policy"], sort=False):
        distinct = distinct_episodes(grp)
        row: dict[str, Any] = {"env_id": env_id, "condition": cond, "policy": policy, "episodes": len(grp),
                               "distinct_episodes": distinct,
                               "failed": int(grp["failed"].sum()) if "failed" in grp else 0}
        for m in metrics:
            if m not in grp:
                continue
            vals = grp[m].to_numpy(float)
            row[m] = float(np.nanmean(vals)) if np.isfinite(vals).any() else float("nan")
            lo, hi = bootstrap_ci(vals) if distinct >= 2 else (float("nan"), float("nan"))
            row[f"{m}_ci_low"], row[f"{m}_ci_high"] = lo, hi
            if distinct >= 2 and policy in rl_policies:
                row[f"{m}_iqm"] = iqm(vals)
        rows.append(row)
    return pd.DataFrame(rows)

"""The benchmark's statistics: the seeds-are-samples check, the bootstrap CI, the IQM and the summary.

A CI (and an IQM) is given only over ≥ 2 distinct episodes: a one-episode cell — or one whose
seeds all gave the same episode — gets its value and no CI.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

#: columns of results.csv that identify an episode or measure the machine, not the episode
NON_EPISODE_COLUMNS = ("policy", "condition", "env_id", "seed", "compute_mean_us", "compute_p99_us")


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


def bootstrap_ci(values: np.ndarray, n_boot: int = 2000, seed: int = 0) -> tuple[float, float]:
    """95 % percentile-bootstrap CI of the mean (NaN-free values; a single value gives (v, v))."""
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return float("nan"), float("nan")
    if v.size == 1:
        return float(v[0]), float(v[0])
    rng = np.random.default_rng(seed)
    means = rng.choice(v, size=(n_boot, v.size), replace=True).mean(axis=1)
    return float(np.percentile(means, 2.5)), float(np.percentile(means, 97.5))


def iqm(values: np.ndarray) -> float:
    """Interquartile mean (mean of the middle 50 %), the robust RL aggregate of Agarwal et al. 2021."""
    v = np.sort(np.asarray(values, float)[np.isfinite(values)])
    if v.size == 0:
        return float("nan")
    lo, hi = int(np.floor(0.25 * v.size)), int(np.ceil(0.75 * v.size))
    return float(v[lo:max(hi, lo + 1)].mean())


def format_ci(lo: float, hi: float) -> str:
    """``"[lo, hi]"`` with 3 significant digits, or up to 6 where 3 would print a real, narrow spread
    as a zero-width interval."""
    for digits in range(3, 7):
        text = f"[{lo:.{digits}g}, {hi:.{digits}g}]"
        if lo == hi or f"{lo:.{digits}g}" != f"{hi:.{digits}g}":
            break
    return text


def summarize(table: pd.DataFrame, metrics: list[str], rl_policies: set[str]) -> pd.DataFrame:
    """Per (env, condition, policy): mean, 95 % CI and (RL) IQM of each metric. The CI (and IQM)
    are given only over ≥ 2 distinct episodes; a one-episode cell gets its value and an empty CI."""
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
            if distinct >= 2:
                row[f"{m}_ci95"] = format_ci(*bootstrap_ci(vals))
                if policy in rl_policies:
                    row[f"{m}_iqm"] = iqm(vals)
            else:
                row[f"{m}_ci95"] = ""
        rows.append(row)
    return pd.DataFrame(rows)

"""The benchmark's ``report.md``: per env a condition legend, a ``mean [95 % CI]`` table, a bar plot
and error curves; then each paper's reproduction.

A multi-seed row is the mean over its episodes with its CI (and, for RL agents, the IQM); a
one-episode row (a deterministic setting, run once) shows its value without a CI.
"""

from __future__ import annotations

import importlib
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from fuzzy_envs.evaluation import Trajectory
from fuzzybench.benchmark.conditions import Setting, Task
from fuzzybench.repro.common import PAPERS, markdown_table, write_json_atomic

__all__ = ["CARTESIAN_METRICS", "TRACKING_METRICS", "env_section", "format_ci", "header_lines", "report_rows",
           "reproduction_sections", "tracking_curves"]

TRACKING_METRICS = ["rms_j1", "rms_j2", "rms_j3", "rms_j4", "max_error_j1", "max_error_j2", "l2_deg",
                    "peak_input_j1", "peak_input_j2", "saturated_fraction_j1", "saturated_fraction_j2",
                    "input_variation_j1", "input_variation_j2", "compute_mean_us"]
CARTESIAN_METRICS = ["e_max", "e_avg", "e_ss", "time_to_tol", "compute_mean_us"]


def format_ci(lo: float, hi: float) -> str:
    """``"[lo, hi]"`` with 3 significant digits, or up to 6 where 3 would print a real, narrow spread
    as a zero-width interval."""
    for digits in range(3, 7):
        text = f"[{lo:.{digits}g}, {hi:.{digits}g}]"
        if lo == hi or f"{lo:.{digits}g}" != f"{hi:.{digits}g}":
            break
    return text


def _ci_bounds(row: pd.Series, metric: str) -> tuple[float, float]:
    """(low, high) of ``metric``'s CI in a summary row; NaNs where it has none (a one-episode cell)."""
    return float(row.get(f"{metric}_ci_low", np.nan)), float(row.get(f"{metric}_ci_high", np.nan))


def report_rows(sub: pd.DataFrame, metrics: list[str], rl_policies: set[str]) -> list[dict[str, Any]]:
    """Markdown rows of one env: ``mean [95 % CI]`` per metric that this env reports (all-NaN
    columns dropped), with the IQM appended for RL agents; a one-episode row shows its value only."""
    shown = [m for m in metrics if m in sub and np.isfinite(sub[m].to_numpy(float)).any()]
    rows = []
    for _, r in sub.iterrows():
        row: dict[str, Any] = {"condition": r["condition"], "policy": r["policy"], "episodes": r["episodes"],
                               "failed": r["failed"]}
        for m in shown:
            lo, hi = _ci_bounds(r, m)
            ci = format_ci(lo, hi) if np.isfinite(lo) and np.isfinite(hi) else ""
            cell = f"{r[m]:.3g} {ci}".rstrip()
            iqm_value = r.get(f"{m}_iqm", float("nan"))
            if ci and r["policy"] in rl_policies and np.isfinite(iqm_value):
                cell += f" (IQM {iqm_value:.3g})"
            row[m] = cell
        rows.append(row)
    return rows


def plot_bars(summary: pd.DataFrame, metric: str, path: Path) -> None:
    """One bar group per condition, a bar per policy (mean; error bars = bootstrap CI, none for
    a one-episode condition)."""
    from fuzzy_envs.plotting import plt, save_figure

    conds = list(dict.fromkeys(summary["condition"]))
    pols = list(dict.fromkeys(summary["policy"]))
    fig, ax = plt.subplots(figsize=(max(6.0, 1.6 * len(conds) * max(1, len(pols)) / 3), 4.0))
    width = 0.8 / max(1, len(pols))
    for k, pol in enumerate(pols):
        sub = summary[summary["policy"] == pol].set_index("condition")
        means = np.array([sub[metric].get(c, np.nan) if metric in sub else np.nan for c in conds], float)
        lohi = np.array([_ci_bounds(sub.loc[c], metric) if c in sub.index else (np.nan, np.nan)
                         for c in conds], float).reshape(-1, 2)
        err = np.abs(np.vstack([means - lohi[:, 0], lohi[:, 1] - means]))
        err = np.nan_to_num(err)  # a one-episode bar has no error bar
        ax.bar(np.arange(len(conds)) + k * width, means, width, yerr=err, capsize=2, label=pol)
    ax.set_xticks(np.arange(len(conds)) + 0.4 - width / 2, conds, rotation=15, fontsize=8)
    ax.set_ylabel(metric)
    values = summary[metric].to_numpy(float) if metric in summary else np.array([])
    finite = values[np.isfinite(values)]
    if finite.size and np.all(finite > 0):  # errors span decades: log scale when possible
        ax.set_yscale("log")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3, axis="y")
    save_figure(fig, path)


def header_lines(n_tasks: int, seeds: Sequence[int], quick: bool, executor: str, wall_s: float) -> list[str]:
    """The report's title and the paragraph saying what the numbers are."""
    return ["# fuzzy_envs benchmark", "",
            f"{n_tasks} policy × setting cells, seeds {list(seeds)} per multi-seed condition (seed 0 for a "
            f"one-episode condition), quick={quick}, executor {executor}; sweep wall time "
            f"{wall_s:.0f} s.",
            "Joint errors in rad (rms and max after each setting's metric start time), `l2_deg` = seed 004's "
            "L2[q̃] in degrees, inputs in V (planar2) or N·m, `compute_mean_us` = mean predict() time measured "
            "in the evaluation loop. A multi-seed row is the mean over its episodes with `[95 % bootstrap CI of "
            "the mean]` (and `IQM`, the interquartile mean, for RL); each seed draws what the condition table of "
            "its env says, and the sweep checked that the seeds gave different episodes. A one-episode row "
            "(`episodes` = 1: a deterministic setting, run once) shows its value without a CI.", ""]


def env_section(env_id: str, sub: pd.DataFrame, settings: list[Setting], n_seeds: int, metrics: list[str],
                rl_policies: set[str], curves: dict[str, dict[str, Trajectory]], out: Path) -> list[str]:
    """One env's section: condition legend, table, bar plot (``out/plots``) and, per condition, the
    seed-0 error curves of every policy (``curves``: condition → policy → trajectory)."""
    from fuzzy_envs.plotting import plot_tracking

    legend = [{"condition": s.name, "episodes": n_seeds if s.multi_seed else 1,
               "each seed draws": s.draws or "nothing (deterministic: one episode)",
               "env kwargs": ", ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v!r}"
                                       for k, v in s.env_kwargs.items()) or "(defaults)"}
              for s in settings if s.env_id == env_id]
    lines = [f"## {env_id}", "", markdown_table(legend), "", markdown_table(report_rows(sub, metrics, rl_policies)),
             ""]
    keys = [k for k in ("rms_j1", "e_avg") if k in sub and np.isfinite(sub[k].to_numpy(float)).any()]
    if keys:
        plot_bars(sub, keys[0], out / "plots" / f"{env_id}_{keys[0]}_bars.png")
        lines += [f"![{keys[0]}](plots/{env_id}_{keys[0]}_bars.png)", ""]
    for cond in dict.fromkeys(sub["condition"]):
        if curves.get(cond):
            name = f"{env_id}_{''.join(ch if ch.isalnum() else '_' for ch in cond)}_tracking.png"
            plot_tracking(curves[cond], out / "plots" / name, title=f"{env_id}: {cond} (seed 0)")
    return lines


def tracking_curves(tasks: list[Task], trajectories: list[Trajectory | None],
                    env_id: str) -> dict[str, dict[str, Trajectory]]:
    """condition → policy → seed-0 trajectory of ``env_id``'s tasks (the ones with more than one sample)."""
    out: dict[str, dict[str, Trajectory]] = {}
    for t, tr in zip(tasks, trajectories):
        if t.env_id == env_id and tr is not None and len(tr.t) > 1:
            out.setdefault(t.condition, {})[t.policy] = tr
    return out


def reproduction_sections(out: Path, quick: bool) -> list[str]:
    """Run every paper's reproduction (quick or full) into ``out/repro/NNN`` and return its report for
    inclusion."""
    lines = ["", "## Paper reproductions", ""]
    for paper in PAPERS:
        try:
            module = importlib.import_module(f"fuzzybench.repro.paper{paper}")
        except ImportError as exc:
            lines += [f"### Seed {paper}", "", f"(not available: {exc})", ""]
            continue
        target = out / "repro" / paper
        target.mkdir(parents=True, exist_ok=True)
        t0 = time.perf_counter()
        try:
            results = module.run(target, quick=quick)
            write_json_atomic(target / "results.json", results)
            report = (target / "report.md").read_text() if (target / "report.md").exists() else "(no report.md)"
        except Exception as exc:
            report = f"**reproduction failed**: {type(exc).__name__}: {exc}"
        lines += [f"### Seed {paper} ({time.perf_counter() - t0:.0f} s, quick={quick})", "", report, ""]
    return lines

"""The benchmark report — the project's main job.

``python scripts/benchmark.py --out results/benchmark [--quick] [--executor local|ray] [--workers N]``

Every available policy (PD, PD+g, CTC, each fuzzy method, shipped SB3 models) × every env it applies
to × condition (nominal; payload unknown to the nominal model; ±20 % plant parameter perturbation;
torque disturbance + sensor noise) × seeds → one tidy table ``results.csv`` (a row per episode),
``summary.csv`` and ``report.md`` with the mean and a 95 % bootstrap CI over seeds (and the IQM for
RL agents), bar plots and error curves, and each paper's reproduction table (``--no-repro`` skips
them). The sweep runs on local processes by default, or on a Ray cluster with ``--executor ray``;
the table is identical either way (each task is a pure function of its arguments) except the
measured compute-time columns.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))

import numpy as np
import pandas as pd
from policies import RL_MODELS, available_policies
from repro.common import PAPERS, markdown_table, write_json_atomic, write_text_atomic

import fuzzy_envs
from fuzzy_envs.evaluation import Trajectory, evaluate, write_csv_atomic

TRACKING_METRICS = ["rms_j1", "rms_j2", "rms_j3", "rms_j4", "max_error_j1", "max_error_j2", "l2_deg",
                    "peak_input_j1", "peak_input_j2", "saturated_fraction_j1", "saturated_fraction_j2",
                    "compute_mean_us"]
CARTESIAN_METRICS = ["e_max", "e_avg", "e_ss", "time_to_tol", "compute_mean_us"]
#: env id → control period [s] the shipped RL models act at (from their listing)
RL_CONTROL_DT = {env: need["control_dt"] for _, _, envs, need in RL_MODELS.values() for env in envs
                 if "control_dt" in need}
TRACKING_ENVS = {  # env id → (payload of the "unknown payload" condition [kg], torque disturbance σ [N·m])
    "Planar2Track-v0": (0.205, 0.02),
    "DirectDrive2Track-v0": (0.5, 1.0),
    "ScaraTrack-v0": (4.0, 1.0),
}


@dataclass(frozen=True)
class Task:
    """One cell of the sweep: a policy (by name) on one env setting for a list of seeds."""

    policy: str
    condition: str
    env_id: str
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    seeds: tuple[int, ...] = (0,)


def conditions(env_ids: list[str], quick: bool) -> list[tuple[str, str, dict[str, Any]]]:
    """(condition name, env id, kwargs) for every env; tracking envs get the four conditions."""
    out = []
    for env_id in env_ids:
        if env_id in TRACKING_ENVS:
            payload, dist = TRACKING_ENVS[env_id]
            short = {"duration": 4.0} if quick and env_id != "ScaraTrack-v0" else {}
            out += [
                ("nominal", env_id, dict(short)),
                (f"payload {payload} kg (unknown)", env_id, {"payload_kg": payload, **short}),
                ("plant ±20 %", env_id, {"plant_perturbation": 0.2, **short}),
                ("disturbance + noise", env_id, {"torque_disturbance": dist, "sensor_noise": 1e-3, **short}),
            ]
            if env_id in RL_CONTROL_DT:  # the shipped RL models act every 10 ms: compare all at that rate
                out.append((f"payload {payload} kg (unknown), 10 ms control", env_id,
                            {"payload_kg": payload, "control_dt": RL_CONTROL_DT[env_id], **short}))
        else:
            out.append(("nominal", env_id, {}))
    return out


def run_task(task: Task) -> tuple[pd.DataFrame, Trajectory | None]:
    """Evaluate one task (in whatever process the executor chose); returns rows + seed-0 trajectory."""
    factory = available_policies()[task.policy].factory
    trajs: list[Trajectory] = []
    df = evaluate(factory, task.env_id, task.seeds, policy_name=task.policy, trajectories=trajs, **task.env_kwargs)
    df.insert(1, "condition", task.condition)
    return df, (trajs[0] if trajs else None)


def execute(tasks: list[Task], executor: str, workers: int) -> list[tuple[pd.DataFrame, Trajectory | None]]:
    """Run tasks locally (processes) or on Ray; results in task order either way."""
    if executor == "ray":
        try:
            import ray
        except ImportError as exc:
            raise SystemExit("--executor ray needs the optional extra: pip install -e '.[ray]'") from exc
        started = not ray.is_initialized()
        if started:
            # a local instance on loopback only; workers import this script's folder
            scripts = str(Path(__file__).resolve().parent)
            path = os.pathsep.join(p for p in (scripts, os.environ.get("PYTHONPATH", "")) if p)
            ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False,
                     _node_ip_address="127.0.0.1", runtime_env={"env_vars": {"PYTHONPATH": path}})
        try:
            remote = ray.remote(run_task)
            return ray.get([remote.remote(t) for t in tasks])
        finally:
            if started:
                ray.shutdown()
    if executor != "local":
        raise SystemExit(f"unknown executor {executor!r}; allowed: local, ray")
    if workers <= 1:
        return [run_task(t) for t in tasks]
    with ProcessPoolExecutor(max_workers=workers) as pool:
        return list(pool.map(run_task, tasks))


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


def summarize(table: pd.DataFrame, metrics: list[str], rl_policies: set[str]) -> pd.DataFrame:
    """Per (env, condition, policy): mean, 95 % CI and (RL) IQM of each metric."""
    rows = []
    for (env_id, cond, policy), grp in table.groupby(["env_id", "condition", "policy"], sort=False):
        row: dict[str, Any] = {"env_id": env_id, "condition": cond, "policy": policy, "episodes": len(grp),
                               "failed": int(grp["failed"].sum()) if "failed" in grp else 0}
        for m in metrics:
            if m not in grp:
                continue
            vals = grp[m].to_numpy(float)
            lo, hi = bootstrap_ci(vals)
            row[m] = float(np.nanmean(vals)) if np.isfinite(vals).any() else float("nan")
            row[f"{m}_ci95"] = f"[{lo:.3g}, {hi:.3g}]"
            if policy in rl_policies:
                row[f"{m}_iqm"] = iqm(vals)
        rows.append(row)
    return pd.DataFrame(rows)


def report_rows(sub: pd.DataFrame, metrics: list[str], rl_policies: set[str]) -> list[dict[str, Any]]:
    """Markdown rows of one env: ``mean [95 % CI]`` per metric that this env reports (all-NaN
    columns dropped), with the IQM appended for RL agents."""
    shown = [m for m in metrics if m in sub and np.isfinite(sub[m].to_numpy(float)).any()]
    rows = []
    for _, r in sub.iterrows():
        row: dict[str, Any] = {"condition": r["condition"], "policy": r["policy"], "failed": r["failed"]}
        for m in shown:
            cell = f"{r[m]:.3g} {r[f'{m}_ci95']}"
            if r["policy"] in rl_policies and f"{m}_iqm" in r:
                cell += f" (IQM {r[f'{m}_iqm']:.3g})"
            row[m] = cell
        rows.append(row)
    return rows


def plot_bars(summary: pd.DataFrame, metric: str, path: Path) -> None:
    """One bar group per condition, a bar per policy (mean; error bars = bootstrap CI)."""
    from fuzzy_envs.plotting import plt, save_figure

    conds = list(dict.fromkeys(summary["condition"]))
    pols = list(dict.fromkeys(summary["policy"]))
    fig, ax = plt.subplots(figsize=(max(6.0, 1.6 * len(conds) * max(1, len(pols)) / 3), 4.0))
    width = 0.8 / max(1, len(pols))
    for k, pol in enumerate(pols):
        sub = summary[summary["policy"] == pol].set_index("condition")
        means = [sub[metric].get(c, np.nan) if metric in sub else np.nan for c in conds]
        ci = [sub[f"{metric}_ci95"].get(c, "[nan, nan]") if f"{metric}_ci95" in sub else "[nan, nan]"
              for c in conds]
        lohi = np.array([[float(x) for x in s.strip("[]").split(",")] for s in ci])
        err = np.abs(np.vstack([np.array(means) - lohi[:, 0], lohi[:, 1] - np.array(means)]))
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


def reproduction_sections(out: Path, quick: bool) -> list[str]:
    """Run every paper's reproduction (quick or full) and return its report for inclusion."""
    lines = ["", "## Paper reproductions", ""]
    for paper in PAPERS:
        try:
            module = importlib.import_module(f"repro.paper{paper}")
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


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("results/benchmark"))
    ap.add_argument("--quick", action="store_true", help="shortened episodes and quick reproductions")
    ap.add_argument("--seeds", type=int, default=None, help="number of seeds (default 5; quick 5 as well)")
    ap.add_argument("--executor", default="local", help="local (processes) or ray")
    ap.add_argument("--workers", type=int, default=2, help="parallel processes / Ray CPUs")
    ap.add_argument("--policies", nargs="*", default=None, help="restrict to these policy names")
    ap.add_argument("--envs", nargs="*", default=None, help="restrict to these env ids")
    ap.add_argument("--no-repro", action="store_true", help="skip the paper reproductions")
    args = ap.parse_args(argv)
    seeds = tuple(range(args.seeds or 5))
    policies = available_policies()
    if args.policies:
        unknown = sorted(set(args.policies) - set(policies))
        if unknown:
            ap.error(f"unknown policy name(s) {unknown}; available: {sorted(policies)}")
        policies = {k: v for k, v in policies.items() if k in args.policies}
    env_ids = list(fuzzy_envs.ENV_IDS)
    if args.envs:
        unknown = sorted(set(args.envs) - set(env_ids))
        if unknown:
            ap.error(f"unknown env id(s) {unknown}; registered: {env_ids}")
        env_ids = args.envs
    tasks = [
        Task(name, cond, env_id, kwargs, seeds)
        for cond, env_id, kwargs in conditions(env_ids, args.quick)
        for name, (_, envs, need) in policies.items()
        if ((envs is None and env_id in TRACKING_ENVS) or (envs is not None and env_id in envs))
        and all(kwargs.get(k) == v for k, v in need.items())
    ]
    start = time.perf_counter()
    print(f"{len(tasks)} tasks × {len(seeds)} seeds on {args.executor} ({args.workers} workers)", flush=True)
    results = execute(tasks, args.executor, args.workers)
    table = pd.concat([df for df, _ in results], ignore_index=True)
    args.out.mkdir(parents=True, exist_ok=True)
    write_csv_atomic(table, args.out / "results.csv")
    rl = {name for name in policies if name in RL_MODELS}
    metrics = TRACKING_METRICS + [m for m in CARTESIAN_METRICS if m in table.columns and m not in TRACKING_METRICS]
    summary = summarize(table, metrics, rl)
    write_csv_atomic(summary, args.out / "summary.csv")

    from fuzzy_envs.plotting import plot_tracking

    lines = ["# fuzzy_envs benchmark", "",
             f"{len(tasks)} policy × setting cells, seeds {list(seeds)}, quick={args.quick}, executor "
             f"{args.executor}; sweep wall time {time.perf_counter() - start:.0f} s.",
             "Joint errors in rad (rms and max after each setting's metric start time), `l2_deg` = seed 004's "
             "L2[q̃] in degrees, inputs in V (planar2) or N·m, `compute_mean_us` = mean predict() time measured "
             "in the evaluation loop. Means over seeds; `_ci95` = 95 % bootstrap CI of the mean; `_iqm` (RL only) "
             "= interquartile mean.", ""]
    for env_id in env_ids:
        sub = summary[summary["env_id"] == env_id]
        if sub.empty:
            continue
        lines += [f"## {env_id}", "", markdown_table(report_rows(sub, metrics, rl)), ""]
        keys = [k for k in ("rms_j1", "e_avg") if k in sub and np.isfinite(sub[k].to_numpy(float)).any()]
        key = keys[0] if keys else None
        if key is not None:
            plot_bars(sub, key, args.out / "plots" / f"{env_id}_{key}_bars.png")
            lines += [f"![{key}](plots/{env_id}_{key}_bars.png)", ""]
        for cond in dict.fromkeys(sub["condition"]):
            curves = {t.policy: tr for t, (_, tr) in zip(tasks, results)
                      if t.env_id == env_id and t.condition == cond and tr is not None and len(tr.t) > 1}
            if curves:
                name = f"{env_id}_{''.join(ch if ch.isalnum() else '_' for ch in cond)}_tracking.png"
                plot_tracking(curves, args.out / "plots" / name, title=f"{env_id}: {cond} (seed 0)")
    if not args.no_repro:
        lines += reproduction_sections(args.out, args.quick)
    write_text_atomic(args.out / "report.md", "\n".join(lines))
    print(summary[["env_id", "condition", "policy", *[m for m in ("rms_j1", "l2_deg") if m in summary]]]
          .to_string(index=False))
    print(f"wrote {args.out / 'report.md'} ({time.perf_counter() - start:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""The benchmark report — the project's main job.

``python scripts/benchmark.py --out results/benchmark [--quick] [--executor local|ray] [--workers N]``

Every available policy (PD, PD+g, CTC, each fuzzy method, shipped SB3 models) × every env it applies
to × condition × seeds → one tidy table ``results.csv`` (a row per episode), ``summary.csv`` and
``report.md`` with the mean and a 95 % bootstrap CI over seeds (and the IQM for RL agents), bar
plots and error curves, and each paper's reproduction table (``--no-repro`` skips them). The sweep
runs on local processes by default, or on a Ray cluster with ``--executor ray``; the table is
identical either way (each task is a pure function of its arguments) except the measured
compute-time columns.

**Seeds are samples.** A CI over seeds only means something if the seeds give different episodes,
so every condition is one of two kinds (:func:`conditions` lists them with what they draw):

* *multi-seed*: each seed draws something from the env's seeded ``np_random``, and the row is the
  mean over ``--seeds`` episodes with a 95 % bootstrap CI;
* *one episode*: a deterministic setting (the papers' exact references) is run once (seed 0) and
  reported as that value, without a CI — five copies of one episode are not five samples.

Conditions per env family (E = random initial-error bound, added per joint to the paper's start):

* tracking envs (``Planar2Track``, ``DirectDrive2Track``, ``ScaraTrack``): ``paper reference``
  (the paper's reference, start and plant: one episode — the setting the reproductions compare);
  then, each drawing the initial error e₀ = paper e₀ + U(−E, E) per joint and seed on top of its
  named factor: ``nominal``, ``payload … kg (unknown)`` (the paper's payload, unknown to the nominal
  model), ``plant ±20 %`` (link masses and inertias × U(0.8, 1.2) per seed), ``disturbance +
  noise`` (white torque disturbance and position noise, drawn per step), ``random references``
  (``trajectory="random"``: a sum-of-sines reference drawn per seed — references nobody tuned
  for) and, where shipped RL models act every 10 ms, the payload condition at that control
  period. E is the paper's initial-error size where the paper has one (seed 002: 10°, added to its
  (10°, −10°) start) and otherwise the env's own tracking-error scale σ (its reward's error
  normaliser: direct_drive2 0.02 rad, scara 0.05 rad), since seeds 003 and 004 start on the
  reference.
* reach envs (``*Reach``): ``paper reference`` (the seed's start → far target, one episode) and
  ``random targets`` (``target="random"``: FK of a random joint vector per seed).
* path envs (``*PathTrack``): ``paper reference`` (the seed's path, one episode) and ``random
  lines`` (``path="random_line"``: a straight line from the path's start to a random reachable
  point per seed, in the default path's duration).
* digger envs: ``WireDiggerTrack``: ``paper reference`` (seed 001's harmonic excitation, one
  episode) and ``random references`` (``trajectory="random"``: random excitation per seed);
  ``WireDiggerDig``: ``paper reference`` (the digging cycle in nominal loose regolith, one episode)
  and ``soil ±20 %`` (``soil_spread=0.2``: every soil parameter × U(0.8, 1.2) per seed).

``--quick`` shortens the planar2, direct-drive and digger-tracking episodes to 4 s (SCARA's 2 s,
the kinematic tasks and the 12 s digging cycle run in full).

**Checked, not assumed.** After the sweep, :func:`identical_seed_groups` compares the per-seed
metric rows (every column but the ids and the measured compute times) of each multi-seed cell;
if a cell's rows are all identical the condition is deterministic and its "CI" would be fake:
the benchmark writes ``results.csv`` and refuses to write the report (exit ≠ 0), naming the cells.
In the report a CI is printed only over ≥ 2 distinct episodes (``distinct_episodes`` in
``summary.csv``); a one-episode row shows its value alone.
"""

from __future__ import annotations

import argparse
import importlib
import math
import os
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

import fuzzy_envs
from fuzzy_envs.evaluation import Trajectory, evaluate, write_csv_atomic
from fuzzybench.policies import RL_MODELS, available_policies
from fuzzybench.repro.common import PAPERS, markdown_table, write_json_atomic, write_text_atomic

TRACKING_METRICS = ["rms_j1", "rms_j2", "rms_j3", "rms_j4", "max_error_j1", "max_error_j2", "l2_deg",
                    "peak_input_j1", "peak_input_j2", "saturated_fraction_j1", "saturated_fraction_j2",
                    "compute_mean_us"]
CARTESIAN_METRICS = ["e_max", "e_avg", "e_ss", "time_to_tol", "compute_mean_us"]
#: columns of results.csv that identify an episode or measure the machine, not the episode
NON_EPISODE_COLUMNS = ("policy", "condition", "env_id", "seed", "compute_mean_us", "compute_p99_us")
#: env id → control period [s] the shipped RL models act at (from their listing)
RL_CONTROL_DT = {env: need["control_dt"] for _, _, envs, need in RL_MODELS.values() for env in envs
                 if "control_dt" in need}
#: env id → (payload of the "unknown payload" condition [kg], torque disturbance σ [N·m],
#: random initial-error bound E [rad]: seed 002's 10°; else the env's tracking-error scale σ)
TRACKING_ENVS = {
    "Planar2Track-v0": (0.205, 0.02, math.radians(10.0)),
    "DirectDrive2Track-v0": (0.5, 1.0, 0.02),
    "ScaraTrack-v0": (4.0, 1.0, 0.05),
}
KINEMATIC_REACH = ("Planar2Reach-v0", "Planar4Reach-v0", "Arm7Reach-v0")
KINEMATIC_PATH = ("Planar2PathTrack-v0", "Planar4PathTrack-v0", "Arm7PathTrack-v0")
PAPER_REFERENCE = "paper reference"


@dataclass(frozen=True)
class Setting:
    """One condition on one env: display name, env id, env kwargs and what each seed draws
    (``None``: nothing — a deterministic setting, run as one episode)."""

    name: str
    env_id: str
    env_kwargs: dict[str, Any]
    draws: str | None

    @property
    def multi_seed(self) -> bool:
        return self.draws is not None


@dataclass(frozen=True)
class Task:
    """One cell of the sweep: a policy (by name) on one env setting for a list of seeds."""

    policy: str
    condition: str
    env_id: str
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    seeds: tuple[int, ...] = (0,)


def conditions(env_ids: list[str], quick: bool) -> list[Setting]:
    """The conditions of every env (see the module docstring), each with what a seed draws."""
    out: list[Setting] = []
    for env_id in env_ids:
        if env_id in TRACKING_ENVS:
            payload, dist, e_max = TRACKING_ENVS[env_id]
            short = {"duration": 4.0} if quick and env_id != "ScaraTrack-v0" else {}
            e0 = {"random_initial_error": e_max, **short}
            drawn_e0 = f"initial error + U(±{e_max:.3g} rad)"
            out += [
                Setting(PAPER_REFERENCE, env_id, dict(short), None),
                Setting("nominal", env_id, dict(e0), drawn_e0),
                Setting(f"payload {payload} kg (unknown)", env_id, {"payload_kg": payload, **e0}, drawn_e0),
                Setting("plant ±20 %", env_id, {"plant_perturbation": 0.2, **e0},
                        f"link masses, inertias × U(0.8, 1.2); {drawn_e0}"),
                Setting("disturbance + noise", env_id, {"torque_disturbance": dist, "sensor_noise": 1e-3, **e0},
                        f"torque disturbance σ {dist} N·m and position noise σ 1e-3 rad per step; {drawn_e0}"),
                Setting("random references", env_id, {"trajectory": "random", **e0},
                        f"sum-of-sines reference; {drawn_e0}"),
            ]
            if env_id in RL_CONTROL_DT:  # the shipped RL models act every 10 ms: compare all at that rate
                out.append(Setting(f"payload {payload} kg (unknown), 10 ms control", env_id,
                                   {"payload_kg": payload, "control_dt": RL_CONTROL_DT[env_id], **e0}, drawn_e0))
        elif env_id in KINEMATIC_REACH:
            out += [Setting(PAPER_REFERENCE, env_id, {}, None),
                    Setting("random targets", env_id, {"target": "random"}, "target FK(q), q ~ U(0.9·joint range)")]
        elif env_id in KINEMATIC_PATH:
            out += [Setting(PAPER_REFERENCE, env_id, {}, None),
                    Setting("random lines", env_id, {"path": "random_line"},
                            "line from the path's start to FK(q), q ~ U(0.9·joint range)")]
        elif env_id == "WireDiggerTrack-v0":
            short = {"duration": 4.0} if quick else {}
            out += [Setting(PAPER_REFERENCE, env_id, dict(short), None),
                    Setting("random references", env_id, {"trajectory": "random", **short},
                            "random excitation reference")]
        elif env_id == "WireDiggerDig-v0":
            out += [Setting(PAPER_REFERENCE, env_id, {}, None),
                    Setting("soil ±20 %", env_id, {"soil_spread": 0.2}, "every soil parameter × U(0.8, 1.2)")]
        else:  # an env this module does not know yet: run it once rather than fake a spread
            out.append(Setting(PAPER_REFERENCE, env_id, {}, None))
    return out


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
    """Refuse (``SystemExit``) a table in which a multi-seed cell's episodes are all identical."""
    bad = identical_seed_groups(table)
    if bad:
        cells = "; ".join(f"{env} / {cond} / {pol} ({n} seeds)" for env, cond, pol, n in bad)
        raise SystemExit(
            f"{len(bad)} multi-seed cell(s) gave identical episodes for every seed, so a CI over them would be "
            f"fake: {cells}. Make the condition draw something per seed (e.g. random_initial_error) or run it "
            "as one episode (Setting.draws=None)."
        )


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
    # the long tasks first (the digger's 1 ms physics; many seeds), so no worker idles at the end
    # behind one long task; the results are returned in task order all the same
    def cost(i: int) -> tuple[bool, int]:
        return not tasks[i].env_id.startswith("WireDigger"), -len(tasks[i].seeds)

    order = sorted(range(len(tasks)), key=cost)
    with ProcessPoolExecutor(max_workers=workers) as pool:
        futures = {i: pool.submit(run_task, tasks[i]) for i in order}
        return [futures[i].result() for i in range(len(tasks))]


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


def report_rows(sub: pd.DataFrame, metrics: list[str], rl_policies: set[str]) -> list[dict[str, Any]]:
    """Markdown rows of one env: ``mean [95 % CI]`` per metric that this env reports (all-NaN
    columns dropped), with the IQM appended for RL agents; a one-episode row shows its value only."""
    shown = [m for m in metrics if m in sub and np.isfinite(sub[m].to_numpy(float)).any()]
    rows = []
    for _, r in sub.iterrows():
        row: dict[str, Any] = {"condition": r["condition"], "policy": r["policy"], "episodes": r["episodes"],
                               "failed": r["failed"]}
        for m in shown:
            ci = r.get(f"{m}_ci95", "")
            ci = ci if isinstance(ci, str) else ""  # NaN where the column was filled for other rows only
            cell = f"{r[m]:.3g} {ci}".rstrip()
            iqm_value = r.get(f"{m}_iqm", float("nan"))
            if ci and r["policy"] in rl_policies and np.isfinite(iqm_value):
                cell += f" (IQM {iqm_value:.3g})"
            row[m] = cell
        rows.append(row)
    return rows


def _ci_bounds(cell: Any) -> tuple[float, float]:
    """(lo, hi) of a ``"[lo, hi]"`` CI cell; NaNs for an empty or missing one."""
    if not isinstance(cell, str) or not cell.strip("[] "):
        return float("nan"), float("nan")
    lo, hi = (float(x) for x in cell.strip("[]").split(","))
    return lo, hi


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
        means = [sub[metric].get(c, np.nan) if metric in sub else np.nan for c in conds]
        ci = [sub[f"{metric}_ci95"].get(c, "") if f"{metric}_ci95" in sub else "" for c in conds]
        lohi = np.array([_ci_bounds(cell) for cell in ci]).reshape(-1, 2)
        err = np.abs(np.vstack([np.array(means) - lohi[:, 0], lohi[:, 1] - np.array(means)]))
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


def reproduction_sections(out: Path, quick: bool) -> list[str]:
    """Run every paper's reproduction (quick or full) and return its report for inclusion."""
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


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("results/benchmark"))
    ap.add_argument("--quick", action="store_true", help="shortened episodes and quick reproductions")
    ap.add_argument("--seeds", type=int, default=None,
                    help="seeds per multi-seed condition (default 5, quick as well); one-episode ones: seed 0")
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
    settings = conditions(env_ids, args.quick)
    tasks = [
        Task(name, s.name, s.env_id, s.env_kwargs, seeds if s.multi_seed else seeds[:1])
        for s in settings
        for name, (_, envs, need) in policies.items()
        if ((envs is None and s.env_id in TRACKING_ENVS) or (envs is not None and s.env_id in envs))
        and all(s.env_kwargs.get(k) == v for k, v in need.items())
    ]
    start = time.perf_counter()
    print(f"{len(tasks)} tasks ({sum(len(t.seeds) for t in tasks)} episodes; {len(seeds)} seeds per multi-seed "
          f"condition) on {args.executor} ({args.workers} workers)", flush=True)
    results = execute(tasks, args.executor, args.workers)
    table = pd.concat([df for df, _ in results], ignore_index=True)
    args.out.mkdir(parents=True, exist_ok=True)
    write_csv_atomic(table, args.out / "results.csv")
    check_seeds_differ(table)  # a deterministic multi-seed condition would show a fake CI: refuse
    rl = {name for name in policies if name in RL_MODELS}
    metrics = TRACKING_METRICS + [m for m in CARTESIAN_METRICS if m in table.columns and m not in TRACKING_METRICS]
    summary = summarize(table, metrics, rl)
    write_csv_atomic(summary, args.out / "summary.csv")

    from fuzzy_envs.plotting import plot_tracking

    lines = ["# fuzzy_envs benchmark", "",
             f"{len(tasks)} policy × setting cells, seeds {list(seeds)} per multi-seed condition (seed 0 for a "
             f"one-episode condition), quick={args.quick}, executor {args.executor}; sweep wall time "
             f"{time.perf_counter() - start:.0f} s.",
             "Joint errors in rad (rms and max after each setting's metric start time), `l2_deg` = seed 004's "
             "L2[q̃] in degrees, inputs in V (planar2) or N·m, `compute_mean_us` = mean predict() time measured "
             "in the evaluation loop. A multi-seed row is the mean over its episodes with `[95 % bootstrap CI of "
             "the mean]` (and `IQM`, the interquartile mean, for RL); each seed draws what the condition table of "
             "its env says, and the sweep checked that the seeds gave different episodes. A one-episode row "
             "(`episodes` = 1: a deterministic setting, run once) shows its value without a CI.", ""]
    for env_id in env_ids:
        sub = summary[summary["env_id"] == env_id]
        if sub.empty:
            continue
        legend = [{"condition": s.name, "episodes": len(seeds) if s.multi_seed else 1,
                   "each seed draws": s.draws or "nothing (deterministic: one episode)",
                   "env kwargs": ", ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v!r}"
                                           for k, v in s.env_kwargs.items()) or "(defaults)"}
                  for s in settings if s.env_id == env_id]
        lines += [f"## {env_id}", "", markdown_table(legend), "", markdown_table(report_rows(sub, metrics, rl)), ""]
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

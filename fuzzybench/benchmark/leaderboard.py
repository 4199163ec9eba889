"""The benchmark's leaderboard: a normalised score per episode, ranked per task, aggregated by IQM.

The aggregate and the profile follow Agarwal et al. 2021, "Deep reinforcement learning at the edge
of the statistical precipice" (NeurIPS; the ``rliable`` library): the interquartile mean over
(task, run) pairs with a stratified-bootstrap CI, and the performance profile. Pure functions on the
benchmark's per-episode table (``results.csv``); nothing here runs an env.

**Normalised score** (unit-free, lower is better), one per episode, relative to a reference policy in
the same *task* = env × condition:

* tracking envs (``rms_j<k>`` columns): for each joint j, the episode's RMS error over the mean RMS
  error of ``"PD"``'s episodes, then the mean over joints — so every joint counts equally whatever
  its unit (rad, or m for a prismatic joint) and its scale;
* kinematic envs (``e_avg`` [m] and no joint RMS): ``e_avg`` over the mean ``e_avg`` of
  ``"PseudoInverseIK"``.

The reference's mean score is therefore 1 (exactly, up to rounding, when none of its episodes
failed); the digger envs count as tracking envs (PD maps its joint torques onto the wires there). A
task without its reference policy, or whose reference failed every episode, is left out (:func:`left_out`
says which and why). A joint on which the reference's mean RMS is 0 (or missing) has nothing to normalise
against and is skipped.

**Failures.** A failed episode (``failed``: the env stopped it; its metrics are NaN) scores +inf.
In a task's leaderboard row the mean and CI are over the finished episodes, shown with the failure
count, and the rank puts fewer failures first (then the lower mean): a family that failed ranks
below every family that did not. In the IQM a failure is a +inf run — trimmed away when a family's
failures are rare (under a quarter of its runs), making the IQM +inf otherwise; in the profile it is
a run that is never ≤ τ.

**Families.** A model trained with several training seeds appears as policies ``"<family>@s<k>"``;
their episodes are pooled as the family's runs (training seeds × eval seeds). Families cover
different tasks (a fuzzy method is built for one env, the RL models for some conditions), so an
aggregate over a family's own tasks compares different task sets; :func:`aggregate` also gives the
IQM over the tasks every family of a scope ran, where there are any.
"""

from __future__ import annotations

import re
from collections.abc import Collection, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import scipy.stats

from fuzzybench.benchmark.report import format_ci
from fuzzybench.benchmark.stats import bootstrap_ci
from fuzzybench.policies import KINEMATIC, PAPER_CONTROLLERS
from fuzzybench.repro.common import markdown_table

__all__ = ["CHATTER", "PAPER_CONTROLLERS", "REFERENCES", "aggregate", "input_variation_summary", "leaderboard",
           "leaderboard_section", "left_out",
           "normalized_scores", "performance_profile", "plot_performance_profile", "policy_family", "rl_verdicts",
           "stratified_bootstrap_indices", "training_seed"]

#: task kind → the reference policy its scores are normalised to
REFERENCES = {"tracking": "PD", "kinematic": "PseudoInverseIK"}
#: the columns that name a task
TASK = ["env_id", "condition"]
#: stratified-bootstrap resamples of the aggregate's CI and the profile's band
N_AGGREGATE_RESAMPLES = 2000
#: the IQM's cut at each end (scipy.stats.trim_mean)
TRIM = 0.25

_SEED_TAG = re.compile(r"^(?P<family>.+)@s(?P<seed>\d+)$")
_RMS = re.compile(r"^rms_j(\d+)$")
_SCORE_COLUMNS = ["env_id", "condition", "policy", "family", "training_seed", "seed", "reference", "failed",
                  "score"]


def policy_family(name: str) -> str:
    """The family of a policy name: the part before ``@`` (``"PPO@s1"`` → ``"PPO"``), else the name."""
    return name.split("@", 1)[0] or name


def training_seed(name: str) -> int | None:
    """The training seed k of a ``"<family>@s<k>"`` name, ``None`` for an untagged name."""
    match = _SEED_TAG.match(name)
    return int(match["seed"]) if match else None


def _failed(rows: pd.DataFrame) -> np.ndarray:
    """The ``failed`` column as booleans (False where the table has none or it is NaN)."""
    if "failed" not in rows:
        return np.zeros(len(rows), bool)
    return np.nan_to_num(rows["failed"].to_numpy(dtype=float)) > 0


def _has_values(rows: pd.DataFrame, column: str) -> bool:
    return column in rows and bool(np.isfinite(rows[column].to_numpy(float)).any())


def _reference(cell: pd.DataFrame) -> tuple[str, dict[str, float]] | str:
    """(reference policy, metric column → the reference's mean of it) of one task, or why it has none."""
    rms = sorted((c for c in cell.columns if _RMS.match(c) and _has_values(cell, c)),
                 key=lambda c: int(_RMS.match(c)[1]))  # type: ignore[index]
    if rms:
        ref, columns = REFERENCES["tracking"], rms
    elif _has_values(cell, "e_avg"):
        ref, columns = REFERENCES["kinematic"], ["e_avg"]
    else:
        return "no rms_j* or e_avg metric"
    is_ref = (cell["policy"] == ref).to_numpy()
    if not is_ref.any():
        return f"no {ref} episode"
    rows = cell[is_ref & ~_failed(cell)]
    if rows.empty:
        return f"every {ref} episode failed"
    means = {}
    for c in columns:
        values = rows[c].to_numpy(float)
        mean = float(values[np.isfinite(values)].mean()) if np.isfinite(values).any() else float("nan")
        if np.isfinite(mean) and mean > 0:
            means[c] = mean
    return (ref, means) if means else f"{ref}'s error is 0 or missing on every joint"


def left_out(table: pd.DataFrame) -> list[tuple[str, str, str]]:
    """(env, condition, reason) of every task that gets no normalised score."""
    return [(str(env_id), str(cond), ref) for (env_id, cond), cell in table.groupby(TASK, sort=False)
            if isinstance(ref := _reference(cell), str)]


def normalized_scores(table: pd.DataFrame) -> pd.DataFrame:
    """One row per scored episode: ``env_id``, ``condition``, ``policy``, ``family``, ``training_seed``
    (NaN if untagged), ``seed``, ``reference``, ``failed`` and ``score`` (see the module docstring;
    +inf for a failure). Tasks of :func:`left_out` are dropped, and so is a finished episode that
    lacks one of its task's normalised metrics."""
    parts = []
    for (env_id, cond), cell in table.groupby(TASK, sort=False):
        ref = _reference(cell)
        if isinstance(ref, str):
            continue
        name, means = ref
        failed = _failed(cell)
        ratios = np.column_stack([cell[c].to_numpy(float) / m for c, m in means.items()])
        policies = cell["policy"].astype(str).tolist()
        parts.append(pd.DataFrame({
            "env_id": env_id, "condition": cond, "policy": policies,
            "family": [policy_family(p) for p in policies],
            "training_seed": [training_seed(p) for p in policies],
            "seed": cell["seed"].to_numpy() if "seed" in cell else np.arange(len(cell)),
            "reference": name, "failed": failed,
            "score": np.where(failed, np.inf, ratios.mean(axis=1)),
        }))
    if not parts:
        return pd.DataFrame(columns=_SCORE_COLUMNS)
    scores = pd.concat(parts, ignore_index=True)
    scores["training_seed"] = scores["training_seed"].astype("Int64")
    return scores[~scores["score"].isna()].reset_index(drop=True)


def _ranks(keys: Sequence[tuple[float, float]]) -> list[int]:
    """Competition ranks (1 = best; equal keys share the best of their ranks: 1, 2, 2, 4)."""
    return [1 + sum(other < key for other in keys) for key in keys]


def leaderboard(table: pd.DataFrame, rl_families: Collection[str] = ()) -> pd.DataFrame:
    """Per task × family, in order of appearance: ``reference``, ``runs`` (episodes over training and
    eval seeds), ``failed``, ``training_seeds`` (for RL families — tagged ``@s<k>`` or listed in
    ``rl_families`` —, else NA), ``score_mean`` with its 95 % bootstrap CI ``ci_low``/``ci_high`` over
    the finished runs (:func:`~fuzzybench.benchmark.stats.bootstrap_ci`, a plain bootstrap over the
    pooled runs — with few training seeds it understates the seed-to-seed spread; NaN bounds for fewer
    than 2 finished runs, e.g. the one-episode paper reference) and ``rank`` in the task (fewer
    failures first, then the lower mean)."""
    scores = normalized_scores(table)
    rows: list[dict[str, Any]] = []
    for (env_id, cond), task in scores.groupby(TASK, sort=False):
        start = len(rows)
        for family, grp in task.groupby("family", sort=False):
            finite = grp["score"].to_numpy(float)
            finite = finite[np.isfinite(finite)]
            tagged = grp["training_seed"].notna().any()
            lo, hi = bootstrap_ci(finite) if finite.size >= 2 else (float("nan"), float("nan"))
            rows.append({"env_id": env_id, "condition": cond, "family": family,
                         "reference": grp["reference"].iloc[0], "runs": len(grp), "failed": int(grp["failed"].sum()),
                         "training_seeds": (int(grp["training_seed"].nunique()) or 1)
                         if tagged or family in rl_families else pd.NA,
                         "score_mean": float(finite.mean()) if finite.size else float("nan"),
                         "ci_low": lo, "ci_high": hi})
        cell = rows[start:]
        keys = [(r["failed"] / r["runs"], r["score_mean"] if np.isfinite(r["score_mean"]) else np.inf) for r in cell]
        for r, rank in zip(cell, _ranks(keys)):
            r["rank"] = rank
    board = pd.DataFrame(rows, columns=["env_id", "condition", "family", "reference", "runs", "failed",
                                        "training_seeds", "score_mean", "ci_low", "ci_high", "rank"])
    board["training_seeds"] = board["training_seeds"].astype("Int64")
    return board




def rl_verdicts(board: pd.DataFrame, rl_families: Collection[str],
                residual_families: Collection[str] = ()) -> pd.DataFrame:
    """Per task where an RL family ran: the best RL family (lowest mean normalised score among those
    without failures, else the fewest failures), its score and CI, and its ratio to PD (= its score),
    to the env's paper controller and to CTC (score / theirs: > 1 means RL is worse by that factor),
    and whether its CI lies entirely below PD's 1 (``beats_pd``: the upper CI bound < 1; for a one-episode
    task the value < 1); the same for the best RL family not in ``residual_families`` (the residual RL over a
    controller: ``best_pure_rl``, ``pure_score``, ``pure_beats_pd``)."""
    rows: list[dict[str, Any]] = []
    for (env_id, cond), task in board.groupby(TASK, sort=False):
        rl = task[task["family"].isin(rl_families) | task["training_seeds"].notna()]
        if rl.empty:
            continue
        best = rl.sort_values(["rank", "score_mean"], kind="stable").iloc[0]
        pure = rl[~rl["family"].isin(list(residual_families))].sort_values(["rank", "score_mean"], kind="stable")
        by_family = task.set_index("family")["score_mean"]
        paper = PAPER_CONTROLLERS.get(str(env_id)) or ("FIKM" if "FIKM" in by_family else None)  # seed 000's
        upper = best["ci_high"] if np.isfinite(best["ci_high"]) else best["score_mean"]
        rows.append({"env_id": env_id, "condition": cond, "best_rl": best["family"],
                     "score": best["score_mean"], "ci_low": best["ci_low"], "ci_high": best["ci_high"],
                     "failed": best["failed"], "beats_pd": bool(best["failed"] == 0 and upper < 1.0),
                     "paper_controller": paper,
                     "vs_paper": best["score_mean"] / by_family[paper] if paper in by_family else float("nan"),
                     "vs_ctc": best["score_mean"] / by_family["CTC"] if "CTC" in by_family else float("nan"),
                     "best_pure_rl": pure["family"].iloc[0] if len(pure) else None,
                     "pure_score": pure["score_mean"].iloc[0] if len(pure) else float("nan"),
                     "pure_beats_pd": bool(len(pure) and pure["failed"].iloc[0] == 0 and (
                         pure["ci_high"].iloc[0] if np.isfinite(pure["ci_high"].iloc[0])
                         else pure["score_mean"].iloc[0]) < 1.0)})
    return pd.DataFrame(rows, columns=["env_id", "condition", "best_rl", "score", "ci_low", "ci_high", "failed",
                                       "beats_pd", "paper_controller", "vs_paper", "vs_ctc", "best_pure_rl",
                                       "pure_score", "pure_beats_pd"])


def _verdict_lines(verdicts: pd.DataFrame) -> list[str]:
    if verdicts.empty:
        return []
    def ratio(x: float) -> str:
        return "" if not np.isfinite(x) else (f"×{x:.2g} worse" if x > 1 else f"{(1 - x) * 100:.0f} % better")
    rows = [{"env": r.env_id, "condition": r.condition, "best RL": r.best_rl,
             "score (reference = 1)": f"{r.score:.3g} {format_ci(r.ci_low, r.ci_high) if np.isfinite(r.ci_low) else ''}"
             .rstrip() + (f", {r.failed} failed" if r.failed else ""),
             "beats the reference": "yes" if r.beats_pd else "no",
             "vs paper controller": f"{ratio(r.vs_paper)} ({r.paper_controller})"
             if isinstance(r.paper_controller, str) else "",
             "vs CTC": ratio(r.vs_ctc),
             "best pure RL (not residual)": "" if r.best_pure_rl is None else
             f"{r.best_pure_rl} {r.pure_score:.3g}" + (" (beats the reference)" if r.pure_beats_pd else "")}
            for r in verdicts.itertuples()]
    n_beat = int(verdicts["beats_pd"].sum())
    return ["### RL against the reference (PD; pinv IK on the kinematic envs), the paper's controller and CTC", "",
            f"The best RL family per task (lowest mean score; the tracking models act every 10 ms, so they appear in "
            f"the `@10 ms` conditions, where every other policy acts every 10 ms too). It beats the reference (CI "
            f"below 1) in "
            f"{n_beat} of {len(verdicts)} tasks; the best RL agent that is not a residual over a controller beats "
            f"it in {int(verdicts['pure_beats_pd'].sum())}. `×k worse` = its score over the other's."
            + (" On the kinematic envs the score is the seed's mean Cartesian error `e_avg`, which rewards getting "
               "close fast, not settling: the final error `e_ss` [m] is in each env's table below."
               if any(str(e) in KINEMATIC for e in verdicts["env_id"]) else ""), "",
            markdown_table(rows), ""]


def stratified_bootstrap_indices(sizes: Sequence[int], n_resamples: int,
                                 rng: np.random.Generator) -> np.ndarray:
    """``(n_resamples, sum(sizes))`` indices into the strata laid end to end: each resample draws,
    with replacement, ``sizes[t]`` runs from stratum t only (rliable's ``StratifiedBootstrap``), so
    every task keeps its run count in every resample."""
    offsets = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(int)
    return np.concatenate([off + rng.integers(0, n, size=(n_resamples, n)) for off, n in zip(offsets, sizes)],
                          axis=1)


def _iqm_ci(groups: list[np.ndarray], n_resamples: int, seed: int) -> tuple[float, float, float]:
    """IQM of the pooled runs and its 95 % stratified-bootstrap CI (strata = ``groups``); the bounds
    are the resampled IQMs' order statistics just outside 2.5 % and 97.5 % (no interpolation, which a
    +inf IQM would turn into NaN)."""
    values = np.concatenate(groups)
    idx = stratified_bootstrap_indices([len(g) for g in groups], n_resamples, np.random.default_rng(seed))
    stats = scipy.stats.trim_mean(values[idx], TRIM, axis=1)
    return (float(scipy.stats.trim_mean(values, TRIM)), float(np.quantile(stats, 0.025, method="lower")),
            float(np.quantile(stats, 0.975, method="higher")))


def aggregate(scores: pd.DataFrame, n_resamples: int = N_AGGREGATE_RESAMPLES, seed: int = 0) -> pd.DataFrame:
    """Per scope (``"all"`` tasks, then each env) and family: the IQM (``scipy.stats.trim_mean``, 25 %
    cut) of the normalised ``scores`` (from :func:`normalized_scores`) over all the family's (task,
    run) pairs — a task with more runs weighs more — with its 95 % stratified-bootstrap CI (runs
    resampled within each task, ``numpy.random.default_rng(seed)``), and ``tasks``, ``runs``,
    ``failed``. Families cover different task sets, so ``task_set="own"`` rows compare different
    tasks; ``task_set="common"`` rows restrict every family of the scope to the tasks all of them
    ran, where that set is non-empty and smaller than some family's own."""
    rows: list[dict[str, Any]] = []
    scopes = [("all", scores)] + [(str(env), sub) for env, sub in scores.groupby("env_id", sort=False)]
    for scope, sub in scopes:
        tasks_of = {fam: set(grp.groupby(TASK, sort=False).groups) for fam, grp in sub.groupby("family", sort=False)}
        common = set.intersection(*tasks_of.values()) if tasks_of else set()
        sets: list[tuple[str, set[Any] | None]] = [("own", None)]
        if common and len(tasks_of) >= 2 and any(t != common for t in tasks_of.values()):
            sets.append(("common", common))
        for task_set, keep in sets:
            for family, grp in sub.groupby("family", sort=False):
                groups = [g["score"].to_numpy(float) for key, g in grp.groupby(TASK, sort=False)
                          if keep is None or key in keep]
                value, lo, hi = _iqm_ci(groups, n_resamples, seed)
                rows.append({"scope": scope, "task_set": task_set, "family": family, "tasks": len(groups),
                             "runs": sum(map(len, groups)), "failed": int(sum((~np.isfinite(g)).sum() for g in groups)),
                             "iqm": value, "ci_low": lo, "ci_high": hi})
    return pd.DataFrame(rows, columns=["scope", "task_set", "family", "tasks", "runs", "failed", "iqm", "ci_low",
                                       "ci_high"])


def _task_groups(scores: pd.DataFrame) -> dict[str, list[np.ndarray]]:
    """family → its tasks' score arrays."""
    return {str(fam): [g["score"].to_numpy(float) for _, g in grp.groupby(TASK, sort=False)]
            for fam, grp in scores.groupby("family", sort=False)}


def performance_profile(scores: pd.DataFrame, taus: np.ndarray) -> pd.DataFrame:
    """The fraction of a family's runs with normalised score ≤ τ, each of its tasks weighted equally
    (the mean over its tasks of the task's fraction; a failure is never ≤ τ): index τ, a column per family."""
    taus = np.asarray(taus, float)
    return pd.DataFrame({fam: np.mean([(g[:, None] <= taus).mean(axis=0) for g in groups], axis=0)
                         for fam, groups in _task_groups(scores).items()}, index=pd.Index(taus, name="tau"))


def _profile_band(groups: list[np.ndarray], taus: np.ndarray, n_resamples: int,
                  seed: int) -> tuple[np.ndarray, np.ndarray]:
    """95 % stratified-bootstrap band of one family's profile (a resample's per-task run counts are
    multinomial, which gives the same fractions as resampling the runs, without the index matrix)."""
    rng = np.random.default_rng(seed)
    total = np.zeros((n_resamples, len(taus)))
    for g in groups:
        counts = rng.multinomial(len(g), np.full(len(g), 1.0 / len(g)), size=n_resamples)
        total += counts @ (g[:, None] <= taus).astype(float) / len(g)
    curves = total / len(groups)
    return np.quantile(curves, 0.025, axis=0), np.quantile(curves, 0.975, axis=0)


def _tau_grid(scores: pd.DataFrame, n: int = 200) -> np.ndarray:
    """A log grid of τ covering the finite positive scores and 1 (PD) with a margin."""
    values = scores["score"].to_numpy(float)
    values = values[np.isfinite(values) & (values > 0)]
    lo = min(0.5, 0.8 * values.min()) if values.size else 0.1
    hi = max(2.0, 1.25 * values.max()) if values.size else 10.0
    return np.geomspace(lo, hi, n)


def plot_performance_profile(scores: pd.DataFrame, path: Path, band: bool = True,
                             n_resamples: int = N_AGGREGATE_RESAMPLES) -> Path:
    """The rliable-style performance profile of :func:`performance_profile` on a log τ grid, a line
    per family (with its stratified-bootstrap 95 % band), τ = 1 (the reference) marked; saved at ``path``."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    from fuzzy_envs.plotting import plt, save_figure

    taus = _tau_grid(scores)
    profile = performance_profile(scores, taus)
    groups = _task_groups(scores)
    fig, ax = plt.subplots(figsize=(6.5, 4.0))
    for k, fam in enumerate(profile.columns):
        n = len(groups[fam])
        (line,) = ax.plot(taus, profile[fam].to_numpy(), label=f"{fam} ({n} task{'s' if n != 1 else ''})")
        if band:
            lo, hi = _profile_band(groups[fam], taus, n_resamples, seed=k)
            ax.fill_between(taus, lo, hi, color=line.get_color(), alpha=0.15, linewidth=0)
    ax.axvline(1.0, color="k", linestyle="--", linewidth=1, label="τ = 1 (reference: PD / PseudoInverseIK)")
    ax.set_xscale("log")
    ax.xaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
    ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("normalised score τ (episode error / reference's mean error)")
    ax.set_ylabel("fraction of runs with score ≤ τ")
    ax.set_ylim(0.0, 1.02)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3, which="both")
    return save_figure(fig, path)


_VARIATION = re.compile(r"^input_variation_j\d+$")
_PERIOD = re.compile(r"@(\S+ ms)$")
#: a family whose worst joint's mean input variation reaches this is marked as chattering in the leaderboard
CHATTER = 0.1


def input_variation_summary(table: pd.DataFrame) -> pd.DataFrame:
    """Per env, family and control period (``"@10 ms"`` for a condition named ``"… @10 ms"``, else
    ``"native"``: the env's own period): ``input_variation``, the mean over the family's finished episodes of
    the worst joint's ``input_variation_j<k>`` (:func:`fuzzy_envs.metrics.input_variation`: mean
    |u_k − u_(k−1)| over the actuator range; ≈ 1 = a full-range swing every control period), and ``episodes``.
    Empty where the table has no such column."""
    columns = [c for c in table.columns if _VARIATION.match(c)]
    out = ["env_id", "family", "period", "input_variation", "episodes"]
    if not columns:
        return pd.DataFrame(columns=out)
    values = table[columns].to_numpy(float)
    worst = np.where(np.isfinite(values), values, -np.inf).max(axis=1)  # -inf: no joint has a value
    finished = np.isfinite(worst) & ~_failed(table)
    frame = pd.DataFrame({
        "env_id": table["env_id"].to_numpy(), "family": [policy_family(str(p)) for p in table["policy"]],
        "period": [f"@{m[1]}" if (m := _PERIOD.search(str(c))) else "native" for c in table["condition"]],
        "input_variation": worst,
    })[finished]
    grouped = frame.groupby(["env_id", "family", "period"], sort=False)["input_variation"]
    return grouped.agg(input_variation="mean", episodes="size").reset_index()[out]


def _cell(r: pd.Series) -> str:
    """``mean [CI] (#rank)`` of a leaderboard row, failures noted, no CI for a one-episode cell."""
    note = f"#{r['rank']}" + (f", {r['failed']}/{r['runs']} failed" if r["failed"] else "")
    if not np.isfinite(r["score_mean"]):
        return f"failed ({note})"
    ci = format_ci(r["ci_low"], r["ci_high"]) if np.isfinite(r["ci_low"]) else ""
    return f"{r['score_mean']:.3g} {ci} ({note})".replace("  ", " ")


def _label(family: str, seeds: Any) -> str:
    return f"{family} ({seeds} training seeds)" if not pd.isna(seeds) and seeds > 1 else family


def leaderboard_section(table: pd.DataFrame, out: Path, rl_families: Collection[str] = (),
                        board: pd.DataFrame | None = None, residual_families: Collection[str] = ()) -> list[str]:
    """The report's leaderboard: what the score is, per env a ranked table (a row per family, a column
    per condition), the RL verdicts (:func:`rl_verdicts`; ``residual_families``: the RL families that are a
    correction over a controller), the aggregate IQM table and the performance profile (``out/plots``)."""
    board = leaderboard(table, rl_families) if board is None else board
    scores = normalized_scores(table)
    lines = ["## Leaderboard", "",
             "Normalised score per episode, lower is better: on tracking envs the mean over joints of the "
             "episode's RMS joint error over PD's mean RMS error on that joint in the same env × condition "
             "(unit-free; PD scores 1), on kinematic envs `e_avg` over PseudoInverseIK's mean `e_avg`. "
             "PD is `baselines.PD.from_env`: where a torque-driven arm's preset would be unstable in discrete "
             "time at the condition's control period (the SCARA's at 10 ms), its gains are lowered to that "
             "period (`baselines.joint_control.period_gain_scale`). "
             "A cell is `mean [95 % bootstrap CI] (#rank)` over the family's finished episodes (training seeds "
             "`@s<k>` pooled with the eval seeds; no CI for a one-episode condition). A failed episode counts "
             "as +inf: it is left out of the cell's mean and noted, ranks the family below every family without "
             "failures (ties share a rank), is never ≤ τ in the profile and enters the IQM as +inf (trimmed if "
             "rare). Families cover different tasks, so the aggregate gives each family's tasks and, where "
             "there are some, the IQM over the tasks every family of the scope ran.", ""]
    skipped = left_out(table)
    if skipped:
        lines += ["Left out (no reference to normalise to): "
                  + "; ".join(f"{env} / {cond} ({why})" for env, cond, why in skipped) + ".", ""]
    variation = input_variation_summary(table)
    if not variation.empty:
        lines += [f"`Δu <period>`: the family's input variation at that control period — the mean over its episodes "
                  "of the worst joint's mean |u_k − u_(k−1)| over the actuator range (0 = a constant input, 1 = a "
                  "full-range swing every control period); **bold** from "
                  f"{CHATTER:g} on: the input chatters, which the RMS error does not show (a controller unstable "
                  "in discrete time at that period can saturate back and forth around the reference).", ""]
    for env_id, sub in board.groupby("env_id", sort=False):
        conds = list(dict.fromkeys(sub["condition"]))
        order = sub.groupby("family", sort=False)["rank"].mean().sort_values(kind="stable").index
        env_var = variation[variation["env_id"] == env_id]
        periods = list(dict.fromkeys(env_var["period"]))
        rows = []
        for fam in order:
            fam_rows = sub[sub["family"] == fam].set_index("condition")
            row: dict[str, Any] = {"family": _label(fam, fam_rows["training_seeds"].iloc[0])}
            row.update({c: _cell(fam_rows.loc[c]) if c in fam_rows.index else "" for c in conds})
            fam_var = env_var[env_var["family"] == fam].set_index("period")["input_variation"]
            for period in periods:
                value = fam_var.get(period, np.nan)
                row[f"Δu {period}"] = "" if not np.isfinite(value) else (
                    f"**{value:.2g}**" if value >= CHATTER else f"{value:.2g}")
            rows.append(row)
        lines += [f"### {env_id} (normalised to {sub['reference'].iloc[0]})", "", markdown_table(rows), ""]
    rl_set = set(rl_families) | set(board.loc[board["training_seeds"].notna(), "family"])
    lines += _verdict_lines(rl_verdicts(board, rl_set, residual_families))
    if not scores.empty:
        agg = aggregate(scores)
        lines += ["### Aggregate: IQM of the normalised score over (task, run) pairs", "",
                  "95 % stratified-bootstrap CI (runs resampled within each task, 2000 resamples); `own` = the "
                  "family's own tasks, `common` = only the tasks every family of the scope ran.", "",
                  markdown_table([{"scope": r.scope, "tasks": r.task_set, "family": r.family, "n tasks": r.tasks,
                                   "runs": r.runs, "failed": r.failed,
                                   "IQM [95 % CI]": f"{r.iqm:.3g} {format_ci(r.ci_low, r.ci_high)}"}
                                  for r in agg.itertuples()]), ""]
        plot_performance_profile(scores, out / "plots" / "performance_profile.png")
        lines += ["![performance profile](plots/performance_profile.png)", ""]
    return lines

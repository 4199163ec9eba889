"""The RL suite's report: the installed models, their learning curves and the sim-to-sim gap.

* :func:`model_table` — one row per installed model (``models/<family folder>/<env id>/s<k>/``, the layout of
  :func:`fuzzybench.policies.discover_models`; or any list of such folders, e.g. the ``logs/suite/...``
  training folders): family, env, training seed, algorithm, residual base, steps, wall time [s], steps/s and
  the held-out curve's last and best values (``curve.csv``, :func:`baselines.rl.training.curve_score`: mean
  RMS tracking error [rad] of the deterministic policy).
* :func:`plot_learning_curves` — per env id a 2×2 figure: held-out and paper-reference RMS [rad] (rows)
  against env steps and training wall time [s] (columns), one line per (family, training seed), with the
  classical controllers of :func:`reference_scores` (PD, CTC, the env's paper controller) scored on the same
  settings and seeds as the curve as dashed lines.
* :func:`sim_gap` — every model on the PyBullet env (what the benchmark runs) and on the batched numpy env it
  trained on (:mod:`fuzzy_envs.vector`), in every ``@<control period>`` condition of its env
  (:func:`fuzzybench.benchmark.conditions.conditions`): mean RMS over joints and seeds on each backend and
  their relative difference.
* :func:`write_report` — the four files of ``models/evaluate.py`` (``models.csv``, ``curves_<env>.png``,
  ``sim_gap.csv``, ``results.md``), each written atomically.

The three legacy models (:data:`fuzzybench.policies.LEGACY_MODELS`: one reference, no curve) are not part of
the suite's tables; :func:`legacy_table` lists them from their metadata only.
"""

from __future__ import annotations

import json
import math
import warnings
from collections.abc import Callable, Collection, Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from fuzzybench.benchmark.conditions import KINEMATIC_PATH, Setting, at_control_period, conditions
from fuzzybench.policies import (
    LEGACY_MODELS,
    PAPER_CONTROLLERS,
    RL_FAMILIES,
    ROOT,
    discover_models,
    policy_factory,
)

__all__ = ["PAPER_CONTROLLER", "REFERENCE_POLICIES", "ModelRun", "curve_title", "discover", "legacy_table",
           "model_table", "plot_learning_curves", "reference_scores", "rl_conditions", "sim_gap", "write_report"]

#: env id → the paper's own controller (a policy name of :mod:`fuzzybench.policies`)
PAPER_CONTROLLER = PAPER_CONTROLLERS
#: the classical references drawn on every curve figure (plus the env's :data:`PAPER_CONTROLLER`)
REFERENCE_POLICIES = ("PD", "CTC")
#: the same for the seed-000 kinematic envs (their paper method is FIKM); their score is ``e_avg`` [m]
KINEMATIC_REFERENCE_POLICIES = ("PseudoInverseIK", "DampedLeastSquaresIK", "FIKM")
#: held-out seeds per randomised curve setting (the training default; ``baselines.rl.training.curve_seeds``)
CURVE_SEEDS = 16
#: the curve settings, in plotting order (row of the figure) with their axis labels
CURVE_ROWS = {"heldout": "held-out RMS [rad]", "paper": "paper-reference RMS [rad]"}
CURVE_COLUMNS = {"steps": "env steps", "wall_s": "training wall time [s]"}
_FAMILY_OF_FOLDER = {folder: family for family, (folder, _) in RL_FAMILIES.items()}


@dataclass(frozen=True)
class ModelRun:
    """One trained model folder of the suite: its family (a key of :data:`fuzzybench.policies.RL_FAMILIES`),
    env id, training seed, residual base policy name (or None), the folder, its metadata and its curve
    (``curve.csv`` as a DataFrame: ``steps, wall_s, heldout[, paper]``; None without one)."""

    family: str
    env_id: str
    seed: int
    base: str | None
    folder: Path
    meta: dict[str, Any]
    curve: pd.DataFrame | None

    @property
    def name(self) -> str:
        """The benchmark's policy name of the model: ``<family>@s<seed>``."""
        return f"{self.family}@s{self.seed}"

    @property
    def control_dt(self) -> float | None:
        """The control period the model acts at [s] (its metadata's ``control_dt``)."""
        dt = self.meta.get("control_dt")
        return None if dt is None else float(dt)

    @property
    def finished(self) -> bool:
        """Whether the training ran all its steps (not interrupted)."""
        return not self.meta.get("interrupted") and int(self.meta.get("steps_done", 0)) >= int(
            self.meta.get("n_timesteps", 0))

    def factory(self) -> Callable[[Any], Any]:
        """``env -> Policy``: the deterministic model (``SB3Policy``) or, for residual RL, base + correction
        (``ResidualPolicy`` over the family's base built with ``from_env``), as the benchmark loads it."""
        from baselines.rl import ResidualPolicy, SB3Policy

        folder = self.folder
        if self.base is None:
            return lambda env: SB3Policy.load(folder, env)
        base = policy_factory(self.base)
        return lambda env: ResidualPolicy.load(folder, env, base)


def _read_run(folder: Path, family: str) -> ModelRun | None:
    """The :class:`ModelRun` of ``<...>/<env id>/s<k>`` (None without ``metadata.json``: unfinished)."""
    meta_path = folder / "metadata.json"
    if not meta_path.is_file():
        return None
    if not folder.name.startswith("s") or not folder.name[1:].isdigit():
        raise ValueError(f"{folder}: a model folder is named s<training seed>")
    meta = json.loads(meta_path.read_text())
    env_id = folder.parent.name
    if meta.get("env_id") != env_id:
        raise ValueError(f"{folder}: metadata env_id {meta.get('env_id')!r} differs from the folder's {env_id!r}")
    curve = pd.read_csv(folder / "curve.csv") if (folder / "curve.csv").is_file() else None
    return ModelRun(family, env_id, int(folder.name[1:]), RL_FAMILIES[family][1], folder, meta, curve)


def discover(source: Path | str | Iterable[Path | str] | None = None) -> list[ModelRun]:
    """The suite's models: under ``source/models`` for a project folder (default :data:`ROOT`; the families of
    :data:`RL_FAMILIES`, as :func:`~fuzzybench.policies.discover_models` lists them, legacy models left out),
    or each folder of a list (``<family folder>/<env id>/s<k>``, e.g. ``logs/suite/ppo/Planar2Track-v0/s0``;
    one without ``metadata.json`` — a training still running — is skipped with a warning). Sorted by env id,
    family, seed."""
    runs: list[ModelRun] = []
    if source is None or isinstance(source, (str, Path)):
        root = ROOT if source is None else Path(source)
        for name, (folders, _, _, _) in discover_models(root).items():
            if name in LEGACY_MODELS:
                continue
            for folder in folders.values():
                run = _read_run(root / folder, name.rsplit("@", 1)[0])
                if run is not None:
                    runs.append(run)
    else:
        for item in source:
            folder = Path(item)
            family = _FAMILY_OF_FOLDER.get(folder.parent.parent.name)
            if family is None:
                raise ValueError(f"{folder}: not under a family folder of RL_FAMILIES "
                                 f"({sorted(_FAMILY_OF_FOLDER)}) / <env id> / s<k>")
            run = _read_run(folder, family)
            if run is None:
                warnings.warn(f"{folder}: no metadata.json (training not finished), skipped", stacklevel=2)
                continue
            runs.append(run)
    return sorted(runs, key=lambda r: (r.env_id, list(RL_FAMILIES).index(r.family), r.seed))


def _runs(models: Sequence[ModelRun] | Path | str | Iterable[Path | str] | None) -> list[ModelRun]:
    """``models`` as a list of :class:`ModelRun` (discovered with :func:`discover` unless it is one)."""
    if isinstance(models, Sequence) and not isinstance(models, str) and all(isinstance(m, ModelRun) for m in models):
        return list(models)  # type: ignore[arg-type]
    return discover(models)  # type: ignore[arg-type]


def model_table(root: Path | str | Iterable[Path | str] | Sequence[ModelRun] | None = None) -> pd.DataFrame:
    """One row per model (see :func:`discover` for ``root``): ``family, env_id, seed`` (training seed),
    ``algo``, ``residual_base``, ``steps`` (done) of ``n_timesteps``, ``wall_time_s`` [s], ``steps_per_s``,
    ``final_heldout_rms``/``final_paper_rms`` [rad] (the curve's last row), ``best_heldout_rms`` [rad] and the
    ``best_heldout_steps`` it was reached at, ``finished`` and ``folder``. NaN where the folder has no curve."""
    rows = []
    for run in _runs(root):
        meta, curve = run.meta, run.curve
        has = curve is not None and len(curve) > 0
        last = curve.iloc[-1] if has else None
        best = int(curve["heldout"].idxmin()) if has and curve["heldout"].notna().any() else None
        rows.append({
            "family": run.family, "env_id": run.env_id, "seed": run.seed, "algo": meta.get("algo"),
            "residual_base": run.base or "", "steps": int(meta.get("steps_done", 0)),
            "n_timesteps": int(meta.get("n_timesteps", 0)), "wall_time_s": float(meta.get("wall_time_s", math.nan)),
            "steps_per_s": float(meta.get("steps_per_s", math.nan)),
            "final_heldout_rms": float(last["heldout"]) if last is not None else math.nan,
            "final_paper_rms": float(last["paper"]) if last is not None and "paper" in last else math.nan,
            "best_heldout_rms": float(curve.loc[best, "heldout"]) if best is not None else math.nan,
            "best_heldout_steps": int(curve.loc[best, "steps"]) if best is not None else -1,
            "finished": run.finished, "folder": str(run.folder),
        })  # fmt: skip
    return pd.DataFrame(rows, columns=["family", "env_id", "seed", "algo", "residual_base", "steps", "n_timesteps",
                                       "wall_time_s", "steps_per_s", "final_heldout_rms", "final_paper_rms",
                                       "best_heldout_rms", "best_heldout_steps", "finished", "folder"])


def legacy_table(root: Path | str | None = None) -> pd.DataFrame:
    """The legacy models present under ``root`` (:data:`LEGACY_MODELS`, metadata only, not evaluated here):
    ``name, folder, algo, env_id, env_kwargs, steps, wall_time_s`` [s]."""
    root = ROOT if root is None else Path(root)
    rows = []
    for name, (rel, _, _, _) in LEGACY_MODELS.items():
        path = root / rel / "metadata.json"
        if path.is_file():
            meta = json.loads(path.read_text())
            rows.append({"name": name, "folder": rel, "algo": meta.get("algo"), "env_id": meta.get("env_id"),
                         "env_kwargs": json.dumps(meta.get("env_kwargs", {})),
                         "steps": int(meta.get("steps_done", meta.get("n_timesteps", 0))),
                         "wall_time_s": float(meta.get("wall_time_s", math.nan))})
    return pd.DataFrame(rows, columns=["name", "folder", "algo", "env_id", "env_kwargs", "steps", "wall_time_s"])


def _curve_kwargs(runs: Sequence[ModelRun], env_id: str) -> tuple[dict[str, Any], str]:
    """The training env kwargs whose curve settings an env's figure uses, and where they come from: the
    models' own (their metadata) when they all share them, else the suite's
    (:func:`fuzzybench.rl_suite.training_kwargs`)."""
    from fuzzybench.rl_suite import training_kwargs

    distinct = {json.dumps(r.meta.get("env_kwargs", {}), sort_keys=True) for r in runs if r.env_id == env_id}
    if len(distinct) == 1:
        return json.loads(distinct.pop()), "the models' training kwargs"
    return training_kwargs(env_id), "the suite's training kwargs (the models' differ)"


def reference_scores(env_id: str, env_kwargs: Mapping[str, Any] | None = None,
                     policies: Sequence[str] | None = None, curve_seeds: int = CURVE_SEEDS) -> pd.DataFrame:
    """The classical controllers on the curve settings of training kwargs ``env_kwargs`` (default the suite's,
    :func:`fuzzybench.rl_suite.training_kwargs`; :func:`baselines.rl.training.curve_settings`), scored as the
    curve scores a model (:func:`baselines.rl.training.curve_score`): ``evaluate(..., backend="batched")`` on
    the seeds of :func:`baselines.rl.training.curve_seeds`, the value of :func:`baselines.rl.training.curve_metric`
    (failed episodes excluded, counted in ``failed``). ``policies`` default: PD, CTC and the env's paper
    controller (the IK methods and FIKM on a kinematic env). Rows: ``policy, setting, rms, episodes, failed``."""
    from baselines.rl.training import curve_metric, curve_settings
    from baselines.rl.training import curve_seeds as curve_seeds_of
    from fuzzy_envs.evaluation import evaluate
    from fuzzybench.rl_suite import training_kwargs

    kwargs = training_kwargs(env_id) if env_kwargs is None else dict(env_kwargs)
    if policies is None:
        policies = ([*REFERENCE_POLICIES, *([PAPER_CONTROLLER[env_id]] if env_id in PAPER_CONTROLLER else [])]
                    if env_id in PAPER_CONTROLLER else list(KINEMATIC_REFERENCE_POLICIES))
    rows = []
    for setting, kw in curve_settings(kwargs).items():
        seeds = curve_seeds_of(kw, curve_seeds)
        # a goal-conditioned curve (SAC-HER on reach) is scored on the plain reach env: the same seeds draw the
        # same targets and episodes there, and the IK methods read its flat observation (ee_ref = the target)
        kw = {k: v for k, v in kw.items() if k != "goal_conditioned"}
        for name in policies:
            df = evaluate(policy_factory(name), env_id, seeds, backend="batched", policy_name=name, **kw)
            rows.append({"policy": name, "setting": setting, "rms": curve_metric(df), "episodes": len(df),
                         "failed": int(df["failed"].sum())})
    return pd.DataFrame(rows, columns=["policy", "setting", "rms", "episodes", "failed"])


def curve_title(env_id: str) -> str:
    """What the learning curves of ``env_id`` plot: the mean RMS tracking error over joints and seeds [rad] on a
    tracking env (held out at the payload's upper end), the mean Cartesian error ``e_avg`` over seeds [m] on a
    seed-000 kinematic arm (held out on its random lines or random targets)."""
    if env_id in PAPER_CONTROLLER:
        return (f"deterministic policy, mean RMS over joints and seeds ({CURVE_SEEDS} held-out seeds at the payload's "
                "upper end; paper reference: one episode)")
    draw = "random lines" if env_id in KINEMATIC_PATH else "random targets"
    return (f"deterministic policy, mean Cartesian error e_avg over seeds\n({CURVE_SEEDS} held-out seeds of the "
            f"training distribution, {draw}; paper reference: one episode)")


def plot_learning_curves(models: Sequence[ModelRun] | Path | str | Iterable[Path | str] | None, out: Path | str,
                         references: Mapping[str, pd.DataFrame] | None = None) -> list[Path]:
    """Write ``out/curves_<env id>.png`` per env id of ``models`` (see :func:`discover`); returns the paths.

    A 2×2 grid: rows held-out and paper-reference RMS [rad] (log y), columns against env steps and training
    wall time [s]; one line per (family, training seed), a colour per family. ``references``: env id →
    :func:`reference_scores` table drawn as dashed horizontal lines (default: computed here, on the curve
    settings of the env's models' training kwargs — :func:`_curve_kwargs`)."""
    from fuzzy_envs.plotting import plt, save_figure

    runs = [r for r in _runs(models) if r.curve is not None and len(r.curve)]
    out = Path(out)
    colours = {f: plt.get_cmap("tab10")(k % 10) for k, f in enumerate(RL_FAMILIES)}
    ref_styles = [("black", (0, (5, 3))), ("tab:gray", (0, (2, 2))), ("tab:brown", (0, (8, 2, 2, 2)))]
    paths = []
    for env_id in sorted({r.env_id for r in runs}):
        env_runs = [r for r in runs if r.env_id == env_id]
        kwargs, source = _curve_kwargs(env_runs, env_id)
        refs = references.get(env_id) if references is not None else reference_scores(env_id, kwargs)
        fig, axes = plt.subplots(2, 2, figsize=(11.0, 7.5), sharey="row", squeeze=False)
        for i, (setting, ylabel) in enumerate(CURVE_ROWS.items()):
            if env_id not in PAPER_CONTROLLER:  # a kinematic env: the curve is the mean Cartesian error e_avg
                ylabel = ylabel.replace("RMS [rad]", "e_avg [m]")
            for j, (xcol, xlabel) in enumerate(CURVE_COLUMNS.items()):
                ax = axes[i][j]
                labelled: set[str] = set()
                for run in env_runs:
                    assert run.curve is not None
                    if setting not in run.curve:
                        continue
                    ax.plot(run.curve[xcol], run.curve[setting], marker=".", ms=3, lw=1.2,
                            color=colours[run.family], label=run.family if run.family not in labelled else None)
                    labelled.add(run.family)
                if refs is not None:
                    for (name, sub), (colour, dash) in zip(refs[refs["setting"] == setting].groupby(
                            "policy", sort=False), ref_styles * 4, strict=False):
                        value = float(sub["rms"].iloc[0])
                        if np.isfinite(value) and value > 0:
                            ax.axhline(value, color=colour, ls=dash, lw=1.0, label=f"{name} ({value:.3g})")
                ax.set_yscale("log")
                ax.set_xlabel(xlabel)
                if j == 0:
                    ax.set_ylabel(ylabel)
                ax.grid(alpha=0.3, which="both")
                ax.legend(fontsize=7)
        fig.suptitle(f"{env_id}: {curve_title(env_id)}; references on {source}", fontsize=9)
        fig.tight_layout()
        paths.append(save_figure(fig, out / f"curves_{env_id}.png"))
    return paths


def rl_conditions(env_id: str, control_dt: float, quick: bool) -> list[Setting]:
    """The benchmark's conditions of ``env_id`` at an RL control period ``control_dt`` [s]: each condition of
    :func:`~fuzzybench.benchmark.conditions.conditions` without a control period, named ``"<name> @10 ms"``
    with ``control_dt`` added — what ``conditions`` lists for an env with shipped models at that period (built
    here so a model not yet installed in ``models/`` gets them too)."""
    return at_control_period([s for s in conditions([env_id], quick) if "control_dt" not in s.env_kwargs],
                             control_dt)


def sim_gap(models: Sequence[ModelRun] | Path | str | Iterable[Path | str] | None, quick: bool = True,
            seeds: int = 3) -> pd.DataFrame:
    """The sim-to-sim gap of every model (see :func:`discover`): in each condition of :func:`rl_conditions`
    (its env at its control period; ``quick``: the benchmark's short episodes), ``evaluate`` on the PyBullet env
    and on the batched env with seeds ``0..seeds-1`` (seed 0 for a one-episode condition), the batched env
    twice: all seeds in one rollout (``backend="batched"``, as the training curve evaluates) and one seed per
    rollout (``batch_size=1``: the policy then sees the same ``(obs_dim,)`` inputs as on PyBullet, so any
    difference is the physics'). A stateless SB3 policy predicts the whole ``(N, obs_dim)`` batch at once, and
    torch's float32 results depend on the batch size at round-off (~1e-7 relative), which a closed loop can
    amplify — the difference of the two batched columns measures that.

    Rows: ``model, family, env_id, train_seed, condition, episodes``; ``rms_pybullet``, ``rms_batched``,
    ``rms_batched_1`` (mean over joints and seeds of ``rms_j*`` [rad], failed episodes excluded);
    ``rel_gap`` = (rms_batched − rms_pybullet) / rms_pybullet and ``rel_gap_1`` the same of ``rms_batched_1``;
    ``max_abs_diff``/``max_abs_diff_1``: the largest |Δ rms_j| of one episode and joint against PyBullet
    [rad]; ``failed_pybullet``/``failed_batched`` (episodes, the latter of the one-rollout evaluation)."""
    from baselines.rl.training import curve_metric
    from fuzzy_envs.evaluation import evaluate

    if isinstance(seeds, bool) or not isinstance(seeds, int) or seeds < 1:
        raise ValueError(f"seeds must be an integer >= 1, got {seeds!r}")
    rows = []
    for run in _runs(models):
        if run.control_dt is None:
            raise ValueError(f"{run.folder}: metadata has no control_dt")
        factory = run.factory()
        for cond in rl_conditions(run.env_id, run.control_dt, quick):
            ep_seeds = list(range(seeds)) if cond.multi_seed else [0]
            kw = dict(cond.env_kwargs)
            pyb = evaluate(factory, run.env_id, ep_seeds, policy_name=run.name, **kw)
            bat = evaluate(factory, run.env_id, ep_seeds, backend="batched", policy_name=run.name, **kw)
            one = evaluate(factory, run.env_id, ep_seeds, backend="batched", batch_size=1, policy_name=run.name,
                           **kw)
            p, b, b1 = curve_metric(pyb), curve_metric(bat), curve_metric(one)
            rows.append({
                "model": run.name, "family": run.family, "env_id": run.env_id, "train_seed": run.seed,
                "condition": cond.name, "episodes": len(ep_seeds), "rms_pybullet": p, "rms_batched": b,
                "rms_batched_1": b1, "rel_gap": _rel(b, p), "rel_gap_1": _rel(b1, p),
                "max_abs_diff": _max_abs_diff(bat, pyb), "max_abs_diff_1": _max_abs_diff(one, pyb),
                "failed_pybullet": int(pyb["failed"].sum()), "failed_batched": int(bat["failed"].sum()),
            })  # fmt: skip
    return pd.DataFrame(rows, columns=["model", "family", "env_id", "train_seed", "condition", "episodes",
                                       "rms_pybullet", "rms_batched", "rms_batched_1", "rel_gap", "rel_gap_1",
                                       "max_abs_diff", "max_abs_diff_1", "failed_pybullet", "failed_batched"])


def _rel(value: float, ref: float) -> float:
    """(value − ref) / ref; NaN if either is not finite or ref is 0."""
    return (value - ref) / ref if np.isfinite(value) and np.isfinite(ref) and ref != 0 else math.nan


def _max_abs_diff(a: pd.DataFrame, b: pd.DataFrame) -> float:
    """The largest |Δ rms_j*| [rad] of one episode and joint between two evaluations of the same seeds."""
    cols = [c for c in b.columns if c.startswith("rms_j")]
    diff = np.abs(a[cols].to_numpy(float) - b[cols].to_numpy(float))
    return float(np.nanmax(diff)) if np.isfinite(diff).any() else math.nan


def _md(df: pd.DataFrame, floatfmt: str = ".4g") -> str:
    from fuzzybench.repro.common import markdown_table

    return markdown_table(df.to_dict("records"), floatfmt)


def write_report(source: Path | str | Iterable[Path | str] | None, out: Path | str, quick: bool = True,
                 seeds: int = 3, command: str = "", gap_training_seeds: Collection[int] | None = None
                 ) -> dict[str, Path]:
    """Evaluate the models of ``source`` (:func:`discover`) and write, each file atomically, into ``out``:
    ``models.csv`` (:func:`model_table`), ``curves_<env id>.png`` (:func:`plot_learning_curves`, with the
    references of :func:`reference_scores`), ``sim_gap.csv`` (:func:`sim_gap`) and, last, ``results.md`` (the
    tables, the references, the figure links and the legacy models of :func:`legacy_table`). Returns name →
    path. ``gap_training_seeds``: measure the sim gap only on the models of these training seeds (None: all)."""
    from fuzzy_envs.evaluation import write_csv_atomic
    from fuzzy_envs.io import write_text_atomic

    out = Path(out)
    runs = discover(source)
    table = model_table(runs)
    write_csv_atomic(table, out / "models.csv")
    envs = sorted({r.env_id for r in runs if r.curve is not None and len(r.curve)})
    refs = {env: reference_scores(env, _curve_kwargs(runs, env)[0]) for env in envs}
    figures = plot_learning_curves(runs, out, refs)
    gap_runs = runs if gap_training_seeds is None else [r for r in runs if r.seed in set(gap_training_seeds)]
    gap = sim_gap(gap_runs, quick=quick, seeds=seeds)
    write_csv_atomic(gap, out / "sim_gap.csv")
    root = ROOT if source is None else Path(source) if isinstance(source, (str, Path)) else None
    legacy = legacy_table(root) if root is not None else legacy_table().iloc[0:0]
    shown = table.drop(columns=["folder"])
    lines = ["# The RL suite's models", "",
             f"Command: `{command or 'models/evaluate.py'}`. {len(runs)} model(s). RMS tracking errors in rad "
             "(mean over joints and seeds, after the env's metric start); on the seed-000 reach and path arms "
             "(`*Reach-v0`, `*PathTrack-v0`) the columns named `rms` hold the mean Cartesian error `e_avg` [m] "
             "over seeds, the seed's metric.", "",
             "## Models", "",
             "The curve columns are `curve.csv`'s (the deterministic policy on the batched env during training): "
             "`final_*` its last row, `best_heldout_*` its smallest held-out RMS and the step it was reached at. "
             f"Held-out: the training distribution on {CURVE_SEEDS} seeds never trained on (on the tracking envs at "
             "the payload's upper end; on the arms their random lines or random targets); "
             "paper: the paper reference with nothing randomised (one episode). `wall_time_s` is the metadata's "
             "(curve evaluations included; the curve's `wall_s` excludes them).", "",
             _md(shown), ""]
    if refs:
        lines += ["## Learning curves", "",
                  "Dashed lines: the classical controllers on the same settings and seeds as the curve, at the "
                  "models' control period (the papers' controllers were designed for 1–2.5 ms).", ""]
        for env, fig in zip(envs, figures, strict=True):
            lines += [f"### {env}", "", f"![{env}]({fig.name})", "", _md(refs[env]), ""]
    lines += ["## Sim-to-sim gap", "",
              f"Each model on the PyBullet env (the benchmark) and on the batched env it trained on, in every "
              f"condition of its env at its control period; quick={quick}, seeds 0..{seeds - 1} per multi-seed "
              "condition (seed 0 otherwise). `rel_gap` = (batched − pybullet) / pybullet of the mean RMS with "
              "all seeds in one batched rollout (as the training curve evaluates), `rel_gap_1` with one seed per "
              "rollout (the policy sees the same single observations as on PyBullet: the physics' gap alone); "
              "`max_abs_diff[_1]` the largest per-episode, per-joint |Δ RMS| [rad]. A stateless SB3 policy "
              "predicts a batch at once, and torch's float32 round-off depends on the batch size (~1e-7 "
              "relative), which the closed loop can amplify: the difference of the two gaps measures that.", "",
              _md(gap, ".6g"), ""]
    if len(gap):
        worst = gap.groupby("model", sort=False)[["rel_gap", "rel_gap_1"]].agg(lambda x: float(np.nanmax(np.abs(x))))
        lines += ["Largest |relative gap| per model (all seeds in one rollout / one seed per rollout): "
                  + "; ".join(f"{m} {r.rel_gap:.2g} / {r.rel_gap_1:.2g}" for m, r in worst.iterrows()) + ".", ""]
    if len(legacy):
        lines += ["## Legacy models (not in the suite)", "",
                  "The first shipped models (one training seed, one reference, no learning curve); not evaluated "
                  "here.", "", _md(legacy), ""]
    write_text_atomic(out / "results.md", "\n".join(lines))
    files = {"models.csv": out / "models.csv", "sim_gap.csv": out / "sim_gap.csv", "results.md": out / "results.md"}
    files.update({p.name: p for p in figures})
    return files

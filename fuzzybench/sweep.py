"""A small hyperparameter sweep of one RL suite family on one env, scored on the PyBullet plant.

    python scripts/sweep.py SAC-HER Planar2Reach-v0 --steps 150000 \\
        --trial base --trial obsnorm 'normalize:dict(norm_obs=True,norm_reward=False)' --trial gamma98 gamma:0.98

Every trial is the suite's training run of the family (:func:`fuzzybench.rl_suite.train_argv`: the same
hyperparameter file, batched backend, domain randomisation and training seed) with ``--n-timesteps`` set to the
sweep's budget and the trial's ``key:value`` overrides of the YAML entry (``--hyperparams``). It trains into
``logs/sweep/<family folder>/<env id>/<trial>/`` and is then scored by :func:`fuzzy_envs.evaluation.evaluate`
on the **PyBullet** env — the reference plant the benchmark uses, not the batched env it trained on — in the
run's two held-out curve settings (:func:`baselines.rl.training.curve_settings`): ``heldout`` (the training
distribution at its hardest payload, on seeds the training never starts from) and ``paper`` (the env's paper
reference or targets, never trained on), and, where ``paper`` carries a payload, ``paper_unloaded`` (the same
reference without it: a residual can be worse than its base there and better at the payload). Columns per
setting: the curve metric (RMS error [rad] averaged over joints, or ``e_avg`` [m] on the kinematic envs), the final
error ``e_ss`` [m] where the env reports one, and the number of failed episodes. For a residual family the table
also has the row ``base:<policy>``: the residual's base controller alone, scored the same way (steps 0), so every
trial reads against what it corrects.

The table ``sweep.csv`` beside the trials (``sweep_<key>-<value>.csv`` for a sweep with ``env_kwargs``:
:func:`table_file`) is rewritten (atomically) after every trial, one row per trial name, so
an interrupted sweep keeps what it measured; running the same command again scores finished trials without
retraining them and resumes an unfinished one from its last checkpoint (training always passes ``--resume``; a
trial checkpoints every quarter of its budget). A finished trial is only rescored with the settings it was
trained with: another budget, seed, env kwargs or overrides under the same name is refused.

The library does not run the command line: :func:`run` takes the training as a callable ``train(argv) -> exit
code`` (the ``sweep`` command passes ``scripts/train.py``'s, :func:`fuzzybench.cli.run_command`).
"""

from __future__ import annotations

import json
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from fuzzybench import rl_suite
from fuzzybench.policies import ROOT

#: where the sweeps train and write their tables
SWEEPS = ROOT / "logs" / "sweep"
#: trial overrides that are ``scripts/train.py`` flags rather than YAML entries: name → (flag, where the metadata
#: records it)
TRAIN_FLAGS = {"residual_fraction": ("--residual-fraction", ("residual", "fraction")),
               "residual_cost": ("--residual-cost", ("residual", "cost")),
               "residual_deadzone": ("--residual-deadzone", ("residual", "deadzone"))}
#: a flag's value when the metadata's section does not record it (a run trained without a cost or dead zone)
TRAIN_FLAG_DEFAULTS = {"residual_cost": 0.0, "residual_deadzone": 0.0}


@dataclass(frozen=True)
class Trial:
    """One sweep trial: a name (its folder: a letter, then letters, digits, ``-`` or ``_``) and the overrides of
    the family's YAML entry (hyperparameter name → value, as ``scripts/train.py --hyperparams`` takes them;
    not ``n_timesteps``, which is the sweep's budget) or a :data:`TRAIN_FLAGS` name (``residual_fraction``: the
    residual correction's bound; ``residual_cost``: its cost per step at the full bound; ``residual_deadzone``:
    its dead zone; a residual family only)."""

    name: str
    overrides: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not (self.name[:1].isalpha() and all(c.isalnum() or c in "-_" for c in self.name)):
            raise ValueError(f"trial name must be a letter, then letters, digits, '-' or '_', got {self.name!r}")
        if "n_timesteps" in self.overrides:
            raise ValueError(f"trial {self.name!r}: n_timesteps is the sweep's budget (--steps), not an override")


def parse_trial(items: Sequence[str]) -> Trial:
    """``["name", "key:value", ...]`` → :class:`Trial`; values are Python literals where they parse as one
    (``gamma:0.98`` → 0.98), else strings (``normalize:dict(norm_obs=True)``, evaluated by the config reader)."""
    if not items:
        raise ValueError("a trial needs a name, then optional key:value overrides")
    name, *rest = items
    return Trial(name, rl_suite.literal_items(rest, ":", f"trial {name!r}: overrides"))


def trial_folder(family: str, env_id: str, trial: Trial, root: Path | None = None) -> Path:
    """``root/<family folder>/<env id>/<trial name>`` (default root :data:`SWEEPS`)."""
    return rl_suite.folder(family, env_id, 0, SWEEPS if root is None else Path(root)).parent / trial.name


def trial_argv(family: str, env_id: str, trial: Trial, steps: int, seed: int = 0, root: Path | None = None,
               env_kwargs: Mapping[str, Any] | None = None) -> list[str]:
    """The ``scripts/train.py`` flags of one trial: the suite run's, into :func:`trial_folder`, with ``steps``
    env steps, a checkpoint every quarter of them, the trial's overrides and ``env_kwargs`` added to the suite's
    training kwargs (later items win)."""
    if isinstance(steps, bool) or not isinstance(steps, int) or steps <= 0:
        raise ValueError(f"steps must be a positive integer, got {steps!r}")
    rl_suite.folder(family, env_id, seed)  # checks the family and the seed
    argv = rl_suite.train_argv(family, env_id, seed, out=trial_folder(family, env_id, trial, root))
    argv += ["--n-timesteps", str(steps), "--save-freq", str(max(1, steps // 4))]
    if env_kwargs:
        argv += ["--env-kwargs", *(f"{k}:{rl_suite.literal(v)}" for k, v in env_kwargs.items())]
    flags = {k: v for k, v in trial.overrides.items() if k in TRAIN_FLAGS}
    yaml = {k: v for k, v in trial.overrides.items() if k not in TRAIN_FLAGS}
    if flags and rl_suite.entry(family, env_id).residual_base is None:
        raise ValueError(f"trial {trial.name!r}: {sorted(flags)} applies to a residual family, not {family!r}")
    for key, value in flags.items():  # a per-joint residual_fraction is a list: one value per joint
        argv += [TRAIN_FLAGS[key][0], *(map(str, value) if isinstance(value, (list, tuple)) else [str(value)])]
    if yaml:
        argv += ["--hyperparams", *(f"{k}:{rl_suite.literal(v)}" for k, v in yaml.items())]
    return argv


def table_file(family: str, env_id: str, root: Path | None = None,
               env_kwargs: Mapping[str, Any] | None = None) -> Path:
    """The sweep table of ``family`` on ``env_id``: ``<env folder>/sweep.csv``, or for a sweep with extra training
    kwargs ``sweep_<key>-<value>....csv`` (another training distribution: its heldout setting and its base row
    differ, so its rows are not written beside the suite distribution's)."""
    folder = rl_suite.folder(family, env_id, 0, SWEEPS if root is None else Path(root)).parent
    if not env_kwargs:
        return folder / "sweep.csv"
    slug = "_".join(f"{k}-{rl_suite.literal(v)}" for k, v in sorted(env_kwargs.items()))
    return folder / ("sweep_" + "".join(c if c.isalnum() or c in "-._" else "-" for c in slug) + ".csv")


def _as_json(value: Any) -> Any:
    return json.loads(json.dumps(value, sort_keys=True, default=str))


def _trained_as(meta: Mapping[str, Any], trial: Trial, steps: int, seed: int,
                env_kwargs: Mapping[str, Any]) -> list[str]:
    """What differs between a finished trial's metadata and what the sweep asks of it."""
    out = []
    if int(meta["n_timesteps"]) != steps:
        out.append(f"trained for {meta['n_timesteps']} steps, the sweep asks {steps}")
    if int(meta.get("seed", -1)) != seed:
        out.append(f"training seed {meta.get('seed')}, the sweep asks {seed}")
    if _as_json(meta.get("env_kwargs") or {}) != _as_json(dict(env_kwargs)):
        out.append(f"env kwargs {meta.get('env_kwargs')}, the sweep asks {dict(env_kwargs)}")
    saved = dict(meta.get("hyperparams") or {})
    for key, (_, (section, field_name)) in TRAIN_FLAGS.items():
        if isinstance(meta.get(section), Mapping):
            if field_name in meta[section]:
                saved[key] = meta[section][field_name]
            elif key in TRAIN_FLAG_DEFAULTS:
                saved[key] = TRAIN_FLAG_DEFAULTS[key]
    for key, value in trial.overrides.items():
        if key not in saved or _as_json(saved[key]) != _as_json(value):
            out.append(f"{key}={saved.get(key)!r}, the trial asks {value!r}")
    return out


def sweep_settings(env_kwargs: Mapping[str, Any]) -> dict[str, dict[str, Any]]:
    """The settings a trial is scored in (module docstring): the run's curve settings
    (:func:`baselines.rl.training.curve_settings`) and, where ``paper`` has a nonzero ``payload_kg``,
    ``paper_unloaded`` (the same, ``payload_kg=0``)."""
    from baselines.rl.training import curve_settings

    out = curve_settings(env_kwargs)
    paper = out.get("paper")
    if paper is not None and float(paper.get("payload_kg", 0.0) or 0.0) != 0.0:
        out["paper_unloaded"] = {**paper, "payload_kg": 0.0}
    return out


def score(policy: Path | str, env_id: str, env_kwargs: Mapping[str, Any], n_seeds: int) -> dict[str, float | int]:
    """The scores on the PyBullet env in :func:`sweep_settings` of a trial's folder or a policy name of
    :mod:`fuzzybench.policies`: ``<setting>`` (curve metric), ``<setting>_e_ss`` [m] (kinematic envs) and
    ``<setting>_failed``."""
    from baselines.rl.training import curve_metric, curve_seeds
    from fuzzy_envs.evaluation import evaluate
    from fuzzybench.policies import policy_factory

    factory = policy_factory(str(policy))
    out: dict[str, float | int] = {}
    for setting, kwargs in sweep_settings(env_kwargs).items():
        table = evaluate(factory, env_id, curve_seeds(kwargs, n_seeds), **kwargs)
        out[setting] = curve_metric(table)
        if "e_ss" in table.columns:
            ess = table["e_ss"].to_numpy(float)
            out[f"{setting}_e_ss"] = float(np.nanmean(ess)) if np.isfinite(ess).any() else float("nan")
        out[f"{setting}_failed"] = int(table["failed"].sum()) if "failed" in table.columns else 0
    return out


def _read_table(path: Path) -> pd.DataFrame:
    """The sweep table at ``path`` (empty if none); trial names stay strings (``"001"``, ``"NA"``)."""
    if not path.is_file():
        return pd.DataFrame()
    return pd.read_csv(path, dtype={"trial": str, "overrides": str}, keep_default_na=False, na_values=[""])


def run(family: str, env_id: str, trials: Sequence[Trial], steps: int, train: Callable[[list[str]], int],
        seed: int = 0, n_seeds: int = 16, root: Path | None = None,
        env_kwargs: Mapping[str, Any] | None = None) -> pd.DataFrame:
    """Train (``train(argv)``: ``scripts/train.py``'s flags → exit code) or resume, then score, every trial in
    order; returns the sweep table, also written to ``<env folder>/sweep.csv`` after each trial. Rows of other
    trial names already in the file are kept; the file is re-read before each write, which narrows (does not
    close) the race with another sweep of the same env writing at the same time."""
    from baselines.rl import read_metadata
    from baselines.rl.folder import is_finished

    if not trials:
        raise ValueError("a sweep needs at least one trial")
    names = [t.name for t in trials]
    if len(set(names)) != len(names):
        raise ValueError(f"trial names must differ, got {names}")
    if isinstance(n_seeds, bool) or not isinstance(n_seeds, int) or n_seeds <= 0:
        raise ValueError(f"n_seeds must be a positive integer, got {n_seeds!r}")
    argvs = [trial_argv(family, env_id, t, steps, seed, root, env_kwargs) for t in trials]  # checks all first
    kwargs = {**rl_suite.entry_env_kwargs(family, env_id), **(env_kwargs or {})}
    table_path = table_file(family, env_id, root, env_kwargs)
    base = rl_suite.entry(family, env_id).residual_base
    if base is not None:  # the base alone, in the trials' settings (scored again each run: it is cheap)
        _write_row(table_path, {"family": family, "env_id": env_id, "trial": f"base:{base}", "overrides": "{}",
                                "seed": seed, "steps": 0, "wall_time_s": 0.0,
                                **score(base, env_id, kwargs, n_seeds)})
    for trial, argv in zip(trials, argvs):
        folder = trial_folder(family, env_id, trial, root)
        meta = read_metadata(folder)[1] if (folder / "metadata.json").is_file() else None
        if meta is not None and is_finished(meta):
            if differ := _trained_as(meta, trial, steps, seed, kwargs):
                raise ValueError(f"{folder}: a finished trial {trial.name!r} with other settings ("
                                 f"{'; '.join(differ)}); remove the folder or give the trial another name")
        else:
            if folder.exists() and not (folder / "checkpoints").is_dir():
                raise ValueError(f"{folder}: an unfinished trial without checkpoints, nothing to resume; remove "
                                 f"the folder to train trial {trial.name!r} again")
            rc = train(argv)
            meta = read_metadata(folder)[1] if (folder / "metadata.json").is_file() else None
            if rc != 0 or meta is None or not is_finished(meta):
                raise RuntimeError(f"trial {trial.name!r}: training did not finish (exit code {rc}); see {folder}")
        row = {"family": family, "env_id": env_id, "trial": trial.name,
               "overrides": json.dumps(dict(trial.overrides), sort_keys=True, default=str), "seed": seed,
               "steps": int(meta["steps_done"]), "wall_time_s": float(meta["wall_time_s"]),
               **score(folder, env_id, kwargs, n_seeds)}  # the kwargs it trained with (checked above)
        _write_row(table_path, row)
    return _read_table(table_path)


def _write_row(table_path: Path, row: Mapping[str, Any]) -> None:
    """Replace (or add, at the end) ``row``'s trial in the sweep table at ``table_path``, atomically."""
    from fuzzy_envs.evaluation import write_csv_atomic

    table = _read_table(table_path)
    if len(table) and "trial" in table.columns:
        table = table[table["trial"] != row["trial"]]
    table = pd.concat([table, pd.DataFrame([dict(row)])], ignore_index=True)
    write_csv_atomic(table, table_path)


def condition_scores(env_id: str, policies: Sequence[str], n_seeds: int = 5, rl_rate_only: bool = True) -> pd.DataFrame:
    """The benchmark's normalised score of each policy in each quick condition of the tracking env ``env_id``,
    on PyBullet: :func:`fuzzybench.benchmark.leaderboard.normalized_scores` of the episodes (the mean over joints of
    the episode's RMS joint error over PD's mean on the same episodes; PD = 1, lower is better, a failed episode
    +inf), averaged per policy. ``policies``: names of :mod:`fuzzybench.policies` or trained model folders (a sweep
    trial's, ``logs/sweep/...``); a multi-seed condition runs seeds ``0 .. n_seeds-1``, a one-episode condition seed
    0. ``rl_rate_only``: only the conditions at the RL control period (``"... @10 ms"``), where the trained models
    act. Rows: conditions; columns: PD, then ``policies``."""
    from fuzzy_envs.evaluation import evaluate
    from fuzzybench.benchmark.conditions import TRACKING_ENVS, conditions
    from fuzzybench.benchmark.leaderboard import REFERENCES, normalized_scores
    from fuzzybench.policies import policy_factory

    if env_id not in TRACKING_ENVS:
        raise ValueError(f"condition scores are for the tracking envs {sorted(TRACKING_ENVS)}, got {env_id!r}")
    if isinstance(n_seeds, bool) or not isinstance(n_seeds, int) or n_seeds < 1:
        raise ValueError(f"n_seeds must be an integer >= 1, got {n_seeds!r}")
    names = [REFERENCES["tracking"], *policies]
    factories = {name: policy_factory(name) for name in names}  # an unknown name fails before any rollout
    episodes = [
        evaluate(factory, env_id, list(range(n_seeds)) if setting.draws else [0], **setting.env_kwargs).assign(
            env_id=env_id, condition=setting.name, policy=name)
        for setting in conditions([env_id], quick=True) if not rl_rate_only or setting.name.endswith(" ms")
        for name, factory in factories.items()
    ]  # fmt: skip
    scores = normalized_scores(pd.concat(episodes, ignore_index=True))
    table = scores.pivot_table(index="condition", columns="policy", values="score", aggfunc="mean", sort=False)
    return table.reindex(columns=names).rename_axis(index=None, columns=None)

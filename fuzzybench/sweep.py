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
reference or targets, never trained on). Columns per setting: the curve metric (RMS error [rad] averaged over
joints, or ``e_avg`` [m] on the kinematic envs), the final error ``e_ss`` [m] where the env reports one, and the
number of failed episodes.

The table ``sweep.csv`` beside the trials is rewritten (atomically) after every trial, one row per trial name, so
an interrupted sweep keeps what it measured; running the same command again scores finished trials without
retraining them and resumes an unfinished one from its last checkpoint (training always passes ``--resume``).
"""

from __future__ import annotations

import ast
import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from fuzzybench import rl_suite
from fuzzybench.policies import RL_FAMILIES, ROOT

#: where the sweeps train and write their tables
SWEEPS = ROOT / "logs" / "sweep"


@dataclass(frozen=True)
class Trial:
    """One sweep trial: a name (its folder; letters, digits, ``-``, ``_``, ``.``) and the overrides of the
    family's YAML entry (hyperparameter name → value, as ``scripts/train.py --hyperparams`` takes them)."""

    name: str
    overrides: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not self.name or not all(c.isalnum() or c in "-_." for c in self.name) or self.name.startswith("."):
            raise ValueError(f"trial name must be letters, digits, '-', '_' or '.' (not leading), got {self.name!r}")


def parse_trial(items: Sequence[str]) -> Trial:
    """``["name", "key:value", ...]`` → :class:`Trial`; values are Python literals where they parse as one
    (``gamma:0.98`` → 0.98), else strings (``normalize:dict(norm_obs=True)``, evaluated by the config reader)."""
    if not items:
        raise ValueError("a trial needs a name, then optional key:value overrides")
    name, *rest = items
    overrides: dict[str, Any] = {}
    for item in rest:
        key, found, raw = item.partition(":")
        if not found or not key:
            raise ValueError(f"trial {name!r}: overrides must be key:value, got {item!r}")
        try:
            overrides[key] = ast.literal_eval(raw)
        except (ValueError, SyntaxError):
            overrides[key] = raw
    return Trial(name, overrides)


def trial_folder(family: str, env_id: str, trial: Trial, root: Path | None = None) -> Path:
    """``root/<family folder>/<env id>/<trial name>`` (default root :data:`SWEEPS`)."""
    if family not in RL_FAMILIES:
        raise KeyError(f"unknown RL family {family!r}; known: {sorted(RL_FAMILIES)}")
    return (SWEEPS if root is None else Path(root)) / RL_FAMILIES[family][0] / env_id / trial.name


def trial_argv(family: str, env_id: str, trial: Trial, steps: int, seed: int = 0, root: Path | None = None,
               env_kwargs: Mapping[str, Any] | None = None) -> list[str]:
    """The ``scripts/train.py`` flags of one trial: the suite run's, into :func:`trial_folder`, with ``steps``
    env steps, the trial's overrides and ``env_kwargs`` added to the suite's training kwargs (later items win)."""
    if isinstance(steps, bool) or not isinstance(steps, int) or steps <= 0:
        raise ValueError(f"steps must be a positive integer, got {steps!r}")
    argv = rl_suite.train_argv(family, env_id, seed, out=trial_folder(family, env_id, trial, root))
    argv += ["--n-timesteps", str(steps)]
    if env_kwargs:
        argv += ["--env-kwargs", *(f"{k}:{rl_suite.literal(v)}" for k, v in env_kwargs.items())]
    if trial.overrides:
        argv += ["--hyperparams", *(f"{k}:{rl_suite.literal(v)}" for k, v in trial.overrides.items())]
    return argv


def _finished(folder: Path) -> dict[str, Any] | None:
    """The metadata of a finished training in ``folder`` (all steps, not interrupted), else None."""
    if not (folder / "metadata.json").is_file():
        return None
    meta = json.loads((folder / "metadata.json").read_text())
    done = not meta.get("interrupted") and int(meta.get("steps_done", 0)) >= int(meta.get("n_timesteps", 0))
    return meta if done else None


def score(folder: Path, env_id: str, env_kwargs: Mapping[str, Any], n_seeds: int) -> dict[str, float]:
    """The trial's scores on the PyBullet env in its curve settings (module docstring): ``<setting>`` (curve
    metric), ``<setting>_e_ss`` [m] (kinematic envs) and ``<setting>_failed``."""
    from baselines.rl.training import curve_metric, curve_seeds, curve_settings
    from fuzzy_envs.evaluation import evaluate
    from fuzzybench.policies import policy_factory

    factory = policy_factory(str(folder))
    out: dict[str, float] = {}
    for setting, kwargs in curve_settings(env_kwargs).items():
        table = evaluate(factory, env_id, curve_seeds(kwargs, n_seeds), **kwargs)
        out[setting] = curve_metric(table)
        if "e_ss" in table.columns:
            ess = table["e_ss"].to_numpy(float)
            out[f"{setting}_e_ss"] = float(np.nanmean(ess)) if np.isfinite(ess).any() else float("nan")
        out[f"{setting}_failed"] = int(table["failed"].sum()) if "failed" in table.columns else 0
    return out


def run(family: str, env_id: str, trials: Sequence[Trial], steps: int, seed: int = 0, n_seeds: int = 16,
        root: Path | None = None, env_kwargs: Mapping[str, Any] | None = None) -> pd.DataFrame:
    """Train (or resume) and score every trial in order; returns the sweep table, also written to
    ``<env folder>/sweep.csv`` after each trial (rows of other trial names already in it are kept, re-read
    before each write so that two sweeps of one env running at once keep each other's rows)."""
    from fuzzy_envs.evaluation import write_csv_atomic
    from fuzzybench.cli import run_command

    if not trials:
        raise ValueError("a sweep needs at least one trial")
    names = [t.name for t in trials]
    if len(set(names)) != len(names):
        raise ValueError(f"trial names must differ, got {names}")
    if isinstance(n_seeds, bool) or not isinstance(n_seeds, int) or n_seeds <= 0:
        raise ValueError(f"n_seeds must be a positive integer, got {n_seeds!r}")
    kwargs = {**rl_suite.training_kwargs(env_id), **(env_kwargs or {})}
    table_path = trial_folder(family, env_id, trials[0], root).parent / "sweep.csv"
    table = pd.DataFrame()
    for trial in trials:
        argv = trial_argv(family, env_id, trial, steps, seed, root, env_kwargs)
        folder = trial_folder(family, env_id, trial, root)
        meta = _finished(folder)
        if meta is None or int(meta["n_timesteps"]) != steps:
            if meta is not None:
                raise ValueError(f"{folder}: trained for {meta['n_timesteps']} steps, the sweep asks {steps}; "
                                 "remove the folder or give the trial another name")
            rc = run_command("train", argv, prefix="python scripts/train.py")
            meta = _finished(folder)
            if rc != 0 or meta is None:
                raise RuntimeError(f"trial {trial.name!r}: training did not finish (exit code {rc}); see {folder}")
        row = {"family": family, "env_id": env_id, "trial": trial.name,
               "overrides": json.dumps(dict(trial.overrides), sort_keys=True, default=str), "seed": seed,
               "steps": int(meta["steps_done"]), "wall_time_s": float(meta["wall_time_s"]),
               **score(folder, env_id, kwargs, n_seeds)}
        # read just before writing: another sweep of the same env may have added its rows meanwhile
        table = pd.read_csv(table_path) if table_path.is_file() else pd.DataFrame()
        if len(table) and "trial" in table.columns:
            table = table[table["trial"] != trial.name]
        table = pd.concat([table, pd.DataFrame([row])], ignore_index=True)
        write_csv_atomic(table, table_path)
    return table

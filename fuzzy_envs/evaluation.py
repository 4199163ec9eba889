"""One experiment runner for every controller: ``evaluate`` (a row per episode) and ``compare``.

``evaluate(policy, env_or_id, seeds, **env_kwargs)`` drives ``policy.predict`` through whole
episodes, records (t, q, q_ref, u, ...), times each ``predict`` call in the same loop, and turns
each rollout into the metrics of :mod:`fuzzy_envs.metrics` — the same code for PD, CTC, fuzzy
policies and SB3 models. ``compare`` runs policies × conditions × seeds into one table, writes a
CSV atomically and plots error curves.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pandas as pd
from numpy.typing import NDArray

from fuzzy_envs import metrics
from fuzzy_envs.io import atomic_path
from fuzzy_envs.policy import Policy
from fuzzy_envs.trajectory import Trajectory

Array = NDArray[np.float64]
#: A policy, or a factory building one for a given env (so presets can follow the env).
PolicyLike = Policy | Callable[[gym.Env], Policy]


def _as_env(env_or_id: gym.Env | str, env_kwargs: Mapping[str, Any]) -> tuple[gym.Env, bool]:
    if isinstance(env_or_id, str):
        return gym.make(env_or_id, **env_kwargs), True
    if env_kwargs:
        raise ValueError("env_kwargs are only used with an env id; got an env instance and kwargs")
    return env_or_id, False


def _as_policy(policy: PolicyLike, env: gym.Env) -> Policy:
    if hasattr(policy, "predict"):
        return policy  # type: ignore[return-value]
    if callable(policy):
        built = policy(env)
        if not hasattr(built, "predict"):
            raise TypeError(f"policy factory returned {type(built).__name__}, which has no predict()")
        return built
    raise TypeError(f"expected a Policy (with predict) or a factory env -> Policy, got {type(policy).__name__}")


def rollout(policy: Policy, env: gym.Env, seed: int, max_steps: int | None = None) -> Trajectory:
    """Run one episode from ``env.reset(seed=seed)`` to termination/truncation.

    Joint-tracking envs report q, q_ref, error (joint space); Cartesian envs report ee_pos and
    ee_ref (kept in ``extra``) and their ``error`` is Cartesian — each signal keeps its own width.
    """
    obs, info = env.reset(seed=seed)
    if hasattr(policy, "reset"):
        policy.reset()
    rec: dict[str, list[Any]] = {k: [] for k in (*_SIGNALS, *_EXTRA_SIGNALS)}
    comp: list[float] = []
    rew: list[float] = []
    state, episode_start, failure = None, np.array([True]), None
    steps = 0
    clock = time.perf_counter
    while True:
        t0 = clock()
        action, state = policy.predict(obs, state=state, episode_start=episode_start, deterministic=True)
        comp.append(clock() - t0)
        episode_start = np.array([False])
        obs, reward, terminated, truncated, info = env.step(action)
        steps += 1
        if "failure" in info:
            failure = info["failure"]
            rew.append(reward)  # the failure penalty counts in the return
            break
        if "applied_input" not in info and "applied_action" in info:
            info = {**info, "applied_input": info["applied_action"]}
        for key, values in rec.items():
            if key in info:
                values.append(info[key])
        rew.append(reward)
        if terminated or truncated or (max_steps is not None and steps >= max_steps):
            break

    def stack(key: str, dtype: type = float) -> Array:
        xs = rec[key]
        return np.asarray(xs, dtype).reshape(len(xs), -1) if xs else np.zeros((0, 0), dtype)

    return Trajectory(
        t=np.asarray(rec["t"], float),
        q=stack("q"),
        q_ref=stack("q_ref"),
        error=stack("error"),
        action=stack("action"),
        applied=stack("applied_input"),
        saturated=stack("saturated", bool),
        compute_s=np.asarray(comp, float),
        rewards=np.asarray(rew, float),
        failure=failure,
        extra={k: stack(k) for k in _EXTRA_SIGNALS if rec[k]},
    )


_SIGNALS = ("t", "q", "q_ref", "error", "action", "applied_input", "saturated")
_EXTRA_SIGNALS = ("ee_pos", "ee_ref")


def episode_metrics(
    traj: Trajectory, t0: float = 0.0, settle_tol: float = 0.01, motion_end: float | None = None
) -> dict[str, float]:
    """The metric set of one episode, flat ``{name_j<i>: value}`` (joints from 1); Cartesian episodes
    (with ``ee_pos``/``ee_ref``) get seed 000's e_max, e_avg, e_ss and time_to_tol [m, s] instead of
    the joint-error metrics, with the reference stopping at ``motion_end`` [s]."""
    row: dict[str, float] = {
        "steps": len(traj.t),
        "return": float(traj.rewards.sum()),
        "failed": traj.failure is not None,
    }
    row.update(metrics.timing_stats(traj.compute_s) if len(traj.compute_s) else {})
    if len(traj.t) < 2:
        return row
    t = traj.t
    effort = {
        "effort": metrics.control_effort(t, traj.applied),
        "peak_input": metrics.peak_input(traj.applied),
        "saturated_fraction": metrics.saturated_fraction(traj.saturated),
    }
    if "ee_pos" in traj.extra:
        err = metrics.cartesian_error_norm(traj.extra["ee_pos"], traj.extra["ee_ref"])
        t_stop = float(t[-1]) - 0.4 if motion_end is None else motion_end
        row.update(metrics.cartesian_metrics(t, err, t_stop=t_stop))
        per_joint = effort
    else:
        e = traj.error
        t0 = min(t0, float(t[-1]) * 0.5)
        per_joint = {
            "rms": metrics.rms_error(t, e, t0),
            "max_error": metrics.max_abs_error(t, e, t0),
            "ss_error": metrics.steady_state_error(t, e),
            "seed002_norm": metrics.seed002_norm(t, e, t0),
            "l2": metrics.l2_norm(t, e, 0.0),
            "settling_time": metrics.settling_time(t, e, settle_tol),
            "overshoot_pct": metrics.overshoot(traj.q, traj.q[0], traj.q_ref[-1]),
            **effort,
        }
        l2_total, l2_joint = metrics.seed004_l2(t, e, t0)
        per_joint["l2_deg"] = l2_joint
        row["l2_deg"] = l2_total
    for name, values in per_joint.items():
        for j, v in enumerate(np.atleast_1d(values)):
            row[f"{name}_j{j + 1}"] = float(v)
    if traj.failure is not None:  # a diverged episode has no tracking quality to average
        keep = {"steps", "return", "failed", "compute_mean_us", "compute_p99_us"}
        row = {k: (v if k in keep else float("nan")) for k, v in row.items()}
    return row


def evaluate(
    policy: PolicyLike,
    env_or_id: gym.Env | str,
    seeds: Iterable[int] = (0,),
    *,
    policy_name: str | None = None,
    csv_path: str | Path | None = None,
    trajectories: list[Trajectory] | None = None,
    **env_kwargs: Any,
) -> pd.DataFrame:
    """Evaluate ``policy`` for one episode per seed; returns a DataFrame with a row per episode.

    ``env_or_id``: an env (used as is) or an id (made with ``env_kwargs`` and closed after).
    ``trajectories``: if a list is given, each episode's :class:`Trajectory` is appended to it.
    ``csv_path``: also write the table there (atomically).
    """
    env, owned = _as_env(env_or_id, env_kwargs)
    try:
        pol = _as_policy(policy, env)
        base = env.unwrapped
        t0 = float(getattr(base, "metric_t0", 0.0))
        motion_end = getattr(base, "motion_end_time", None)
        rows = []
        for seed in seeds:
            traj = rollout(pol, env, int(seed))
            if trajectories is not None:
                trajectories.append(traj)
            row = {
                "policy": policy_name or type(pol).__name__,
                "env_id": env.spec.id if env.spec is not None else type(base).__name__,
                "seed": int(seed),
            }
            row.update(episode_metrics(traj, t0=t0, motion_end=motion_end))
            rows.append(row)
    finally:
        if owned:
            env.close()
    df = pd.DataFrame(rows)
    if csv_path is not None:
        write_csv_atomic(df, csv_path)
    return df


def write_csv_atomic(df: pd.DataFrame, path: str | Path) -> None:
    """Write ``df`` to ``path`` through a temporary file and a rename (never half-written)."""
    with atomic_path(path) as tmp:
        df.to_csv(tmp, index=False)


@dataclass(frozen=True)
class Condition:
    """An env setting of a comparison: an id plus kwargs, under a display name."""

    name: str
    env_id: str
    env_kwargs: Mapping[str, Any] = field(default_factory=dict)


def compare(
    policies: Mapping[str, PolicyLike],
    conditions: Iterable[Condition | str],
    seeds: Iterable[int] = (0, 1, 2, 3, 4),
    out_dir: str | Path | None = None,
    plot: bool = True,
) -> pd.DataFrame:
    """Run every policy on every condition for every seed: one tidy table (a row per episode).

    ``policies``: name → Policy or factory ``env -> Policy`` (factories are called per condition,
    so each policy gets the preset for that env). With ``out_dir``: writes ``results.csv`` and,
    if ``plot``, ``<condition>_tracking.png`` overlaying every policy's first-seed episode.
    """
    from fuzzy_envs.plotting import plot_tracking  # matplotlib only when needed (not a cycle)

    seeds = list(seeds)
    conds = [c if isinstance(c, Condition) else Condition(c, c) for c in conditions]
    frames = []
    for cond in conds:
        curves: dict[str, Trajectory] = {}
        for name, policy in policies.items():
            env = gym.make(cond.env_id, **dict(cond.env_kwargs))
            try:
                trajs: list[Trajectory] = []
                df = evaluate(policy, env, seeds, policy_name=name, trajectories=trajs)
            finally:
                env.close()
            df.insert(1, "condition", cond.name)
            frames.append(df)
            if trajs:
                curves[name] = trajs[0]
        if out_dir is not None and plot and curves:
            plot_tracking(curves, Path(out_dir) / f"{_slug(cond.name)}_tracking.png", title=cond.name)
    table = pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()
    if out_dir is not None:
        write_csv_atomic(table, Path(out_dir) / "results.csv")
    return table


def summarize(table: pd.DataFrame, columns: Iterable[str]) -> pd.DataFrame:
    """Mean over seeds of ``columns`` per (condition, policy)."""
    keys = [k for k in ("condition", "env_id", "policy") if k in table.columns]
    cols = [c for c in columns if c in table.columns]
    return table.groupby(keys, sort=False)[cols].mean().reset_index()


def _slug(text: str) -> str:
    return "".join(ch if ch.isalnum() or ch in "-_" else "_" for ch in text)

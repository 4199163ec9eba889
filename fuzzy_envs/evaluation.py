"""One experiment runner for every controller: ``evaluate`` (a row per episode) and ``compare``.

``evaluate(policy, env_or_id, seeds, **env_kwargs)`` drives ``policy.predict`` through whole
episodes, records (t, q, q_ref, u, ...), times each ``predict`` call in the same loop, and turns
each rollout into the metrics of :mod:`fuzzy_envs.metrics` — the same code for PD, CTC, fuzzy
policies and SB3 models. ``compare`` runs policies × conditions × seeds into one table, writes a
CSV atomically and plots error curves.

``evaluate(..., backend="batched")`` scores every seed in one batched rollout on the numpy vector env
(:mod:`fuzzy_envs.vector`, the tracking and Reach/PathTrack ids): env i is reset with seed ``seeds[i]``
(a list of seeds, so any seeds work, repeated ones too), and the rows are the PyBullet evaluation's to
round-off (``tests/test_evaluate_batched.py``). A stateless controller (``stateful = False``: PD, CTC,
IK, the fuzzy PD) gets the whole ``(N, obs_dim)`` batch per step; any other policy (AFC, SOFC, FIKM,
SB3 models — whatever does not declare ``stateful = False``) needs a factory ``env -> Policy``, called
once per seed, and each instance drives its own env (a loop over controllers, not over envs).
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


def input_range(env: Any) -> Array | None:
    """high − low of the env's (unwrapped, physical) Box action space per input, or ``None`` where it has
    no finite Box range (what :func:`episode_metrics`' ``input_variation`` is relative to)."""
    base = getattr(env, "unwrapped", env)
    space = getattr(base, "single_action_space", None)  # a vector env's per-env space
    if space is None:
        space = getattr(base, "action_space", None)
    if not isinstance(space, gym.spaces.Box):
        return None
    span = (np.asarray(space.high, float) - np.asarray(space.low, float)).reshape(-1)
    return span if np.isfinite(span).all() and (span > 0).all() else None


def episode_metrics(
    traj: Trajectory, t0: float = 0.0, settle_tol: float = 0.01, motion_end: float | None = None,
    input_span: Array | None = None,
) -> dict[str, float]:
    """The metric set of one episode, flat ``{name_j<i>: value}`` (joints from 1); Cartesian episodes
    (with ``ee_pos``/``ee_ref``) get seed 000's e_max, e_avg, e_ss and time_to_tol [m, s] instead of
    the joint-error metrics, with the reference stopping at ``motion_end`` [s]. With ``input_span`` (the
    actuator range per input, :func:`input_range`) also ``input_variation_j<i>``
    (:func:`fuzzy_envs.metrics.input_variation`)."""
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
    if input_span is not None and traj.applied.ndim == 2 and traj.applied.shape[1] == np.size(input_span):
        effort["input_variation"] = metrics.input_variation(traj.applied, input_span)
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
            "paper002_norm": metrics.paper002_norm(t, e, t0),
            "l2": metrics.l2_norm(t, e, 0.0),
            "settling_time": metrics.settling_time(t, e, settle_tol),
            "overshoot_pct": metrics.overshoot(traj.q, traj.q[0], traj.q_ref[-1]),
            **effort,
        }
        l2_total, l2_joint = metrics.paper004_l2(t, e, t0)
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
    backend: str = "pybullet",
    batch_size: int | None = None,
    **env_kwargs: Any,
) -> pd.DataFrame:
    """Evaluate ``policy`` for one episode per seed; returns a DataFrame with a row per episode.

    ``env_or_id``: an env (used as is) or an id (made with ``env_kwargs`` and closed after).
    ``trajectories``: if a list is given, each episode's :class:`Trajectory` is appended to it.
    ``csv_path``: also write the table there (atomically).
    ``backend``: ``"pybullet"`` (one episode after another on the env) or ``"batched"`` (all seeds at
    once on ``fuzzy_envs.vector``'s env of the same id and kwargs — an env instance gives its
    ``spec``; module docstring). ``batch_size``: batched only, the most seeds per rollout (default:
    all; memory ≈ 8 · steps · seeds · (5 n + 1) bytes, 0.9 GB for 1000 seeds of Planar2Track's 10 000
    steps). ``compute_mean_us``/``compute_p99_us`` are then the per-env share of each batched
    ``predict`` (its time / N), or each instance's own time for per-env instances.
    """
    if backend == "batched":
        df = _evaluate_batched(policy, env_or_id, list(seeds), policy_name, trajectories, batch_size, env_kwargs)
        if csv_path is not None:
            write_csv_atomic(df, csv_path)
        return df
    if backend != "pybullet":
        raise ValueError(f"backend must be 'pybullet' or 'batched', got {backend!r}")
    if batch_size is not None:
        raise ValueError("batch_size applies to backend='batched' only")
    env, owned = _as_env(env_or_id, env_kwargs)
    try:
        pol = _as_policy(policy, env)
        base = env.unwrapped
        t0 = float(getattr(base, "metric_t0", 0.0))
        motion_end = getattr(base, "motion_end_time", None)
        span = input_range(env)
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
            row.update(episode_metrics(traj, t0=t0, motion_end=motion_end, input_span=span))
            rows.append(row)
    finally:
        if owned:
            env.close()
    df = pd.DataFrame(rows)
    if csv_path is not None:
        write_csv_atomic(df, csv_path)
    return df


def _evaluate_batched(
    policy: PolicyLike,
    env_or_id: gym.Env | str,
    seeds: list[int],
    policy_name: str | None,
    trajectories: list[Trajectory] | None,
    batch_size: int | None,
    env_kwargs: Mapping[str, Any],
) -> pd.DataFrame:
    """``evaluate(..., backend="batched")``: the rows of the seeds, ``batch_size`` seeds per rollout."""
    from fuzzy_envs.vector import VECTOR_IDS, make_vector  # the batched envs only when asked for

    if isinstance(env_or_id, str):
        env_id, kwargs, single = env_or_id, dict(env_kwargs), None
    else:
        if env_kwargs:
            raise ValueError("env_kwargs are only used with an env id; got an env instance and kwargs")
        if env_or_id.spec is None:
            raise ValueError("backend='batched' needs an env made by gym.make (its spec names the id and kwargs)")
        env_id, kwargs, single = env_or_id.spec.id, dict(env_or_id.spec.kwargs), env_or_id
    if env_id not in VECTOR_IDS:
        raise ValueError(f"backend='batched': no batched env for {env_id!r}; available: {list(VECTOR_IDS)}")
    if not seeds:
        return pd.DataFrame()
    if batch_size is not None and (isinstance(batch_size, bool) or not isinstance(batch_size, int) or batch_size < 1):
        raise ValueError(f"batch_size must be an integer >= 1 or None, got {batch_size!r}")
    size = len(seeds) if batch_size is None else batch_size
    # the factory gets what the PyBullet evaluation gives it: a single env of the same id and kwargs
    probe = single if single is not None else gym.make(env_id, **kwargs)
    try:
        first = _as_policy(policy, probe)
        shared = getattr(first, "stateful", True) is False
        if not shared and len(seeds) > 1 and hasattr(policy, "predict"):
            raise ValueError(
                f"backend='batched': {type(first).__name__} is stateful (or does not declare stateful = False), so "
                "one instance cannot drive N plants; pass a factory env -> Policy (e.g. Cls.from_env), which is "
                "called once per seed"
            )
        rows: list[dict[str, Any]] = []
        for start in range(0, len(seeds), size):
            chunk = seeds[start : start + size]
            pols = [first] if shared else [first if j == 0 else _as_policy(policy, probe) for j in range(len(chunk))]
            venv = make_vector(env_id, num_envs=len(chunk), **kwargs)
            try:
                trajs = batched_rollout(pols, venv, chunk)
            finally:
                venv.close()
            t0 = float(getattr(venv, "metric_t0", 0.0))
            motion_end = getattr(venv, "motion_end_time", None)
            span = input_range(venv)
            for seed, traj in zip(chunk, trajs, strict=True):
                if trajectories is not None:
                    trajectories.append(traj)
                row: dict[str, Any] = {
                    "policy": policy_name or type(first).__name__,
                    "env_id": env_id,
                    "seed": int(seed),
                }
                row.update(episode_metrics(traj, t0=t0, motion_end=motion_end, input_span=span))
                rows.append(row)
    finally:
        if single is None:
            probe.close()
    return pd.DataFrame(rows)


def batched_rollout(policies: list[Policy], venv: Any, seeds: list[int]) -> list[Trajectory]:
    """One episode per seed on the vector env ``venv`` (``num_envs == len(seeds)``, NEXT_STEP autoreset):
    env i reset with ``seeds[i]``, recorded as :func:`rollout` records the single env. ``policies``: one
    stateless policy for the whole ``(N, obs_dim)`` batch, or one policy per env."""
    n_envs = venv.num_envs
    if len(seeds) != n_envs or len(policies) not in (1, n_envs):
        raise ValueError(f"need {n_envs} seeds and 1 or {n_envs} policies, got {len(seeds)} and {len(policies)}")
    obs, _ = venv.reset(seed=[int(s) for s in seeds])
    for pol in policies:
        if hasattr(pol, "reset"):
            pol.reset()
    n_steps = int(venv.max_episode_steps)
    n_act = int(venv.single_action_space.shape[0])
    active = np.ones(n_envs, dtype=bool)
    n_rec = np.zeros(n_envs, dtype=np.intp)  # recorded steps (a failing step counts in the return only)
    n_rew = np.zeros(n_envs, dtype=np.intp)
    rewards = np.zeros((n_envs, n_steps))
    comp = np.zeros((n_envs, n_steps))
    failure: list[str | None] = [None] * n_envs
    rec: dict[str, NDArray[Any]] = {}
    clock = time.perf_counter
    for k in range(n_steps):
        start = np.array([k == 0])
        if len(policies) == 1:
            t0 = clock()
            action = np.asarray(policies[0].predict(obs, state=None, episode_start=start, deterministic=True)[0])
            comp[:, k] = (clock() - t0) / n_envs
        else:
            action = np.zeros((n_envs, n_act))
            for i in np.flatnonzero(active).tolist():
                t0 = clock()
                a, _ = policies[i].predict(_row(obs, i), state=None, episode_start=start, deterministic=True)
                comp[i, k] = clock() - t0
                action[i] = np.asarray(a, float).reshape(-1)
        obs, reward, terminated, truncated, info = venv.step(action)
        failed = active & np.asarray(info.get("_failure", np.zeros(n_envs, dtype=bool)), dtype=bool)
        rewards[active, k] = reward[active]
        n_rew[active] += 1
        for i in np.flatnonzero(failed).tolist():
            failure[i] = str(info["failure"][i])
        keep = active & ~failed
        if "applied_input" not in info and "applied_action" in info:
            info = {**info, "applied_input": info["applied_action"], "_applied_input": info["_applied_action"]}
        for key in (*_SIGNALS, *_EXTRA_SIGNALS):
            if key not in info:
                continue
            values = np.asarray(info[key])
            if key not in rec:
                width = int(np.prod(values.shape[1:], dtype=int))
                rec[key] = np.zeros((n_envs, n_steps, width), dtype=bool if key == "saturated" else float)
            rec[key][keep, k] = values[keep].reshape(int(keep.sum()), -1)
        n_rec[keep] += 1
        active &= ~(terminated | truncated | failed)
        if not active.any():
            break

    def signal(key: str, i: int) -> Array:
        dtype = bool if key == "saturated" else float
        return rec[key][i, : n_rec[i]] if key in rec and n_rec[i] else np.zeros((0, 0), dtype)

    return [
        Trajectory(
            t=signal("t", i).reshape(-1),
            q=signal("q", i),
            q_ref=signal("q_ref", i),
            error=signal("error", i),
            action=signal("action", i),
            applied=signal("applied_input", i),
            saturated=signal("saturated", i),
            compute_s=comp[i, : n_rew[i]],
            rewards=rewards[i, : n_rew[i]],
            failure=failure[i],
            extra={k: signal(k, i) for k in _EXTRA_SIGNALS if k in rec and n_rec[i]},
        )
        for i in range(n_envs)
    ]


def _row(obs: Any, i: int) -> Any:
    """Env ``i``'s observation of a batched (array or ``Dict``) observation."""
    return {k: v[i] for k, v in obs.items()} if isinstance(obs, Mapping) else obs[i]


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
    backend: str = "pybullet",
) -> pd.DataFrame:
    """Run every policy on every condition for every seed: one tidy table (a row per episode).

    ``policies``: name → Policy or factory ``env -> Policy`` (factories are called per condition,
    so each policy gets the preset for that env). With ``out_dir``: writes ``results.csv`` and,
    if ``plot``, ``<condition>_tracking.png`` overlaying every policy's first-seed episode.
    ``backend``: as in :func:`evaluate` (``"batched"``: all seeds of a cell in one batched rollout).
    """
    from fuzzy_envs.plotting import plot_tracking  # matplotlib only when needed (not a cycle)

    seeds = list(seeds)
    conds = [c if isinstance(c, Condition) else Condition(c, c) for c in conditions]
    frames = []
    for cond in conds:
        curves: dict[str, Trajectory] = {}
        for name, policy in policies.items():
            trajs: list[Trajectory] = []
            if backend == "batched":
                df = evaluate(
                    policy, cond.env_id, seeds, policy_name=name, trajectories=trajs, backend=backend, **cond.env_kwargs
                )
            else:
                env = gym.make(cond.env_id, **dict(cond.env_kwargs))
                try:
                    df = evaluate(policy, env, seeds, policy_name=name, trajectories=trajs, backend=backend)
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

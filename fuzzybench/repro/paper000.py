"""Seed 000 reproduction: fuzzy inverse kinematic mapping (FIKM) vs pseudo-inverse vs damped least squares.

Settings (seed §IV, SPEC §2; envs of :mod:`fuzzy_envs.envs.kinematic`, 50 Hz, action = Δq per step):

* large steps (Figs. 9–10): ``Planar2Reach-v0`` (1.5, 0) → (0, 1.5) m and ``Planar4Reach-v0`` (1.5, 0) →
  (0, 1.0) m, 1 s; figures: error after 1 s and the time after which the error stays below 1 mm / 0.1 mm;
* paths (Figs. 11–16, eqs. 32–41): 2R curved, 4R curved, 7-DOF complex, curved and straight line, each run
  t_f + 0.4 s; figures e_max, e_avg over 0 ≤ t ≤ t_f and e_ss at t_f + 0.4 s (:func:`cartesian_metrics`);
* Table III: the 7-DOF line at 9.35, 18.71, 46.77 cm/s;
* cost: controller compute time per step measured in the same rollouts (µs, mean and p99);
* FIKM ablation (kinematic plant): each reading of the seed's §II-F / §IV-B that the text leaves open, and
  each part of §II-F switched off, one at a time (:data:`ABLATIONS`), on every path and Table III speed;
  the per-step Cartesian gain A = J C⁻¹ Jᵀ R⁻¹ of eqs. 28–30 where FIKM ends slowly; Planar2Reach with
  random targets (which misses come from the elbow's joint limit, which from the reach boundary).

Two plants: ``servo="kinematic"`` (q ← q + Δq exactly, the seed's kinematic simulation — the like-for-like
comparison) and, in the full run, ``servo="pd"`` (the PyBullet arm driven by the env's stiff joint servo).
The paths' shapes are this project's reconstruction (:mod:`fuzzy_envs.tasks.cartesian`): the seed gives
only their lengths and durations, so path-by-path numbers are comparable in magnitude, not point by point.

Policies: ``agents.fikm.FuzzyInverseKinematics`` and ``baselines.ik.PseudoInverseIK`` /
``DampedLeastSquaresIK``.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pandas as pd

import fuzzy_envs  # noqa: F401  (registers the env ids)
from agents.fikm import FuzzyInverseKinematics, GainConfig
from baselines.ik import DampedLeastSquaresIK, PseudoInverseIK
from fuzzy_envs import metrics
from fuzzy_envs.evaluation import rollout, write_csv_atomic
from fuzzy_envs.io import write_text_atomic
from fuzzy_envs.plotting import save_figure
from fuzzybench.repro.common import markdown_table

CM = 100.0
#: (case, env id, env kwargs, paper figures [cm]); the 7-DOF e_ss are garbled in the OCR ("0.0&m", "0.0%cm")
#: → None (the text: all runs within 1 mm 0.4 s after the path stops); the 4R e_max reads "34%m" — 3.4 cm is
#: our reading, consistent with Fig. 12's error peak near 0.035 m.
PATH_CASES: list[tuple[str, str, dict[str, Any], dict[str, float | None]]] = [
    ("2R curved (eq. 32-33)", "Planar2PathTrack-v0", {}, {"e_max": 2.27, "e_avg": 0.61, "e_ss": 0.00}),
    ("4R curved (eq. 34-35)", "Planar4PathTrack-v0", {}, {"e_max": 3.4, "e_avg": 1.06, "e_ss": 0.00}),
    ("7-DOF complex (eq. 36-37)", "Arm7PathTrack-v0", {"path": "complex"},
     {"e_max": 1.98, "e_avg": 0.70, "e_ss": None}),
    ("7-DOF curved (eq. 38-39)", "Arm7PathTrack-v0", {"path": "curved"},
     {"e_max": 0.71, "e_avg": 0.45, "e_ss": None}),
    ("7-DOF line (eq. 40-41)", "Arm7PathTrack-v0", {"path": "line"},
     {"e_max": 1.10, "e_avg": 0.59, "e_ss": None}),
]  # fmt: skip
#: Table III: speed [cm/s] → paper (e_max, e_avg) [cm]
TABLE3 = {9.35: (1.10, 0.59), 18.71: (1.57, 0.82), 46.77: (3.07, 1.05)}
#: Figs. 9–10: env id → (tolerance the seed reaches in 1 s [m], text)
LARGE_STEPS = {"Planar2Reach-v0": (1e-3, "within 1 mm in 1 s"), "Planar4Reach-v0": (1e-4, "within 0.1 mm in 1 s")}
#: Table IV of the seed (multiplications/divisions per step incl. Jacobian): pinv vs FIKM
PAPER_OPS = {"7-DOF": {"pinv": 498, "FIKM": 246}, "8-DOF": {"pinv": 561, "FIKM": 289}}


# ------------------------------------------------------------------------------------ policies
def policy_factories() -> dict[str, Any]:
    """Name → ``factory(env)``: FIKM, pseudo-inverse and damped least squares."""
    return {
        "FIKM": FuzzyInverseKinematics.from_env,
        "pinv": PseudoInverseIK.from_env,
        "DLS": DampedLeastSquaresIK.from_env,
    }


# ------------------------------------------------------------------------------------ rollouts
#: (method name, env id, max_increment) → policy, one per run(): FIKM's rule generation runs once per arm,
#: not once per rollout
PolicyCache = dict[tuple[str, str, Any], Any]


def _policy(cache: PolicyCache, name: str, factory: Any, env: gym.Env, env_id: str, max_increment: Any = None) -> Any:
    key = (name, env_id, max_increment)
    if key not in cache:
        cache[key] = factory(env)
    return cache[key]


def cartesian_rollout(name: str, factory: Any, env_id: str, cache: PolicyCache, **kwargs: Any) -> dict[str, np.ndarray]:
    """One episode (seed 0; the tasks are deterministic): time [s], Cartesian error norm [m], end-effector
    and reference positions [m], joint angles [rad], controller compute time [s] and saturation flags."""
    env = gym.make(env_id, **kwargs)
    try:
        policy = _policy(cache, name, factory, env, env_id, kwargs.get("max_increment"))
        obs, info = env.reset(seed=0)
        policy.reset()
        keys = ("t", "err", "x", "x_ref", "q", "compute_s", "saturated", "applied", "servo_torque")
        rec: dict[str, list] = {k: [] for k in keys}

        def add(inf: dict[str, Any], q: np.ndarray) -> None:
            rec["t"].append(inf["t"])
            rec["err"].append(inf["cartesian_error"])
            rec["x"].append(inf["ee_pos"])
            rec["x_ref"].append(inf["ee_ref"])
            rec["q"].append(q)

        base: Any = env.unwrapped
        add(info, np.asarray(obs[base.obs_layout["q"]], float))
        while True:
            t0 = time.perf_counter()
            action, _ = policy.predict(obs, deterministic=True)
            rec["compute_s"].append(time.perf_counter() - t0)
            obs, _, term, trunc, info = env.step(action)
            if "failure" in info:
                raise RuntimeError(f"{env_id}: {info['failure']}")
            add(info, info["q"])
            rec["saturated"].append(bool(np.any(info["saturated"])))
            rec["applied"].append(info["applied_action"])
            rec["servo_torque"].append(float(np.max(info["servo_torque"])))
            if term or trunc:
                break
        res = {k: np.asarray(v) for k, v in rec.items()}
        path = base.path
        res["t_f"] = np.asarray(path.duration if path is not None else 0.0)
        return res
    finally:
        env.close()


def _r(x: float | None, nd: int = 3) -> float | None:
    return None if x is None or not np.isfinite(x) else round(float(x), nd)


def _servo_figures(rec: dict[str, np.ndarray]) -> dict[str, Any]:
    """Peak servo torque [N·m] and the largest joint deviation from q_meas + Δq after a step [rad]: how far
    the PD-servo plant departs from the kinematic one (both 0 for ``servo="kinematic"``)."""
    lag = np.abs(rec["q"][1:] - (rec["q"][:-1] + rec["applied"]))
    return {"servo_peak_torque_Nm": _r(float(np.max(rec["servo_torque"])), 1), "servo_max_lag_rad": _r(lag.max(), 5)}


def _step_row(method: str, env_id: str, servo: str, rec: dict[str, np.ndarray]) -> dict[str, Any]:
    tol, text = LARGE_STEPS[env_id]
    t, err = rec["t"], rec["err"]
    above = np.flatnonzero(err > tol)
    t_tol = float(t[above[-1] + 1]) if above.size and above[-1] < len(t) - 1 else (0.0 if not above.size else None)
    return {
        "env": env_id, "servo": servo, "method": method, "initial_error_m": _r(err[0], 4),
        "error_at_1s_mm": _r(1e3 * err[-1], 5),
        "time_to_1mm_s": _r(metrics.cartesian_metrics(t, err, 0.0)["time_to_tol"]),
        "time_to_paper_tol_s": _r(t_tol), "paper_tol_mm": 1e3 * tol, "paper": text,
        "reached_paper_tol": bool(err[-1] < tol), **_servo_figures(rec),
        **{k: _r(v, 1) for k, v in metrics.timing_stats(rec["compute_s"]).items()},
    }  # fmt: skip


def _path_row(case: str, method: str, servo: str, rec: dict[str, np.ndarray], paper: dict[str, Any]) -> dict[str, Any]:
    m = metrics.cartesian_metrics(rec["t"], rec["err"], float(rec["t_f"]), hold=0.4)
    row: dict[str, Any] = {"case": case, "servo": servo, "method": method}
    for k in ("e_max", "e_avg", "e_ss"):
        row[f"{k}_cm"] = _r(CM * m[k], 5)
        row[f"paper_{k}_cm"] = paper[k]
    row["saturated_steps"] = int(np.sum(rec["saturated"]))
    row.update(_servo_figures(rec))
    row.update({k: _r(v, 1) for k, v in metrics.timing_stats(rec["compute_s"]).items()})
    return row


def interleaved_timing(factories: dict[str, Any], repeats: int, cache: PolicyCache) -> list[dict[str, Any]]:
    """Per-step ``predict`` time [µs] of every method on the same observation (the start of each arm's
    first path, a regular configuration), calls interleaved method by method so machine load hits all
    alike; median and p10 over ``repeats`` calls."""
    rows = []
    for env_id in ("Planar2PathTrack-v0", "Planar4PathTrack-v0", "Arm7PathTrack-v0"):
        env = gym.make(env_id, servo="kinematic")
        obs, _ = env.reset(seed=0)
        obs, *_ = env.step(np.zeros(env.action_space.shape, np.float32))
        pols = {name: _policy(cache, name, f, env, env_id) for name, f in factories.items()}
        times: dict[str, list[float]] = {name: [] for name in pols}
        for _ in range(repeats):
            for name, pol in pols.items():
                t0 = time.perf_counter()
                pol.predict(obs, deterministic=True)
                times[name].append(time.perf_counter() - t0)
        for name, ts in times.items():
            us = 1e6 * np.asarray(ts)
            rows.append({"env": env_id, "method": name, "median_us": _r(np.median(us), 1),
                         "p10_us": _r(np.percentile(us, 10), 1)})  # fmt: skip
        env.close()
    return rows


# ------------------------------------------------------------------------------------ FIKM ablation
#: (name, what the seed says about it, env kwargs, FIKM kwargs): one difference from the default at a time,
#: each a reading of the seed's text (§II-F, §III, §IV-B) or a part of its method switched off (§V-A)
ABLATIONS: list[tuple[str, str, dict[str, Any], dict[str, Any]]] = [
    ("default (adopted reading)", "Fig. 5 input |dr_i|/e_avg,i - 1 on [-1, 1], e_avg over the 10 previous cycles, "
     "eq. 27 IIR on the model input, Table I, osc. ON from 4 sign changes in 10", {}, {}),
    ("Fig. 5: B from |dr_i| >= e_avg,i", "'if the present error is greater than the averaged error ... big (B)' "
     "read as fully B (x = 2|dr|/e_avg - 1)", {}, {"gain_config": GainConfig(error_input="text")}),
    ("e_avg incl. this cycle", "'average error ... over the last ten control cycles' read as including the present",
     {}, {"gain_config": GainConfig(mean_includes_current=True)}),
    ("gain from ||dr||", "one gain from the error norm (the seed: per dr_i)", {},
     {"gain_config": GainConfig(error_norm=True)}),
    ("eq. 27: dr_prev = raw dr", "'dr_i,previous' read as the previous raw error (two-tap FIR)", {},
     {"gain_config": GainConfig(input_previous="raw")}),
    ("no eq. 27 filter", "§V-A: removing §II-F's modifications raises the errors", {},
     {"gain_config": GainConfig(alpha_input=1.0)}),
    ("no eq. 26 filter", "§V-A", {}, {"gain_config": GainConfig(alpha_gain=1.0)}),
    ("no oscillation detection", "Table I row ON = row OFF", {},
     {"gain_config": GainConfig(table=((1.0, 2.6, 0.8), (1.0, 2.6, 0.8)))}),
    ("no gain, no filters (K = 1)", "§V-A", {}, {"adaptive_gain": False}),
    ("no increment limit", "the seed's kinematic simulation bounds no dq (env max_increment 0.2 -> 10 rad)",
     {"max_increment": 10.0}, {}),
    ("direct scheme (rules)", "§IV-B: 'results nearly identical', indirect slightly better", {},
     {"method": "direct"}),
]  # fmt: skip


def _fikm_run(env_id: str, env_kwargs: dict[str, Any], fikm_kwargs: dict[str, Any], cache: PolicyCache) -> dict:
    """One FIKM rollout on the kinematic plant; e_max, e_avg, e_ss [cm] (path) and the final state."""
    env = gym.make(env_id, servo="kinematic", **env_kwargs)
    try:
        key = ("FIKM-ablation", env_id, repr(sorted(fikm_kwargs.items())))
        if key not in cache:
            cache[key] = FuzzyInverseKinematics.from_env(env, **fikm_kwargs)
        pol = cache[key]
        obs, info = env.reset(seed=0)
        pol.reset()
        t, err = [info["t"]], [info["cartesian_error"]]
        while True:
            action, _ = pol.predict(obs)
            obs, _, term, trunc, info = env.step(action)
            t.append(info["t"])
            err.append(info["cartesian_error"])
            if term or trunc:
                break
        path = env.unwrapped.path  # type: ignore[attr-defined]
        m = metrics.cartesian_metrics(np.asarray(t), np.asarray(err), float(path.duration), hold=0.4)
        return {k: CM * float(m[k]) for k in ("e_max", "e_avg", "e_ss")}
    finally:
        env.close()


def fikm_ablation(cache: PolicyCache) -> list[dict[str, Any]]:
    """FIKM on every path and Table III speed (kinematic plant) under each :data:`ABLATIONS` entry:
    e_avg / e_max / e_ss [cm] per case, the Table III ratio e_avg(46.77) / e_avg(9.35)."""
    rows = []
    for name, basis, env_kw, pol_kw in ABLATIONS:
        row: dict[str, Any] = {"variant": name}
        for case, env_id, kwargs, _ in PATH_CASES:
            r = _fikm_run(env_id, {**kwargs, **env_kw}, pol_kw, cache)
            row[case.split(" (")[0] + " e_avg/e_max/e_ss"] = f"{r['e_avg']:.2f}/{r['e_max']:.2f}/{r['e_ss']:.3f}"
            row.setdefault("_e_avg", []).append(r["e_avg"])
            row.setdefault("_e_ss", []).append(r["e_ss"])
        t3 = [_fikm_run("Arm7PathTrack-v0", {"path": "line", "path_speed": v / CM, **env_kw}, pol_kw, cache)
              for v in TABLE3]  # fmt: skip
        row["T3 e_avg 9.35/18.71/46.77"] = "/".join(f"{r['e_avg']:.2f}" for r in t3)
        row["T3 ratio"] = round(t3[-1]["e_avg"] / t3[0]["e_avg"], 2)
        row["max e_avg"] = round(max(row.pop("_e_avg")), 2)
        row["max e_ss"] = round(max(row.pop("_e_ss")), 3)
        row["seed basis"] = basis
        rows.append(row)
    return rows


def weak_direction(env_id: str, cache: PolicyCache, **env_kwargs: Any) -> dict[str, Any]:
    """Where FIKM ends (kinematic plant): the per-step Cartesian gain A = J C^-1 J^T R^-1 of eqs. 28-30
    (x_{k+1} - x_k = A dr), its smallest eigenvalue, the residual error's share along that eigenvector and
    J's smallest singular value — the analysis of slow convergence (Arm7Reach, the path ends)."""
    env = gym.make(env_id, servo="kinematic", **env_kwargs)
    try:
        pol = _policy(cache, "FIKM", FuzzyInverseKinematics.from_env, env, env_id)
        traj = rollout(pol, env, 0)
        dh = env.unwrapped.dh_table  # type: ignore[attr-defined]
        jac = dh.jacobian(traj.q[-1])
        a = jac @ np.diag(1 / np.abs(jac).sum(0)) @ jac.T @ np.diag(1 / np.abs(jac).sum(1))
        w, v = np.linalg.eig(a)
        w, v = w.real, v.real
        k = int(np.argmin(w))
        e = traj.extra["ee_ref"][-1] - traj.extra["ee_pos"][-1]
        along = float(np.linalg.solve(v, e)[k] * np.linalg.norm(v[:, k]))
        return {"env": env_id, **{k2: str(v2) for k2, v2 in env_kwargs.items()},
                "final_error_mm": _r(1e3 * float(np.linalg.norm(e)), 3),
                "eig_A": str(np.round(np.sort(w), 4).tolist()), "error_along_weakest_mm": _r(1e3 * abs(along), 3),
                "sigma_min_J": _r(float(np.linalg.svd(jac, compute_uv=False).min()), 3)}  # fmt: skip
    finally:
        env.close()


def random_reach(cache: PolicyCache, factories: dict[str, Any], episodes: int = 30) -> list[dict[str, Any]]:
    """Planar2Reach, target="random", seeds 0..episodes-1 (kinematic plant): the error after the episode per
    method, and how FIKM's misses split into 'elbow pinned at its joint limit' vs 'slow near the reach
    boundary'."""
    env = gym.make("Planar2Reach-v0", servo="kinematic", target="random")
    rows = []
    try:
        dh = env.unwrapped.dh_table  # type: ignore[attr-defined]
        q_hi = np.asarray(dh.q_max, float)
        for name, f in factories.items():
            pol = f(env)
            errs, at_limit, near_boundary = [], 0, 0
            for seed in range(episodes):
                traj = rollout(pol, env, seed)
                err = float(np.linalg.norm(traj.error[-1]))
                errs.append(err)
                if err > 1e-3:
                    at_limit += bool(np.any(np.abs(traj.q[-1]) >= q_hi - 1e-6))
                    near_boundary += bool(np.linalg.norm(traj.extra["ee_ref"][-1]) > 0.97 * dh.reach)
            e = np.asarray(errs)
            rows.append({"method": name, "episodes": episodes, "mean_error_m": _r(e.mean(), 4),
                         "max_error_m": _r(e.max(), 4), "within_1mm": int((e <= 1e-3).sum()),
                         "misses_at_joint_limit": at_limit,
                         "misses_target_within_3pct_of_reach": near_boundary})  # fmt: skip
    finally:
        env.close()
    return rows


# ------------------------------------------------------------------------------------ plots
def _plot_xy(curves: dict[str, dict[str, np.ndarray]], path: Path, title: str) -> Path:
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5, 5))
    first = next(iter(curves.values()))
    ax.plot(first["x_ref"][:, 0], first["x_ref"][:, 1], "k:", label="desired")
    ax.plot(first["x_ref"][-1, 0], first["x_ref"][-1, 1], "k*", ms=12, label="target / path end")
    ax.plot(first["x"][0, 0], first["x"][0, 1], "ko", ms=6, label="start")
    for name, rec in curves.items():
        ax.plot(rec["x"][:, 0], rec["x"][:, 1], label=name)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal")
    ax.set_title(title)
    ax.legend()
    return save_figure(fig, path)


def _plot_err(curves: dict[str, dict[str, np.ndarray]], path: Path, title: str) -> Path:
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 3.5))
    for name, rec in curves.items():
        ax.plot(rec["t"], CM * rec["err"], label=name)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("Cartesian error [cm]")
    ax.set_title(title)
    ax.legend()
    ax.set_yscale("log")
    return save_figure(fig, path)


# ------------------------------------------------------------------------------------ run
def run(out: Path, quick: bool = False) -> dict[str, Any]:
    """Run every setting, write ``report.md``, CSVs and plots into ``out``, return all figures.

    ``quick``: the kinematic plant only, no plots of the paths (≈ 20 s); the full run adds the PyBullet
    servo plant and all figures."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    factories = policy_factories()
    cache: PolicyCache = {}
    servos = ("kinematic",) if quick else ("kinematic", "pd")
    steps, paths, table3, plots = [], [], [], []
    for servo in servos:
        for env_id in LARGE_STEPS:
            curves = {name: cartesian_rollout(name, f, env_id, cache, servo=servo) for name, f in factories.items()}
            steps += [_step_row(name, env_id, servo, rec) for name, rec in curves.items()]
            if servo == "kinematic" or not quick:
                tag = env_id.split("-")[0]
                plots.append(_plot_xy(curves, out / f"step_{tag}_{servo}_xy.png", f"{env_id} ({servo})").name)
                plots.append(_plot_err(curves, out / f"step_{tag}_{servo}_err.png", f"{env_id} ({servo})").name)
        for case, env_id, kwargs, paper in PATH_CASES:
            curves = {
                name: cartesian_rollout(name, f, env_id, cache, servo=servo, **kwargs) for name, f in factories.items()
            }
            paths += [_path_row(case, name, servo, rec, paper) for name, rec in curves.items()]
            if not quick:
                tag = case.split(" (")[0].replace(" ", "_")
                if env_id != "Arm7PathTrack-v0":
                    plots.append(_plot_xy(curves, out / f"path_{tag}_{servo}_xy.png", f"{case} ({servo})").name)
                plots.append(_plot_err(curves, out / f"path_{tag}_{servo}_err.png", f"{case} ({servo})").name)
        for v_cm, (p_max, p_avg) in TABLE3.items():
            for name, f in factories.items():
                rec = cartesian_rollout(
                    name, f, "Arm7PathTrack-v0", cache, servo=servo, path="line", path_speed=v_cm / CM
                )
                row = _path_row(f"line {v_cm} cm/s", name, servo, rec, {"e_max": p_max, "e_avg": p_avg, "e_ss": None})
                table3.append({"speed_cm_s": v_cm, **row})
    cost = (
        pd.DataFrame(paths + steps)
        .groupby(["servo", "method"])[["compute_mean_us", "compute_p99_us"]]
        .median()
        .reset_index()
        .to_dict("records")
    )
    timing = interleaved_timing(factories, 200 if quick else 2000, cache)
    ablation = fikm_ablation(cache)
    analysis = [weak_direction("Arm7Reach-v0", cache), weak_direction("Arm7PathTrack-v0", cache, path="line")]
    random_2r = random_reach(cache, factories, 30)
    claims = _claims(steps, paths, table3)
    for name, rows in (("large_steps", steps), ("paths", paths), ("table3", table3)):
        write_csv_atomic(pd.DataFrame(rows), out / f"{name}.csv")
    res = {
        "paper": "000",
        "quick": quick,
        "quick_note": "quick: kinematic plant only, no path plots" if quick else "",
        "methods": list(factories),
        "units": {"error_at_1s_mm": "mm", "e_max_cm": "cm", "e_avg_cm": "cm", "e_ss_cm": "cm",
                  "time_to_1mm_s": "s", "compute_mean_us": "µs", "median_us": "µs", "speed_cm_s": "cm/s",
                  "servo_peak_torque_Nm": "N·m", "servo_max_lag_rad": "rad"},
        "large_steps": steps,
        "paths": paths,
        "table3": table3,
        "cost": cost,
        "timing_interleaved": timing,
        "fikm_ablation": ablation,
        "fikm_weak_direction": analysis,
        "random_reach_2r": random_2r,
        "claims": claims,
        "paper_table4_mult_div": PAPER_OPS,
        "plots": plots,
    }  # fmt: skip
    write_text_atomic(out / "report.md", _report(res))
    return res


def _claims(steps: list[dict], paths: list[dict], table3: list[dict]) -> list[dict[str, Any]]:
    """The seed's claims (SPEC §6), checked per plant and method on the measured figures."""
    out = []
    for (servo, method), _ in pd.DataFrame(steps).groupby(["servo", "method"]):
        s = [r for r in steps if r["servo"] == servo and r["method"] == method]
        p = [r for r in paths if r["servo"] == servo and r["method"] == method]
        t3 = sorted((r for r in table3 if r["servo"] == servo and r["method"] == method), key=lambda r: r["speed_cm_s"])
        avg = [r["e_avg_cm"] for r in t3]
        out += [
            {"servo": servo, "method": method, "claim": f"{r['env']}: {r['paper']}", "paper": True,
             "ours": r["reached_paper_tol"], "measured": f"{r['error_at_1s_mm']} mm at 1 s"} for r in s
        ] + [
            {"servo": servo, "method": method, "claim": "path e_avg 0.45-1.06 cm (<= ~1 cm) on every path",
             "paper": True, "ours": all(r["e_avg_cm"] <= 1.06 for r in p),
             "measured": f"max e_avg {max(r['e_avg_cm'] for r in p)} cm"},
            {"servo": servo, "method": method, "claim": "e_ss < 1 mm 0.4 s after every path stops", "paper": True,
             "ours": all(r["e_ss_cm"] < 0.1 for r in p), "measured": f"max e_ss {max(r['e_ss_cm'] for r in p)} cm"},
            {"servo": servo, "method": method, "claim": "Table III: e_avg grows with speed (0.59 -> 0.82 -> 1.05 cm)",
             "paper": True, "ours": bool(np.all(np.diff(avg) > 0)), "measured": f"e_avg {avg} cm"},
        ]  # fmt: skip
    return out


def _findings(res: dict[str, Any]) -> list[str]:
    """Sentences computed from the measured figures (kinematic plant: the seed's own kind of simulation)."""
    out = []
    for method in res["methods"]:
        steps = {r["env"]: r for r in res["large_steps"] if r["method"] == method and r["servo"] == "kinematic"}
        paths = [r for r in res["paths"] if r["method"] == method and r["servo"] == "kinematic"]
        t3 = sorted((r for r in res["table3"] if r["method"] == method and r["servo"] == "kinematic"),
                    key=lambda r: r["speed_cm_s"])  # fmt: skip
        avg = [r["e_avg_cm"] for r in paths]
        ratio_avg = t3[-1]["e_avg_cm"] / t3[0]["e_avg_cm"] if t3[0]["e_avg_cm"] else float("nan")
        ratio_max = t3[-1]["e_max_cm"] / t3[0]["e_max_cm"] if t3[0]["e_max_cm"] else float("nan")
        out.append(
            f"- **{method}**: large step 2R {steps['Planar2Reach-v0']['error_at_1s_mm']} mm and 4R "
            f"{steps['Planar4Reach-v0']['error_at_1s_mm']} mm after 1 s (paper: < 1 mm, < 0.1 mm); path e_avg "
            f"{min(avg)}–{max(avg)} cm (paper 0.45–1.06 cm), max e_ss {max(r['e_ss_cm'] for r in paths)} cm; "
            f"Table III 9.35 → 46.77 cm/s multiplies e_avg by {ratio_avg:.2f} and e_max by {ratio_max:.2f} "
            "(paper 1.78 and 2.79)."
        )
    timing = res["timing_interleaved"]
    for env_id in sorted({r["env"] for r in timing}):
        t = {r["method"]: r["median_us"] for r in timing if r["env"] == env_id}
        if "FIKM" in t and "pinv" in t:
            out.append(
                f"- cost on {env_id}: FIKM {t['FIKM']} µs vs pinv {t['pinv']} µs per step (ratio "
                f"{t['FIKM'] / t['pinv']:.2f}; the seed counts ≈ 0.5 of pinv's multiplications for 7 DOF)."
            )
    return out


def _report(res: dict[str, Any]) -> str:
    lines = [
        "# Seed 000 — fuzzy inverse kinematic mapping: reproduction\n",
        f"Methods: {', '.join(res['methods'])}.\n",
        "Plants: `kinematic` = q ← q + Δq (the seed's simulation); `pd` = PyBullet arm under the env's joint servo.",
        "Path shapes are reconstructions with the seed's lengths and durations (see fuzzy_envs/tasks/cartesian.py).",
        "Paper values: the 4R e_max prints as '34%m' (read as 3.4 cm, Fig. 12 peaks near 3.5 cm); the 7-DOF e_ss",
        "are garbled ('0.0&m') and shown as None (the text: every run within 1 mm 0.4 s after the path stops).\n",
        "## Findings (computed)\n",
        *_findings(res),
        "",
        "## Large steps (Figs. 9–10)\n",
        markdown_table([{k: r[k] for k in ("env", "servo", "method", "error_at_1s_mm", "time_to_1mm_s",
                                             "time_to_paper_tol_s", "paper", "servo_peak_torque_Nm",
                                             "servo_max_lag_rad")} for r in res["large_steps"]]),
        "\n## Paths (eqs. 32–41), errors in cm; paper beside ours\n",
        markdown_table([{k: v for k, v in r.items() if not k.startswith("compute")} for r in res["paths"]]),
        "\n## Table III: 7-DOF straight line, speed vs error [cm]\n",
        markdown_table([{k: r[k] for k in ("speed_cm_s", "servo", "method", "e_max_cm", "paper_e_max_cm",
                                             "e_avg_cm", "paper_e_avg_cm", "e_ss_cm")} for r in res["table3"]]),
        "\n## Controller cost per step (median over runs, µs; measured in the same rollouts)\n",
        markdown_table(res["cost"]),
        "\nInterleaved timing on one observation per arm (µs per predict):\n",
        markdown_table(res["timing_interleaved"]),
        f"\nSeed Table IV (mult./div. per step): {res['paper_table4_mult_div']}\n",
        "\n## FIKM ablation (kinematic plant; one difference from the default at a time; cm)\n",
        markdown_table(res["fikm_ablation"]),
        "\n## Why FIKM converges slowly at some configurations (eqs. 28-30 are a scaled transpose)\n",
        "Per step the end effector moves by A dr with A = J C^-1 J^T R^-1 (R, C: the row and column sums of |J|,"
        " eqs. 23-24). Where A has a small eigenvalue the error along its eigenvector shrinks by only ~K·λ_min per"
        " step, whatever the gain law does:\n",
        markdown_table(res["fikm_weak_direction"]),
        "\nPlanar2Reach with random targets (30 seeds, 1 s episodes):\n",
        markdown_table(res["random_reach_2r"]),
        "\n## Claims (paper vs ours)\n",
        markdown_table(res["claims"]),
    ]  # fmt: skip
    return "\n".join(lines)

"""Seed 003 reproduction: self-organizing fuzzy control (SOFC) of a SCARA arm (Figs. 4.2–4.12).

Setting (seed 003 section 4.1, as registered in ``ScaraTrack-v0``): joints 1–2 of the SCARA arm
(``fuzzy_envs.robots.scara``; torque input ±150 / ±60 N·m), 1 ms control period, 2 s episodes,
references ``step`` (0 → 0.5 rad on both joints at t = 0, arm at rest at 0), ``ramp``
(0.5 rad/s) and ``sinusoid`` (0.5 rad, 0.5 Hz), payloads 0, 1, 2, 3, 4 kg at the tool. The
seed's figures show single 2 s runs; it states only qualitatively that SOFC has "less
steady-state error than the conventional one" — it prints **no numbers**, so there is no
paper figure to put beside ours, only that claim.

Controllers (all with the same small-signal gains K_p = 1500, 400 N·m/rad, K_d = 120, 30 N·m·s/rad
— the PD baseline's preset, not retuned for this comparison):

* ``SOFC`` — :class:`agents.sofc.SelfOrganizingFuzzy` with its documented defaults, starting
  every episode from the initial table (``keep_learning=False``);
* ``FixedRuleFuzzy`` — the same fuzzy controller without self-organisation (the seed's
  "conventional" fuzzy controller);
* ``PD`` — :class:`baselines.joint_control.PD` from its preset;
* ``SOFC_paper_rules`` (ablation, step and ramp only, not part of the claim) — SOFC with the seed's
  error-only performance rules, i.e. without the convergence gate of :mod:`agents.sofc`.

Measures per joint (from :func:`fuzzy_envs.evaluation.evaluate` / :mod:`fuzzy_envs.metrics`):

* ``ss_error_j*`` — **steady-state error** := mean |e| over the last 0.2 s of the episode
  (t ≥ T − 0.2 s; :data:`SS_WINDOW_S`) [rad];
* ``rms_j*`` — RMS error for t ≥ 1 s (the env's ``metric_t0``) [rad]; ``rms_full_j*`` — over the
  whole episode [rad];
* ``overshoot_pct_j*`` — step only, relative to the 0.5 rad step [%];
* ``settling_time_j*`` — step only, time after which |e| stays below 0.01 rad (2 % of the step) [s];
* ``compute_mean_us`` — the controller's mean ``predict`` time measured in the same run [µs]
  (inflated when other processes share the CPU); ``predict_best_us`` — best of 5 × 1000 calls
  (:func:`predict_cost_us`) [µs].

Learning over repeated trials: SOFC with ``keep_learning=True`` runs :data:`N_TRIALS` consecutive
2 s trials of the same reference and payload (table and scaling factors kept); per trial the
whole-episode RMS error and the steady-state error are recorded, and the rule table before and
after is saved (JSON) and plotted.

Velocities in the figures are central differences of the recorded 1 ms positions.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pandas as pd

import fuzzy_envs  # noqa: F401  (registers the env ids)
from agents.sofc import FixedRuleFuzzy, SelfOrganizingFuzzy
from baselines.joint_control import PD
from fuzzy_envs import metrics
from fuzzy_envs.evaluation import Trajectory, evaluate, rollout, write_csv_atomic
from fuzzy_envs.io import write_text_atomic
from fuzzy_envs.plotting import save_figure
from fuzzybench.repro.common import markdown_table

ENV_ID = "ScaraTrack-v0"
REFERENCES = ("step", "ramp", "sinusoid")
PAYLOADS_KG = (0.0, 1.0, 2.0, 3.0, 4.0)
DURATION_S = 2.0
#: Steady-state window: mean |e| over the last 0.2 s [s].
SS_WINDOW_S = 0.2
N_TRIALS = 10
#: A change of the whole-trial RMS below 5 % is reported as "unchanged".
TRIAL_TOL = 0.05
TRIAL_PAYLOADS_KG = (0.0, 4.0)
#: References and payloads of the steady-state claim (the seed's step and ramp, 0–4 kg).
CLAIM_REFERENCES = ("step", "ramp")
#: Spacing of float32 numbers at 0.5 rad: the resolution of the observed positions [rad].
FLOAT32_ULP_AT_HALF = float(np.spacing(np.float32(0.5)))
CONTROLLERS: dict[str, Callable[[gym.Env], Any]] = {
    "SOFC": SelfOrganizingFuzzy.from_env,
    "FixedRuleFuzzy": FixedRuleFuzzy.from_env,
    "PD": PD.from_env,
}
#: Ablation, not a seed controller: SOFC with the seed's error-only performance rules (no gate).
ABLATIONS: dict[str, Callable[[gym.Env], Any]] = {
    "SOFC_paper_rules": lambda env: SelfOrganizingFuzzy.from_env(env, convergence_gate=None),
}
QUICK = {"payloads": (0.0, 4.0), "n_trials": 3, "trial_payloads": (4.0,), "trial_references": ("step", "ramp")}


def steady_state_error(traj: Trajectory, window: float = SS_WINDOW_S) -> np.ndarray:
    """Mean |e| per joint over the last ``window`` seconds of the episode [rad]."""
    return metrics.steady_state_error(traj.t, traj.error, window)


def _episode(factory: Callable[[gym.Env], Any], reference: str, payload: float, duration: float,
             name: str) -> tuple[dict[str, Any], Trajectory]:
    trajs: list[Trajectory] = []
    df = evaluate(factory, ENV_ID, [0], policy_name=name, trajectories=trajs, trajectory=reference,
                  payload_kg=payload, duration=duration)  # fmt: skip
    traj = trajs[0]
    row = {"reference": reference, "payload_kg": payload, "controller": name}
    ss, rms_full = steady_state_error(traj), metrics.rms_error(traj.t, traj.error)  # whole episode
    rec = df.iloc[0]
    for j in (1, 2):
        row[f"ss_error_j{j}"] = float(ss[j - 1])
        row[f"rms_j{j}"] = float(rec[f"rms_j{j}"])
        row[f"rms_full_j{j}"] = float(rms_full[j - 1])
        step = reference == "step"
        row[f"overshoot_pct_j{j}"] = float(rec[f"overshoot_pct_j{j}"]) if step else None
        row[f"settling_time_j{j}"] = float(rec[f"settling_time_j{j}"]) if step else None
        row[f"peak_input_j{j}"] = float(rec[f"peak_input_j{j}"])
    row["compute_mean_us"] = float(rec["compute_mean_us"])
    row["failed"] = bool(rec["failed"])
    return row, traj


def _claims(rows: list[dict[str, Any]], references: tuple[str, ...], payloads: tuple[float, ...]) -> dict[str, Any]:
    by = {(r["reference"], r["payload_kg"], r["controller"]): r for r in rows}
    cases, failures = {}, []
    for ref in references:
        for p in payloads:
            for j in (1, 2):
                key = f"ss_error_j{j}"
                s, f, d = (by[(ref, p, c)][key] for c in ("SOFC", "FixedRuleFuzzy", "PD"))
                ok = s < f and s < d
                tag = f"{ref}_payload{p:g}kg_joint{j}"
                cases[tag] = {"SOFC_rad": s, "FixedRuleFuzzy_rad": f, "PD_rad": d, "holds": ok}
                if not ok:
                    failures.append(tag)
    return {"claim": "SOFC steady-state error below FixedRuleFuzzy's and PD's (seed 003, section 5)",
            "paper_value": "qualitative only (no numbers in the seed)", "holds_everywhere": not failures,
            "failures": failures, "cases": cases}  # fmt: skip


def _trials(out: Path, reference: str, payload: float, n: int, duration: float) -> dict[str, Any]:
    env = gym.make(ENV_ID, trajectory=reference, payload_kg=payload, duration=duration)
    sofc = SelfOrganizingFuzzy.from_env(env, keep_learning=True)
    tag = f"{reference}_payload{payload:g}kg"
    initial = sofc.rule_table.copy()
    rms, ss, failed = [], [], []
    try:
        for _ in range(n):
            traj = rollout(sofc, env, seed=0)
            failed.append(traj.failure is not None)
            rms.append(metrics.rms_error(traj.t, traj.error).tolist())
            ss.append(steady_state_error(traj).tolist())
    finally:
        env.close()
    sofc.reset()  # ends the last trial (final scaling update), table kept
    sofc.save_rule_table(out / f"rule_table_{tag}_after{n}.json")
    sofc.plot_rule_table(out / f"rule_table_{tag}_after{n}.png", title=f"learned after {n} trials, {tag}")
    rms_a, ss_a = np.array(rms), np.array(ss)
    return {"reference": reference, "payload_kg": payload, "n_trials": n,
            "rms_full_rad_per_trial": rms, "ss_error_rad_per_trial": ss, "failed": failed,
            "rms_improved": bool(np.all(rms_a[-1] < (1 - TRIAL_TOL) * rms_a[0])),
            "ss_improved": bool(np.all(ss_a[-1] < ss_a[0])),
            "rms_last_over_first": (rms_a[-1] / rms_a[0]).tolist(),
            "table_change_max_levels": float(np.abs(sofc.rule_table - initial).max()),
            "ge_over_initial": (sofc.ge / sofc.ge0).tolist(),
            "gc_over_initial": (sofc.gc / sofc.gc0).tolist()}  # fmt: skip


def predict_cost_us(n: int = 1000, repeats: int = 5) -> dict[str, float]:
    """Best-of-``repeats`` mean ``predict`` time [µs] of each controller over ``n`` calls on one
    step-reference observation near the target (learning active for SOFC): the cost with the least
    interference from other processes, beside the in-run means of ``evaluate``."""
    env = gym.make(ENV_ID)
    obs, _ = env.reset(seed=0)
    layout: dict[str, slice] = env.unwrapped.obs_layout  # type: ignore[attr-defined]
    obs[layout["q"]] = [0.49, 0.499]
    out = {}
    for name, factory in {**CONTROLLERS, **ABLATIONS}.items():
        policy, best = factory(env), np.inf
        for _ in range(repeats):
            t0 = time.perf_counter()
            for _ in range(n):
                policy.predict(obs)
            best = min(best, (time.perf_counter() - t0) / n)
        out[name] = 1e6 * best
    env.close()
    return out


def _plot_links(out: Path, reference: str, curves: dict[float, dict[str, Trajectory]], velocity: bool) -> list[str]:
    import matplotlib.pyplot as plt

    files = []
    payloads = sorted(curves)
    for j in (0, 1):
        rows = 3 if velocity else 2
        fig, axes = plt.subplots(rows, len(payloads), figsize=(4.2 * len(payloads), 2.6 * rows), squeeze=False,
                                 sharex=True)  # fmt: skip
        for c, p in enumerate(payloads):
            first = next(iter(curves[p].values()))
            dt = float(np.median(np.diff(first.t)))
            axes[0, c].plot(first.t, first.q_ref[:, j], "k--", lw=1.2, label="reference")
            if velocity:
                axes[1, c].plot(first.t, np.gradient(first.q_ref[:, j], dt), "k--", lw=1.2, label="reference")
            for name, tr in curves[p].items():
                axes[0, c].plot(tr.t, tr.q[:, j], lw=1.0, label=name)
                if velocity:
                    axes[1, c].plot(tr.t, np.gradient(tr.q[:, j], dt), lw=1.0, label=name)
                axes[-1, c].semilogy(tr.t, np.abs(tr.error[:, j]) + 1e-12, lw=0.8, label=name)
            axes[0, c].set_title(f"link {j + 1}, {reference}, payload {p:g} kg")
            axes[0, c].set_ylabel("q [rad]")
            if velocity:
                axes[1, c].set_ylabel("q̇ [rad/s]")
            axes[-1, c].set_ylabel("|e| [rad]")
            axes[-1, c].set_xlabel("t [s]")
            for ax in axes[:, c]:
                ax.grid(alpha=0.3)
        axes[0, 0].legend(fontsize=7)
        name = f"fig_{reference}_link{j + 1}.png"
        save_figure(fig, out / name)
        files.append(name)
    return files


def _plot_trials(out: Path, trials: list[dict[str, Any]]) -> str:
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6))
    for tr in trials:
        k = np.arange(1, tr["n_trials"] + 1)
        lab = f"{tr['reference']}, {tr['payload_kg']:g} kg"
        axes[0].semilogy(k, np.max(tr["rms_full_rad_per_trial"], axis=1), "o-", label=lab)
        axes[1].semilogy(k, np.max(tr["ss_error_rad_per_trial"], axis=1), "o-", label=lab)
    axes[0].set_ylabel("RMS error, whole trial, worse joint [rad]")
    axes[1].set_ylabel("steady-state error, worse joint [rad]")
    for ax in axes:
        ax.set_xlabel("trial")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    save_figure(fig, out / "fig_learning_trials.png")
    return "fig_learning_trials.png"


def _run(out: Path, quick: bool, payloads: tuple[float, ...], n_trials: int, trial_payloads: tuple[float, ...],
         trial_references: tuple[str, ...], duration: float = DURATION_S) -> dict[str, Any]:
    out.mkdir(parents=True, exist_ok=True)
    rows: list[dict[str, Any]] = []
    curves: dict[str, dict[float, dict[str, Trajectory]]] = {r: {} for r in REFERENCES}
    for ref in REFERENCES:
        for p in payloads:
            for name, factory in CONTROLLERS.items():
                row, traj = _episode(factory, ref, p, duration, name)
                rows.append(row)
                curves[ref].setdefault(p, {})[name] = traj
            if ref in CLAIM_REFERENCES:
                rows += [_episode(f, ref, p, duration, name)[0] for name, f in ABLATIONS.items()]
    table = pd.DataFrame(rows)
    write_csv_atomic(table, out / "paper003.csv")
    plots = []
    for ref in REFERENCES:
        shown = {p: c for p, c in curves[ref].items() if p in (0.0, 2.0, 3.0, 4.0)} or curves[ref]
        plots += _plot_links(out, ref, shown, velocity=ref != "step")
    env = gym.make(ENV_ID)
    SelfOrganizingFuzzy.from_env(env).plot_rule_table(out / "rule_table_initial.png", title="initial rule table")
    env.close()
    trials = [_trials(out, ref, p, n_trials, duration) for ref in trial_references for p in trial_payloads]
    write_csv_atomic(pd.DataFrame([{k: v for k, v in t.items() if not isinstance(v, list)} for t in trials]),
                     out / "paper003_trials.csv")  # fmt: skip
    plots.append(_plot_trials(out, trials))
    claims = _claims(rows, CLAIM_REFERENCES, payloads)
    timing = {c: float(table.loc[table.controller == c, "compute_mean_us"].mean()) for c in (*CONTROLLERS, *ABLATIONS)}
    res: dict[str, Any] = {
        "paper": "003", "env_id": ENV_ID, "quick": quick, "duration_s": duration, "control_dt_s": 1e-3,
        "payloads_kg": list(payloads), "references": list(REFERENCES),
        "units": {"ss_error": "rad", "rms": "rad", "overshoot": "%", "settling_time": "s", "compute": "µs"},
        "definitions": {"ss_error": f"mean |e| over the last {SS_WINDOW_S} s", "rms": "t >= 1 s",
                        "rms_full": "whole episode", "settling_time": "|e| < 0.01 rad to the end"},
        "paper_numbers": "none: the seed's results are qualitative (figures and 'less steady-state error')",
        "steady_state_claim": claims, "trials": trials, "compute_mean_us": timing,
        "predict_best_us": predict_cost_us(),
        "step_settling_time_s": _step_worst(table, "settling_time"),
        "step_overshoot_pct": _step_worst(table, "overshoot_pct"),
        "episodes": rows, "plots": plots,
    }  # fmt: skip
    write_text_atomic(out / "report.md", _report(res, table))
    return res


def _report(res: dict[str, Any], table: pd.DataFrame) -> str:
    claims = res["steady_state_claim"]
    cols = ["reference", "payload_kg", "controller", "ss_error_j1", "ss_error_j2", "rms_j1", "rms_j2",
            "rms_full_j1", "rms_full_j2", "overshoot_pct_j1", "overshoot_pct_j2", "settling_time_j1",
            "settling_time_j2", "compute_mean_us"]  # fmt: skip
    episodes = [{c: ("" if r[c] is None else r[c]) for c in cols} for r in res["episodes"]]
    trial_rows = [{"reference": t["reference"], "payload_kg": t["payload_kg"], "trials": t["n_trials"],
                   "rms_first_j1": t["rms_full_rad_per_trial"][0][0], "rms_last_j1": t["rms_full_rad_per_trial"][-1][0],
                   "rms_first_j2": t["rms_full_rad_per_trial"][0][1], "rms_last_j2": t["rms_full_rad_per_trial"][-1][1],
                   "ss_first_max": max(t["ss_error_rad_per_trial"][0]),
                   "ss_last_max": max(t["ss_error_rad_per_trial"][-1]),
                   "rms_improved_5pct": t["rms_improved"], "ss_improved": t["ss_improved"]}
                  for t in res["trials"]]  # fmt: skip
    lines = [
        "# Seed 003 — self-organizing fuzzy control of a SCARA arm\n",
        f"Env `{res['env_id']}`, {res['duration_s']} s at 1 ms, payloads {res['payloads_kg']} kg"
        + (" (**quick mode**: reduced payloads/trials)" if res["quick"] else "") + ".\n",
        "The seed gives **no numbers**, only figures and the qualitative claim that SOFC has less steady-state "
        "error than the conventional controller; every number below is ours.\n",
        "Steady-state error = mean |e| over the last 0.2 s; RMS for t ≥ 1 s; rms_full over the whole episode; "
        "settling to |e| < 0.01 rad. All three controllers share K_p = 1500/400 N·m/rad, K_d = 120/30 N·m·s/rad.\n",
        f"## Claim: {claims['claim']}\n",
        f"Holds in every case (step and ramp, each payload, each joint): **{claims['holds_everywhere']}**"
        + (f"; fails in {claims['failures']}" if claims["failures"] else "") + ".\n",
        markdown_table([{"case": k, **v} for k, v in claims["cases"].items()]),
        f"\nResolution floor: observations are float32, whose spacing at 0.5 rad is {FLOAT32_ULP_AT_HALF:.3g} rad; "
        "step steady-state errors of that order are at the sensing resolution, so differences between two "
        "controllers there are not physically meaningful.\n",
        _trial_findings(res["trials"]),
        "\nStep transient (worst joint and payload): " + "; ".join(
            f"{c}: settling {res['step_settling_time_s'][c]:.3g} s, overshoot {res['step_overshoot_pct'][c]:.3g} %"
            for c in res["step_settling_time_s"]) + ". The fuzzy controllers approach more slowly than PD: while "
        "e_n is saturated at 6 the output balances at GC·q̇ ≈ 6 levels, i.e. a speed limit of about 6/GC rad/s.\n",
        "\n## All episodes\n",
        markdown_table(episodes),
        "\n## Learning over repeated trials (SOFC, table kept)\n",
        markdown_table(trial_rows),
        "\n## Controller cost (mean predict time in the same runs, µs)\n",
        markdown_table([{"controller": k, "compute_mean_us (in-run mean)": v,
                         "predict_best_us (best of 5 x 1000 calls)": res["predict_best_us"][k]}
                        for k, v in res["compute_mean_us"].items()]),
        "\n## Deviations from the seed and choices\n",
        "- The seed gives no arm data: the SCARA is `fuzzy_envs.robots.scara` (documented there), with Coulomb "
        "and viscous joint friction; the seed's 'conventional' controller is read as the same fuzzy controller "
        "without self-organisation (`FixedRuleFuzzy`); PD is added as the classical baseline.\n",
        "- Not in the seed, chosen and exposed in `agents.sofc`: initial rule table (diagonal PD table), "
        "delay-in-penalty 10 samples, learning gain 0.1, product t-norm / weighted average, scaling-factor "
        "update every 0.1 s within GE ∈ [1, 8]·GE₀ and GC ∈ [0.5, 1]·GC₀, GU = actuator bound / 6.\n",
        "- The seed's performance rules use the error level alone; SOFC adds a convergence gate (no correction "
        "while |e_n| > 1 level and the error already shrinks). `SOFC_paper_rules` is the ungated ablation: same "
        "steady state, but large step overshoot (see the episode table).\n",
        "- The seed's figures are single 2 s runs; learning over repeated trials is our addition, as asked.\n",
        "\n## Figures\n",
        *[f"- `{p}`\n" for p in res["plots"]],
        "- `rule_table_initial.png`, `rule_table_*_after*.png|json` — rule table before / after the trials\n",
    ]
    return "\n".join(lines)


def _step_worst(table: pd.DataFrame, metric: str) -> dict[str, float]:
    """Largest ``metric`` over joints and payloads on the step reference, per controller."""
    step = table[table.reference == "step"]
    cols = [f"{metric}_j1", f"{metric}_j2"]
    out = {}
    for c in step.controller.unique():
        values = step.loc[step.controller == c, cols].to_numpy(float)
        out[c] = float(np.nanmax(values)) if np.isfinite(values).any() else float("nan")  # NaN: never settled
    return out


def _trial_findings(trials: list[dict[str, Any]]) -> str:
    lines = ["\nRepeated trials (whole-trial RMS, last vs first, both joints):"]
    for t in trials:
        ratio = ", ".join(f"{r:.3g}" for r in t["rms_last_over_first"])
        worst = max(t["rms_last_over_first"])
        verdict = ("improves" if worst < 1 - TRIAL_TOL else "does NOT improve (unchanged within 5 %)"
                   if worst <= 1 + TRIAL_TOL else "gets WORSE")  # fmt: skip
        lines.append(f"- {t['reference']}, {t['payload_kg']:g} kg: {verdict} (last/first = {ratio}); steady-state "
                     f"error {'falls' if t['ss_improved'] else 'does not fall'} "
                     f"({max(t['ss_error_rad_per_trial'][0]):.3g} → {max(t['ss_error_rad_per_trial'][-1]):.3g} rad)")
    return "\n".join(lines) + "\n"


def run(out: Path, quick: bool = False) -> dict[str, Any]:
    """Run the seed-003 comparison and the repeated-trial learning, write ``report.md``,
    ``paper003.csv``, ``paper003_trials.csv``, figures and rule tables into ``out``; return every
    figure with units. ``quick``: payloads 0 and 4 kg, 3 trials at 4 kg on step and ramp (< 60 s)."""
    if not isinstance(out, str | Path):
        raise TypeError(f"out must be a pathlib.Path or str (output folder), got {type(out).__name__}")
    if not isinstance(quick, bool):
        raise TypeError(f"quick must be True or False, got {quick!r}")
    if quick:
        return _run(Path(out), True, **QUICK)  # type: ignore[arg-type]
    return _run(Path(out), False, PAYLOADS_KG, N_TRIALS, TRIAL_PAYLOADS_KG, REFERENCES)

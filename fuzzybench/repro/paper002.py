"""Seed 002 reproduction: Lyapunov fuzzy PD vs PD on the 2-link arm (Tables 3–8, Figs. 5–22).

Setting (seed 002 section 6, as registered in ``Planar2Track-v0``): three references
(``parabolic_blend`` eqs. (20)–(22), ``cubic`` eq. (23), ``sinusoid`` eqs. (24)–(25)) × payload
0 / 0.205 kg at the tip, initial error (10°, −10°) at rest, 1 ms control period, ±10 V motor
voltage. Controllers: ``baselines.PD`` with the seed's gains (K_p = 40, 30 V/rad, K_d = 0.01,
0.005 V·s/rad; eq. (19), not retuned) and ``agents.LyapunovFuzzyPD`` (eq. (11), closed form,
a_u = 5 V, a_ep = (10, 9) 1/rad, a_ev = (0.05, 0.045) s/rad); the rule form (Table 2) is run on one
setting and must give the same numbers.

Measures per joint, after t0 = 2 s as in the seed (``env.unwrapped.metric_t0``):

* ``paper002_norm_j*`` — √Σ e(j)² over the 1 ms samples (eq. (17), SPEC's definition) [rad];
* ``rms_j*`` — √(mean e²) [rad]; ``max_error_j*`` — max |e| (eq. (18)) [rad];
* ``settling_time_j*`` — the decay of the *initial error*: the same controller is also run from
  zero initial error, and the settling time (:func:`fuzzy_envs.metrics.settling_time`, tolerance
  :data:`SETTLE_TOL_DEG` = 0.5°) is taken on the difference of the two error histories, which is
  the transient caused by the (10°, −10°) start alone [s]. The raw error cannot be used for this:
  the tracking lag while the reference moves (max |e| after 2 s of PD and Fuzzy: 0.022–0.101 rad,
  i.e. 1.3–5.8°, in the full run) exceeds any sensible tolerance,
  so on the raw error (``settling_time_raw_j*``, same 0.5°) the arm only "settles" after the
  reference stops at 10 s (parabolic/cubic) or never (sinusoid, reported as None). Tolerances
  0.25° and 1° are reported as a sensitivity check (``settling_time_0.25deg_j*``, ``_1deg_j*``);
* ``peak_input_j*`` — max |u| [V] (the seed's argument for the bounded fuzzy law).

A diagnostic controller not in the seed, ``PD_fuzzy_gains`` (:func:`pd_with_fuzzy_gains`), is a
linear PD with the fuzzy law's slope at zero error; it shows how much of the fuzzy PD's advantage
comes from its larger small-signal gains rather than from its shape. The seed's PD is never retuned.

The seed's "norm" values are smaller than its max errors (e.g. Table 3, PD joint 1: 0.0170 vs
0.0281 rad), so they cannot be the literal eq. (17) over 8000 samples (that is ≥ max error); they
behave like an RMS. We therefore report our √Σe² *and* our RMS beside the paper's number, and
compare the fuzzy/PD **ratio**, which is the same for √Σe² and RMS (equal sample counts) and
independent of the norm's scaling.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pandas as pd

import fuzzy_envs  # noqa: F401  (registers the env ids)
from agents.lyapunov_pd import LyapunovFuzzyPD
from baselines.joint_control import PD
from fuzzy_envs import metrics
from fuzzy_envs.evaluation import Trajectory, rollout, write_csv_atomic
from fuzzy_envs.io import write_text_atomic
from fuzzy_envs.plotting import plot_phase, plot_tracking
from fuzzybench.repro.common import markdown_table

ENV_ID = "Planar2Track-v0"
TRAJECTORIES = ("parabolic_blend", "cubic", "sinusoid")
PAYLOADS_KG = (0.0, 0.205)
#: Tolerance of the initial-error settling time [deg]; the others are a sensitivity check.
SETTLE_TOL_DEG = 0.5
SETTLE_TOLS_EXTRA_DEG = (0.25, 1.0)
#: Episode length of the quick mode [s] (the paper runs 10 s and 20 s).
QUICK_DURATION_S = 4.0
SEED = 0

# fmt: off
#: Seed-002 Tables 3–8: (table, PD cells, Fuzzy cells), cells = (norm_j1, max_j1, norm_j2, max_j2)
#: [rad]; None = unreadable in the OCR.
PAPER_TABLES: dict[tuple[str, float], tuple[int, tuple[float | None, ...], tuple[float | None, ...]]] = {
    ("parabolic_blend", 0.0): (3, (0.0170, 0.0281, 0.0269, 0.0435), (0.0124, 0.0220, 0.0166, 0.0364)),
    ("cubic", 0.0): (4, (0.0170, 0.0279, 0.0272, 0.0500), (0.0123, 0.0266, 0.0156, 0.0373)),
    ("sinusoid", 0.0): (5, (None, None, None, None), (None, None, None, None)),
    ("parabolic_blend", 0.205): (6, (0.0166, 0.0327, 0.0265, 0.0496), (0.0121, 0.0246, 0.0152, 0.0385)),
    ("cubic", 0.205): (7, (0.0158, 0.0276, 0.0254, 0.0396), (0.0121, 0.0277, 0.0161, 0.0373)),
    ("sinusoid", 0.205): (8, (0.0226, 0.0311, 0.0416, 0.0447), (0.0171, 0.0303, 0.0308, 0.0460)),
}
# fmt: on
#: Table 5's OCR keeps three digits of each cell ("PC 0.023¢ 0.030: 0.040: 0.050¢", "Fuzzy 0.018:
#: 0.029¢ 0.033¢ 0.047("); the fourth is lost. Used only to bound the paper's ratio.
TABLE5_PREFIXES = {"PD": ("0.023", "0.030", "0.040", "0.050"), "Fuzzy": ("0.018", "0.029", "0.033", "0.047")}
#: Seed-002 figures per trajectory: (PD tracking, phase, errors), (FLC tracking, phase, errors).
PAPER_FIGURES = {"parabolic_blend": ((5, 6, 7), (8, 9, 10)), "cubic": ((11, 12, 13), (14, 15, 16)),
                 "sinusoid": ((17, 18, 19), (20, 21, 22))}  # fmt: skip
UNITS = {"paper002_norm": "rad", "rms": "rad", "max_error": "rad", "settling_time": "s", "peak_input": "V",
         "ratio": "1", "payload_kg": "kg", "duration": "s", "metric_t0": "s"}  # fmt: skip
Factory = Callable[[gym.Env], Any]


def pd_with_fuzzy_gains(env: gym.Env) -> PD:
    """Diagnostic, not in the seed: a linear PD with the fuzzy PD's small-signal gains,
    K_p = a_u a_ep = (50, 45) V/rad and K_d = a_u a_ev = (0.25, 0.225) V·s/rad (the slope of eq. (11)
    at zero error). It separates the effect of the fuzzy law's *shape* (bounded, tanh) from that of
    its larger gains compared with the seed's PD (40, 30 V/rad; 0.01, 0.005 V·s/rad)."""
    fz = LyapunovFuzzyPD.from_env(env)
    return PD.from_env(env, kp=fz.a_u * fz.a_ep, kd=fz.a_u * fz.a_ev)


#: The seed's two controllers, then the diagnostic (plotted: the first two).
CONTROLLERS: dict[str, Factory] = {
    "PD": PD.from_env,
    "Fuzzy": LyapunovFuzzyPD.from_env,
    "PD_fuzzy_gains": pd_with_fuzzy_gains,
}


@dataclass(frozen=True)
class Setting:
    """One experiment of the seed: a reference and a payload [kg]."""

    trajectory: str
    payload_kg: float

    @property
    def name(self) -> str:
        return f"{self.trajectory}_payload{self.payload_kg:g}kg"

    @property
    def paper(self) -> dict[str, Any]:
        table, pd_cells, fz_cells = PAPER_TABLES[(self.trajectory, self.payload_kg)]
        return {"table": table, "PD": pd_cells, "Fuzzy": fz_cells}


def _none_if_nan(x: float) -> float | None:
    return None if not math.isfinite(x) else float(x)


def _run_pair(factory: Factory, setting: Setting, duration: float | None) -> tuple[Trajectory, Trajectory, float]:
    """The episode from the default (10°, −10°) start, the one from zero initial error, and t0 [s]."""
    kw: dict[str, Any] = {"trajectory": setting.trajectory, "payload_kg": setting.payload_kg}
    if duration is not None:
        kw["duration"] = duration
    trajs, t0 = [], 2.0
    for extra in ({}, {"initial_error": 0.0}):
        env = gym.make(ENV_ID, **kw, **extra)
        try:
            t0 = float(env.unwrapped.metric_t0)
            traj = rollout(factory(env), env, SEED)
        finally:
            env.close()
        if traj.failure is not None:
            raise RuntimeError(f"{setting.name}: episode failed ({traj.failure})")
        trajs.append(traj)
    return trajs[0], trajs[1], t0


def episode_figures(traj: Trajectory, traj_zero: Trajectory, t0: float) -> dict[str, float | None]:
    """The seed-002 figures of one controller on one setting, flat ``{name_j<i>: value}``.

    ``traj`` starts from the initial error, ``traj_zero`` from none (same reference and plant);
    their error difference is the effect of the initial error, whose settling time is reported
    (for the nonlinear fuzzy law it also contains the interaction with the tracking error).
    """
    t, e = traj.t, traj.error
    transient = e - traj_zero.error
    per_joint = {
        "paper002_norm": metrics.paper002_norm(t, e, t0),
        "rms": metrics.rms_error(t, e, t0),
        "max_error": metrics.max_abs_error(t, e, t0),
        "settling_time": metrics.settling_time(t, transient, math.radians(SETTLE_TOL_DEG)),
        **{
            f"settling_time_{tol:g}deg": metrics.settling_time(t, transient, math.radians(tol))
            for tol in SETTLE_TOLS_EXTRA_DEG
        },
        "settling_time_raw": metrics.settling_time(t, e, math.radians(SETTLE_TOL_DEG)),
        "peak_input": metrics.peak_input(traj.applied),
    }
    return {f"{k}_j{j + 1}": _none_if_nan(float(v)) for k, vs in per_joint.items() for j, v in enumerate(vs)}


def _ratio(a: float | None, b: float | None) -> float | None:
    return None if a is None or b is None or b == 0 else a / b


def _table5_ratio_bounds(col: int) -> list[float]:
    """Interval of the paper's Fuzzy/PD ratio in Table 5 allowed by the three readable digits."""
    f_lo, p_lo = float(TABLE5_PREFIXES["Fuzzy"][col]), float(TABLE5_PREFIXES["PD"][col])
    return [f_lo / (p_lo + 1e-3), (f_lo + 1e-3) / p_lo]


def _faster(fz: float | None, pd_: float | None) -> bool:
    """Fuzzy settles earlier than PD (a controller that never settles, None, is slowest)."""
    return fz is not None and (pd_ is None or fz < pd_)


def _lower(fz: float | None, pd_: float | None) -> bool:
    return fz is not None and pd_ is not None and fz < pd_


def _ratios(setting: Setting, ours: dict[str, dict[str, float | None]]) -> dict[str, Any]:
    """Fuzzy/PD ratios (ours, paper's), the claims on this setting, and the diagnostic's ratios."""
    pd_, fz, eq = ours["PD"], ours["Fuzzy"], ours.get("PD_fuzzy_gains")
    paper = setting.paper
    row: dict[str, Any] = {
        "table": paper["table"],
        "trajectory": setting.trajectory,
        "payload_kg": setting.payload_kg,
    }
    for j, (ncol, mcol) in enumerate(((0, 1), (2, 3)), start=1):
        row[f"norm_ratio_j{j}"] = _ratio(fz[f"paper002_norm_j{j}"], pd_[f"paper002_norm_j{j}"])
        row[f"paper_norm_ratio_j{j}"] = _ratio(paper["Fuzzy"][ncol], paper["PD"][ncol])
        if paper["table"] == 5:
            row[f"paper_norm_ratio_bounds_j{j}"] = _table5_ratio_bounds(ncol)
        row[f"max_ratio_j{j}"] = _ratio(fz[f"max_error_j{j}"], pd_[f"max_error_j{j}"])
        row[f"paper_max_ratio_j{j}"] = _ratio(paper["Fuzzy"][mcol], paper["PD"][mcol])
    row["norm_lower_both"] = all(_lower(fz[f"paper002_norm_j{j}"], pd_[f"paper002_norm_j{j}"]) for j in (1, 2))
    row["settles_faster_both"] = all(_faster(fz[f"settling_time_j{j}"], pd_[f"settling_time_j{j}"]) for j in (1, 2))
    for tol in SETTLE_TOLS_EXTRA_DEG:
        key = f"settling_time_{tol:g}deg"
        row[f"settles_faster_both_{tol:g}deg"] = all(_faster(fz[f"{key}_j{j}"], pd_[f"{key}_j{j}"]) for j in (1, 2))
    for j in (1, 2) if eq is not None else ():
        row[f"fuzzy_vs_pd_fuzzy_gains_norm_ratio_j{j}"] = _ratio(fz[f"paper002_norm_j{j}"], eq[f"paper002_norm_j{j}"])
        row[f"fuzzy_vs_pd_fuzzy_gains_peak_input_ratio_j{j}"] = _ratio(fz[f"peak_input_j{j}"], eq[f"peak_input_j{j}"])
    return row


def _paper_ratio_range() -> list[float]:
    """Smallest and largest Fuzzy/PD norm ratio over the readable cells of Tables 3–8."""
    pairs = [(f, p) for _, pd_c, fz_c in PAPER_TABLES.values() for f, p in zip(fz_c[::2], pd_c[::2], strict=True)]
    vals = [f / p for f, p in pairs if f is not None and p is not None]
    return [min(vals), max(vals)]


def _rules_check(setting: Setting, duration: float | None, closed: dict[str, float | None]) -> dict[str, Any]:
    """Run the rule form (Table 2) on ``setting`` and compare every figure with the closed form."""
    traj, traj0, t0 = _run_pair(lambda env: LyapunovFuzzyPD.from_env(env, form="rules"), setting, duration)
    rules = episode_figures(traj, traj0, t0)
    diffs = [abs(a - b) for k, a in rules.items() if a is not None and (b := closed[k]) is not None]
    return {"setting": setting.name, "rules": rules, "max_abs_difference": max(diffs) if diffs else 0.0,
            "same_missing_values": all((rules[k] is None) == (closed[k] is None) for k in rules)}  # fmt: skip


def _plots(out: Path, setting: Setting, curves: dict[str, Trajectory], dt: float) -> list[str]:
    (p_track, p_phase, p_err), (f_track, f_phase, f_err) = PAPER_FIGURES[setting.trajectory]
    tag = "" if setting.payload_kg == 0 else " (payload: no figure in the seed)"
    title = f"{setting.name}: desired vs actual, error, input — seed Figs. {p_track},{p_err} (PD) / "
    title += f"{f_track},{f_err} (FLC){tag}"
    track = plot_tracking(curves, out / f"{setting.name}_tracking.png", title=title, unit="[V]")
    title = f"{setting.name}: phase plots — seed Figs. {p_phase} (PD) / {f_phase} (FLC){tag}"
    phase = plot_phase(curves, out / f"{setting.name}_phase.png", dt, title=title)
    return [track.name, phase.name]


def _fmt(v: Any) -> Any:
    if v is None:
        return "–"
    if isinstance(v, bool):
        return "yes" if v else "NO"
    if isinstance(v, list):
        return "(" + ", ".join(f"{x:.3f}" for x in v) + ")"
    return v


def _table(rows: list[dict[str, Any]], cols: list[str]) -> str:
    return markdown_table([{c: _fmt(r.get(c)) for c in cols} for r in rows])


def _findings(rows: list[dict[str, Any]], ratios: list[dict[str, Any]]) -> str:
    """One paragraph computed from the tables: ratio range, slower-settling cases, payload effect."""
    ours = [r[f"norm_ratio_j{j}"] for r in ratios for j in (1, 2)]
    text = f"Our Fuzzy/PD norm ratio over all settings and joints: {min(ours):.3f}–{max(ours):.3f}."
    by = {(r["trajectory"], r["payload_kg"], r["controller"]): r for r in rows}
    slower = [
        f"{r['trajectory']} payload {r['payload_kg']:g} kg joint {j}: Fuzzy {fz[key]} s vs PD {pd_[key]} s"
        for r in ratios for j in (1, 2)
        if (key := f"settling_time_j{j}")
        and not _faster((fz := by[(r["trajectory"], r["payload_kg"], "Fuzzy")])[key],
                        (pd_ := by[(r["trajectory"], r["payload_kg"], "PD")])[key])
    ]  # fmt: skip
    text += " Fuzzy not faster to settle: " + ("; ".join(slower) if slower else "none") + "."
    pairs = [(by[(t, 0.0, c)], by[(t, p, c)]) for (t, p, c) in by if p > 0 and (t, 0.0, c) in by]
    if pairs:
        change = max(abs(b[f"paper002_norm_j{j}"] / a[f"paper002_norm_j{j}"] - 1) for a, b in pairs for j in (1, 2))
        text += f" The 0.205 kg payload changes any norm by at most {100 * change:.2f} %."
    return text + "\n\n"


def _report(res: dict[str, Any], duration: float | None) -> str:
    rows, ratios, rules = res["rows"], res["ratios"], res["rules_form_check"]
    seed_rows = [r for r in rows if r["controller"] in ("PD", "Fuzzy")]
    keys = ["table", "trajectory", "payload_kg", "controller"]
    metric = ("paper002_norm", "rms", "paper_norm", "max_error", "paper_max_error")
    main_cols = keys + [f"{m}_j{j}" for j in (1, 2) for m in metric]
    tols = ("", *(f"_{t:g}deg" for t in SETTLE_TOLS_EXTRA_DEG), "_raw")
    settle_cols = keys + [f"settling_time{s}_j{j}" for s in tols for j in (1, 2)] + ["peak_input_j1", "peak_input_j2"]
    ratio_cols = keys[:3] + [f"{p}{m}_ratio_j{j}" for m in ("norm", "max") for j in (1, 2) for p in ("", "paper_")]
    ratio_cols += ["norm_lower_both", "settles_faster_both"]
    ratio_cols += [f"settles_faster_both_{t:g}deg" for t in SETTLE_TOLS_EXTRA_DEG]
    diag_cols = keys[:3] + [f"fuzzy_vs_pd_fuzzy_gains_{m}_ratio_j{j}" for m in ("norm", "peak_input") for j in (1, 2)]
    n_norm, n_settle = sum(r["norm_lower_both"] for r in ratios), sum(r["settles_faster_both"] for r in ratios)
    if res["quick"]:
        mode = (f"**QUICK mode: episodes of {duration:g} s, payload 0 only — these are NOT the paper's "
                "settings (10 s / 20 s, both payloads); metrics still from t = 2 s.**\n\n")  # fmt: skip
    else:
        mode = "Full paper setting: 10 s (parabolic, cubic) and 20 s (sinusoid) episodes, both payloads.\n\n"
    t5 = [r for r in ratios if r["table"] == 5]
    t5_text = ""
    if t5:
        (a1, b1), (a2, b2) = t5[0]["paper_norm_ratio_bounds_j1"], t5[0]["paper_norm_ratio_bounds_j2"]
        t5_text = (
            f"Table 5's last digits are unreadable in the OCR (cells –); its three readable digits bound the "
            f"paper's norm ratio to ({a1:.3f}, {b1:.3f}) for joint 1 and ({a2:.3f}, {b2:.3f}) for joint 2.\n\n"
        )
    lo, hi = res["claims"]["paper_norm_ratio_range"]
    diag_text = "\n(Diagnostic PD_fuzzy_gains: full run only.)\n"
    if "fuzzy_vs_pd_fuzzy_gains_norm_ratio_j1" in ratios[0]:
        diag_text = (
            "\n## Diagnostic: linear PD with the fuzzy PD's small-signal gains (not in the seed)\n\n"
            "`PD_fuzzy_gains`: K_p = a_u·a_ep = (50, 45) V/rad, K_d = a_u·a_ev = (0.25, 0.225) V·s/rad. "
            "Ratios Fuzzy / PD_fuzzy_gains of the norm and of the peak input:\n\n" + _table(ratios, diag_cols)
        )
    return "".join([
        "# Seed 002 reproduction: Lyapunov fuzzy PD vs PD (Tables 3–8)\n\n", mode,
        f"Env `{ENV_ID}` (ideal plant, true velocities), seed {SEED}, initial error (10°, −10°) at rest. "
        "PD: K_p = (40, 30) V/rad, K_d = (0.01, 0.005) V·s/rad (the seed's, not retuned); Fuzzy: closed "
        "form eq. (11), a_u = 5 V, a_ep = (10, 9) 1/rad, a_ev = (0.05, 0.045) s/rad.\n\n",
        "## Tables 3–8 layout (errors after 2 s, rad)\n\n",
        "`paper002_norm` is √Σe² over the 1 ms samples (eq. (17) literally, SPEC's definition); `rms` is "
        "√mean e². The paper's `norm` is smaller than its own max error, so it cannot be the literal "
        "eq. (17) over 8000 samples; in magnitude it is comparable to our RMS. Compare the "
        "**ratios** (next table), which are the same for √Σe² and RMS.\n\n",
        _table(seed_rows, main_cols), "\n", t5_text,
        "## Fuzzy / PD ratios and the seed's claims\n\n",
        f"Paper's norm ratio over the readable tables: {lo:.3f}–{hi:.3f}. `norm_lower_both`: fuzzy √Σe² "
        f"below PD's on both joints. `settles_faster_both`: the fuzzy PD's initial-error transient settles (within "
        f"{SETTLE_TOL_DEG}°; also at the other tolerances) earlier than PD's on both joints.\n\n",
        _table(ratios, ratio_cols),
        f"\nNorm claim holds on {n_norm} of {len(ratios)} settings; faster settling (±{SETTLE_TOL_DEG}°) on "
        f"{n_settle} of {len(ratios)}. ", _findings(rows, ratios),
        "## Settling from the initial error (s) and peak input (V)\n\n",
        "`settling_time`: last time the initial-error transient (error minus the error of the same "
        f"controller started without initial error) leaves ±{SETTLE_TOL_DEG}° (suffix: other tolerance). "
        "`settling_time_raw`: the same on the raw error — dominated by the tracking lag while the reference "
        "moves (it settles only after the reference stops; – = never within the episode).\n\n",
        _table(rows, settle_cols),
        diag_text,
        f"\n## Rule form (Table 2) vs closed form (eq. (11)) on `{rules['setting']}`\n\n",
        f"Largest absolute difference over all figures: {rules['max_abs_difference']:.3g} "
        f"(same missing values: {rules['same_missing_values']}).\n\n",
        "## Plots (PD and Fuzzy)\n\n", "".join(f"- `{p}`\n" for p in res["files"] if p.endswith(".png")),
        "\nSeed figures: parabolic PD Figs. 5–7 / FLC 8–10, cubic 11–13 / 14–16, sinusoid 17–19 / 20–22 "
        "(tracking, phase, errors); the seed shows no payload figures.\n",
    ])  # fmt: skip


def run(out: Path, quick: bool = False) -> dict[str, Any]:
    """Run the seed-002 comparison, write ``report.md``, ``paper002.csv``, ``paper002_ratios.csv`` and
    the plots into ``out``, and return every figure (ours and the paper's) with units.

    ``quick``: 4 s episodes, payload 0 only, no diagnostic controller (< 60 s; not the paper's setting).
    """
    if not isinstance(out, str | Path):
        raise TypeError(f"out must be a pathlib.Path or str (output folder), got {type(out).__name__}")
    if not isinstance(quick, bool):
        raise TypeError(f"quick must be True or False, got {quick!r}")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    duration = QUICK_DURATION_S if quick else None
    settings = [Setting(tr, p) for p in ((0.0,) if quick else PAYLOADS_KG) for tr in TRAJECTORIES]
    # The diagnostic is skipped in quick mode to keep it well under a minute.
    controllers = {k: v for k, v in CONTROLLERS.items() if not quick or k in ("PD", "Fuzzy")}
    rows: list[dict[str, Any]] = []
    ratios: list[dict[str, Any]] = []
    plots: list[str] = []
    for setting in settings:
        ours: dict[str, dict[str, float | None]] = {}
        curves: dict[str, Trajectory] = {}
        paper = setting.paper
        for name, factory in controllers.items():
            traj, traj0, t0 = _run_pair(factory, setting, duration)
            ours[name] = episode_figures(traj, traj0, t0)
            if name in ("PD", "Fuzzy"):
                curves[name] = traj
            cells = paper.get(name, (None,) * 4)
            rows.append({
                "table": paper["table"], "trajectory": setting.trajectory, "payload_kg": setting.payload_kg,
                "controller": name, "metric_t0": t0, "duration": float(traj.t[-1]), **ours[name],
                **{f"paper_{m}_j{j}": cells[2 * (j - 1) + k] for j in (1, 2)
                   for k, m in enumerate(("norm", "max_error"))},
            })  # fmt: skip
        ratios.append(_ratios(setting, ours))
        plots += _plots(out, setting, curves, float(np.median(np.diff(curves["PD"].t))))
    first_fuzzy = next(r for r in rows if r["controller"] == "Fuzzy")
    rules = _rules_check(settings[0], duration, {k: first_fuzzy[k] for k in ours["Fuzzy"]})
    tag = lambda r: f"{r['trajectory']}_payload{r['payload_kg']:g}kg"  # noqa: E731
    res: dict[str, Any] = {
        "paper": "002", "env_id": ENV_ID, "quick": quick, "seed": SEED,
        "quick_note": f"quick: {QUICK_DURATION_S:g} s episodes without payload, not the paper's setting"
        if quick else None,
        "settle_tol_deg": SETTLE_TOL_DEG, "settle_tols_extra_deg": list(SETTLE_TOLS_EXTRA_DEG),
        "units": UNITS,
        "rows": rows, "ratios": ratios,
        "claims": {
            "norm_lower_both_joints": {tag(r): r["norm_lower_both"] for r in ratios},
            "settles_faster_both_joints": {tag(r): r["settles_faster_both"] for r in ratios},
            "paper_norm_ratio_range": _paper_ratio_range(),
        },
        "rules_form_check": rules, "paper_table5_ocr_prefixes": TABLE5_PREFIXES,
        "files": ["report.md", "paper002.csv", "paper002_ratios.csv", *plots],
    }  # fmt: skip
    write_csv_atomic(pd.DataFrame(rows), out / "paper002.csv")
    write_csv_atomic(pd.DataFrame(ratios), out / "paper002_ratios.csv")
    write_text_atomic(out / "report.md", _report(res, duration))
    return res

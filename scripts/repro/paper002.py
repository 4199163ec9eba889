"""Seed 002 reproduction: Lyapunov fuzzy PD vs PD on the 2-link arm (Tables 3–8, Figs. 5–22).

Setting (seed 002 section 6, as registered in ``Planar2Track-v0``): three references
(``parabolic_blend`` eqs. (20)–(22), ``cubic`` eq. (23), ``sinusoid`` eqs. (24)–(25)) × payload
0 / 0.205 kg at the tip, initial error (10°, −10°) at rest, 1 ms control period, ±10 V motor
voltage. Controllers: ``baselines.PD`` with the seed's gains (K_p = 40, 30 V/rad, K_d = 0.01,
0.005 V·s/rad; eq. (19), not retuned) and ``agents.LyapunovFuzzyPD`` (eq. (11), closed form,
a_u = 5 V, a_ep = (10, 9) 1/rad, a_ev = (0.05, 0.045) s/rad); the rule form (Table 2) is run on one
setting and must give the same numbers.

Measures per joint, after t0 = 2 s as in the seed (``env.unwrapped.metric_t0``):

* ``seed002_norm_j*`` — √Σ e(j)² over the 1 ms samples (eq. (17), SPEC's definition) [rad];
* ``rms_j*`` — √(mean e²) [rad]; ``max_error_j*`` — max |e| (eq. (18)) [rad];
* ``settling_time_j*`` — the decay of the *initial error*: the same controller is also run from
  zero initial error, and the settling time (:func:`fuzzy_envs.metrics.settling_time`, tolerance
  :data:`SETTLE_TOL_DEG` = 0.5°) is taken on the difference of the two error histories, which is
  the transient caused by the (10°, −10°) start alone [s]. The raw error cannot be used for this:
  the tracking lag while the reference moves (≈ 1.2–5.8° here) exceeds any sensible tolerance,
  so on the raw error (``settling_time_raw_j*``, same 0.5°) the arm only "settles" after the
  reference stops at 10 s (parabolic/cubic) or never (sinusoid, reported as None).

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
from fuzzy_envs.plotting import plot_phase, plot_tracking
from repro.common import markdown_table, write_text_atomic

ENV_ID = "Planar2Track-v0"
TRAJECTORIES = ("parabolic_blend", "cubic", "sinusoid")
PAYLOADS_KG = (0.0, 0.205)
#: Tolerance of the initial-error settling time [deg] (converted to rad where used).
SETTLE_TOL_DEG = 0.5
#: Episode length of the quick mode [s] (the paper runs 10 s and 20 s).
QUICK_DURATION_S = 4.0
SEED = 0

#: Seed-002 Tables 3–8 as (norm_j1, max_j1, norm_j2, max_j2) [rad]; None = unreadable in the OCR.
PAPER_TABLES: dict[tuple[str, float], dict[str, Any]] = {
    ("parabolic_blend", 0.0): {
        "table": 3,
        "PD": (0.0170, 0.0281, 0.0269, 0.0435),
        "Fuzzy": (0.0124, 0.0220, 0.0166, 0.0364),
    },
    ("cubic", 0.0): {
        "table": 4,
        "PD": (0.0170, 0.0279, 0.0272, 0.0500),
        "Fuzzy": (0.0123, 0.0266, 0.0156, 0.0373),
    },
    ("sinusoid", 0.0): {"table": 5, "PD": (None, None, None, None), "Fuzzy": (None, None, None, None)},
    ("parabolic_blend", 0.205): {
        "table": 6,
        "PD": (0.0166, 0.0327, 0.0265, 0.0496),
        "Fuzzy": (0.0121, 0.0246, 0.0152, 0.0385),
    },
    ("cubic", 0.205): {
        "table": 7,
        "PD": (0.0158, 0.0276, 0.0254, 0.0396),
        "Fuzzy": (0.0121, 0.0277, 0.0161, 0.0373),
    },
    ("sinusoid", 0.205): {
        "table": 8,
        "PD": (0.0226, 0.0311, 0.0416, 0.0447),
        "Fuzzy": (0.0171, 0.0303, 0.0308, 0.0460),
    },
}
#: Table 5's OCR keeps three digits of each cell ("PC 0.023¢ 0.030: 0.040: 0.050¢", "Fuzzy 0.018:
#: 0.029¢ 0.033¢ 0.047("); the fourth is lost. Used only to bound the paper's ratio.
TABLE5_PREFIXES = {"PD": ("0.023", "0.030", "0.040", "0.050"), "Fuzzy": ("0.018", "0.029", "0.033", "0.047")}
#: Seed-002 figure numbers per trajectory: (PD tracking, phase, errors), (FLC tracking, phase, errors).
PAPER_FIGURES = {
    "parabolic_blend": ((5, 6, 7), (8, 9, 10)),
    "cubic": ((11, 12, 13), (14, 15, 16)),
    "sinusoid": ((17, 18, 19), (20, 21, 22)),
}

Factory = Callable[[gym.Env], Any]
CONTROLLERS: dict[str, Factory] = {"PD": PD.from_env, "Fuzzy": LyapunovFuzzyPD.from_env}
UNITS = {
    "seed002_norm": "rad",
    "rms": "rad",
    "max_error": "rad",
    "settling_time": "s",
    "settling_time_raw": "s",
    "ratio": "1",
    "payload_kg": "kg",
    "duration": "s",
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
    def table(self) -> int:
        return int(PAPER_TABLES[(self.trajectory, self.payload_kg)]["table"])


def _none_if_nan(x: float) -> float | None:
    return None if not math.isfinite(x) else float(x)


def _run_pair(
    factory: Factory, setting: Setting, duration: float | None
) -> tuple[Trajectory, Trajectory, float]:
    """The episode from the default (10°, −10°) start and the one from zero initial error; also t0."""
    kw: dict[str, Any] = {"trajectory": setting.trajectory, "payload_kg": setting.payload_kg}
    if duration is not None:
        kw["duration"] = duration
    trajs = []
    t0 = 2.0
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
    their error difference is the initial-error transient whose settling time is reported.
    """
    t, e = traj.t, traj.error
    tol = math.radians(SETTLE_TOL_DEG)
    per_joint = {
        "seed002_norm": metrics.seed002_norm(t, e, t0),
        "rms": metrics.rms_error(t, e, t0),
        "max_error": metrics.max_abs_error(t, e, t0),
        "settling_time": metrics.settling_time(t, e - traj_zero.error, tol),
        "settling_time_raw": metrics.settling_time(t, e, tol),
    }
    return {
        f"{k}_j{j + 1}": _none_if_nan(float(v)) for k, vals in per_joint.items() for j, v in enumerate(vals)
    }


def _paper_cells(setting: Setting, controller: str) -> dict[str, float | None]:
    n1, m1, n2, m2 = PAPER_TABLES[(setting.trajectory, setting.payload_kg)][controller]
    return {"paper_norm_j1": n1, "paper_max_error_j1": m1, "paper_norm_j2": n2, "paper_max_error_j2": m2}


def _ratio(a: float | None, b: float | None) -> float | None:
    return None if a is None or b is None or b == 0 else a / b


def _table5_ratio_bounds(col: int) -> tuple[float, float]:
    """Interval of the paper's Fuzzy/PD ratio in Table 5 allowed by the three readable digits."""
    f_lo, p_lo = float(TABLE5_PREFIXES["Fuzzy"][col]), float(TABLE5_PREFIXES["PD"][col])
    return f_lo / (p_lo + 1e-3), (f_lo + 1e-3) / p_lo


def _ratios(setting: Setting, ours: dict[str, dict[str, float | None]]) -> dict[str, Any]:
    """Fuzzy/PD ratios (ours, paper's) and whether the seed's claims hold on this setting."""
    pd_, fz = ours["PD"], ours["Fuzzy"]
    paper = PAPER_TABLES[(setting.trajectory, setting.payload_kg)]
    row: dict[str, Any] = {
        "table": setting.table,
        "trajectory": setting.trajectory,
        "payload_kg": setting.payload_kg,
    }
    for j, (ncol, mcol) in enumerate(((0, 1), (2, 3)), start=1):
        row[f"norm_ratio_j{j}"] = _ratio(fz[f"seed002_norm_j{j}"], pd_[f"seed002_norm_j{j}"])
        row[f"paper_norm_ratio_j{j}"] = _ratio(paper["Fuzzy"][ncol], paper["PD"][ncol])
        if setting.table == 5:
            row[f"paper_norm_ratio_bounds_j{j}"] = list(_table5_ratio_bounds(ncol))
        row[f"max_ratio_j{j}"] = _ratio(fz[f"max_error_j{j}"], pd_[f"max_error_j{j}"])
        row[f"paper_max_ratio_j{j}"] = _ratio(paper["Fuzzy"][mcol], paper["PD"][mcol])
    row["norm_lower_both"] = all(
        (fz[f"seed002_norm_j{j}"] or math.inf) < (pd_[f"seed002_norm_j{j}"] or math.inf) for j in (1, 2)
    )
    row["settles_faster_both"] = all(
        fz[f"settling_time_j{j}"] is not None
        and (pd_[f"settling_time_j{j}"] is None or fz[f"settling_time_j{j}"] < pd_[f"settling_time_j{j}"])
        for j in (1, 2)
    )
    for j in (1, 2):
        row[f"settling_PD_j{j}"] = pd_[f"settling_time_j{j}"]
        row[f"settling_Fuzzy_j{j}"] = fz[f"settling_time_j{j}"]
    return row


def _paper_ratio_range() -> list[float]:
    """Smallest and largest Fuzzy/PD norm ratio over the readable cells of Tables 3–8."""
    vals = [
        f / p
        for t in PAPER_TABLES.values()
        for f, p in zip(t["Fuzzy"][::2], t["PD"][::2], strict=True)
        if f is not None and p is not None
    ]
    return [min(vals), max(vals)]


def _rules_check(setting: Setting, duration: float | None, closed: dict[str, float | None]) -> dict[str, Any]:
    """Run the rule form (Table 2) on ``setting`` and compare every figure with the closed form."""
    traj, traj0, t0 = _run_pair(lambda env: LyapunovFuzzyPD.from_env(env, form="rules"), setting, duration)
    rules = episode_figures(traj, traj0, t0)
    diffs = [abs(a - b) for k, a in rules.items() if (a is not None) and (b := closed[k]) is not None]
    same_none = all((rules[k] is None) == (closed[k] is None) for k in rules)
    return {
        "setting": setting.name,
        "rules": rules,
        "max_abs_difference": max(diffs) if diffs else 0.0,
        "same_missing_values": same_none,
    }


def _plots(out: Path, setting: Setting, curves: dict[str, Trajectory], dt: float) -> list[str]:
    pd_figs, fz_figs = PAPER_FIGURES[setting.trajectory]
    tag = "" if setting.payload_kg == 0 else " (payload: no figure in the seed)"
    figs = f"seed Figs. {pd_figs[0]},{pd_figs[2]} (PD) / {fz_figs[0]},{fz_figs[2]} (FLC){tag}"
    track = plot_tracking(
        curves,
        out / f"{setting.name}_tracking.png",
        title=f"{setting.name}: desired vs actual, error, input — {figs}",
        unit="[V]",
    )
    phase = plot_phase(
        curves,
        out / f"{setting.name}_phase.png",
        dt,
        title=f"{setting.name}: phase plots — seed Figs. {pd_figs[1]} (PD) / {fz_figs[1]} (FLC)",
    )
    return [track.name, phase.name]


def _fmt(v: Any) -> Any:
    if v is None:
        return "–"
    if isinstance(v, bool):
        return "yes" if v else "NO"
    if isinstance(v, list):
        return "(" + ", ".join(f"{x:.3f}" for x in v) + ")"
    return v


def _report(
    rows: list[dict[str, Any]],
    ratios: list[dict[str, Any]],
    rules: dict[str, Any],
    quick: bool,
    duration: float | None,
    plots: list[str],
) -> str:
    main_cols = ["table", "trajectory", "payload_kg", "controller"]
    for j in (1, 2):
        main_cols += [
            f"seed002_norm_j{j}",
            f"rms_j{j}",
            f"paper_norm_j{j}",
            f"max_error_j{j}",
            f"paper_max_error_j{j}",
        ]
    settle_cols = [
        "table",
        "trajectory",
        "payload_kg",
        "controller",
        "settling_time_j1",
        "settling_time_j2",
        "settling_time_raw_j1",
        "settling_time_raw_j2",
    ]
    ratio_cols = [
        "table",
        "trajectory",
        "payload_kg",
        "norm_ratio_j1",
        "paper_norm_ratio_j1",
        "norm_ratio_j2",
        "paper_norm_ratio_j2",
        "max_ratio_j1",
        "paper_max_ratio_j1",
        "max_ratio_j2",
        "paper_max_ratio_j2",
        "norm_lower_both",
        "settles_faster_both",
    ]
    pick = lambda rs, cs: [{c: _fmt(r.get(c)) for c in cs} for r in rs]  # noqa: E731
    n_norm = sum(r["norm_lower_both"] for r in ratios)
    n_settle = sum(r["settles_faster_both"] for r in ratios)
    mode = (
        f"**QUICK mode: episodes of {duration:g} s, payload 0 only — these are NOT the paper's settings "
        "(10 s / 20 s, both payloads); metrics still from t = 2 s.**\n\n"
        if quick
        else "Full paper setting: 10 s (parabolic, cubic) and 20 s (sinusoid) episodes, both payloads.\n\n"
    )
    t5 = [r for r in ratios if r["table"] == 5]
    t5_text = ""
    if t5:
        b1, b2 = t5[0]["paper_norm_ratio_bounds_j1"], t5[0]["paper_norm_ratio_bounds_j2"]
        t5_text = (
            f"Table 5's last digits are unreadable in the OCR (cells None); its three readable digits bound "
            f"the paper's norm ratio to ({b1[0]:.3f}, {b1[1]:.3f}) for joint 1 and "
            f"({b2[0]:.3f}, {b2[1]:.3f}) "
            "for joint 2.\n\n"
        )
    return (
        "# Seed 002 reproduction: Lyapunov fuzzy PD vs PD (Tables 3–8)\n\n"
        + mode
        + f"Env `{ENV_ID}` (ideal plant, true velocities), seed {SEED}, initial error (10°, −10°). PD gains "
        "K_p = (40, 30) V/rad, K_d = (0.01, 0.005) V·s/rad (the seed's, not retuned); fuzzy PD closed form "
        "eq. (11), a_u = 5 V, a_ep = (10, 9) 1/rad, a_ev = (0.05, 0.045) s/rad.\n\n"
        "## Tables 3–8 layout (errors after 2 s, rad)\n\n"
        "`seed002_norm` is √Σe² over the 1 ms samples (eq. (17) literally, SPEC's definition); `rms` is "
        "√mean e². The paper's `norm` is smaller than its own max error, so it cannot be the literal "
        "eq. (17) "
        "over 8000 samples; in magnitude it is comparable to our RMS. Compare **ratios** (next table), which "
        "are the same for √Σe² and RMS.\n\n"
        + markdown_table(pick(rows, main_cols))
        + "\n"
        + t5_text
        + "## Fuzzy / PD ratios and the seed's claims\n\n"
        "`norm_lower_both`: fuzzy √Σe² below PD's on both joints. `settles_faster_both`: the fuzzy PD's "
        f"initial-error transient settles (within {SETTLE_TOL_DEG}°) earlier than PD's on both joints.\n\n"
        + markdown_table(pick(ratios, ratio_cols))
        + f"\nNorm claim holds on {n_norm} of {len(ratios)} settings; faster settling on {n_settle} of "
        f"{len(ratios)}.\n\n"
        "## Settling from the initial error (s)\n\n"
        "`settling_time`: last time the initial-error transient (error minus the error of the same "
        "controller "
        f"started without initial error) leaves ±{SETTLE_TOL_DEG}°. `settling_time_raw`: the same on the raw "
        "error — dominated by the tracking lag while the reference moves (it only settles after the "
        "reference "
        "stops; – = never within the episode).\n\n"
        + markdown_table(pick(rows, settle_cols))
        + f"\n## Rule form (Table 2) vs closed form (eq. (11)) on `{rules['setting']}`\n\n"
        f"Largest absolute difference over all figures above: {rules['max_abs_difference']:.3g} "
        f"(same missing values: {rules['same_missing_values']}).\n\n"
        "## Plots\n\n"
        + "".join(f"- `{p}`\n" for p in plots)
        + "\nSeed figure mapping: parabolic PD Figs. 5–7 / FLC 8–10, cubic 11–13 / 14–16, sinusoid 17–19 / "
        "20–22 (tracking, phase, errors); the seed shows no payload figures.\n"
    )


def run(out: Path, quick: bool = False) -> dict[str, Any]:
    """Run the seed-002 comparison, write ``report.md``, ``paper002.csv``, ``paper002_ratios.csv`` and
    the plots into ``out``, and return every figure (ours and the paper's) with units.

    ``quick``: 4 s episodes, payload 0 only (< 60 s; not the paper's setting).
    """
    if not isinstance(out, str | Path):
        raise TypeError(f"out must be a pathlib.Path or str (output folder), got {type(out).__name__}")
    if not isinstance(quick, bool):
        raise TypeError(f"quick must be True or False, got {quick!r}")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    duration = QUICK_DURATION_S if quick else None
    settings = [Setting(tr, p) for p in ((0.0,) if quick else PAYLOADS_KG) for tr in TRAJECTORIES]
    rows: list[dict[str, Any]] = []
    ratios: list[dict[str, Any]] = []
    plots: list[str] = []
    closed_first: dict[str, float | None] = {}
    dt = 1e-3
    for setting in settings:
        ours: dict[str, dict[str, float | None]] = {}
        curves: dict[str, Trajectory] = {}
        for name, factory in CONTROLLERS.items():
            traj, traj0, t0 = _run_pair(factory, setting, duration)
            dt = float(np.median(np.diff(traj.t)))
            ours[name] = episode_figures(traj, traj0, t0)
            curves[name] = traj
            rows.append(
                {
                    "table": setting.table,
                    "trajectory": setting.trajectory,
                    "payload_kg": setting.payload_kg,
                    "controller": name,
                    "metric_t0": t0,
                    "duration": float(traj.t[-1]),
                    **ours[name],
                    **_paper_cells(setting, name),
                }
            )
        if not closed_first:
            closed_first = ours["Fuzzy"]
        ratios.append(_ratios(setting, ours))
        plots += _plots(out, setting, curves, dt)
    rules = _rules_check(settings[0], duration, closed_first)
    write_csv_atomic(pd.DataFrame(rows), out / "paper002.csv")
    write_csv_atomic(pd.DataFrame(ratios), out / "paper002_ratios.csv")
    write_text_atomic(out / "report.md", _report(rows, ratios, rules, quick, duration, plots))
    return {
        "paper": "002",
        "env_id": ENV_ID,
        "quick": quick,
        "quick_note": "quick numbers are 4 s episodes without payload, not the paper's setting"
        if quick
        else None,
        "seed": SEED,
        "settle_tol_deg": SETTLE_TOL_DEG,
        "units": UNITS,
        "rows": rows,
        "ratios": ratios,
        "claims": {
            "norm_lower_both_joints": {
                r["trajectory"] + f"_payload{r['payload_kg']:g}kg": r["norm_lower_both"] for r in ratios
            },
            "settles_faster_both_joints": {
                r["trajectory"] + f"_payload{r['payload_kg']:g}kg": r["settles_faster_both"] for r in ratios
            },
            "paper_norm_ratio_range": _paper_ratio_range(),
        },
        "rules_form_check": rules,
        "paper_table5_ocr_prefixes": TABLE5_PREFIXES,
        "files": ["report.md", "paper002.csv", "paper002_ratios.csv", *plots],
    }

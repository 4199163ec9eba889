"""Seed 004 reproduction: adaptive fuzzy control (AFC) vs computed torque (CTC) on the CICESE arm.

Plant: ``DirectDrive2Track-v0`` with its default ``realism="paper"`` — encoder quantisation
(1 024 000 and 655 360 counts/rev), velocity by backward difference of the quantised positions at
the 2.5 ms control period, and Coulomb friction raised to a Stribeck static level 1.3 × f_c
(Stribeck velocity 0.05 rad/s) that no controller's model contains; physics at 0.5 ms. Reference:
eq. (4.1) with the SPEC's b, c, d (ω = 7.5, 1.75 rad/s), 10 s. Index: L2[q̃] of eq. (4.2) in degrees
from t0 = 0 (``fuzzy_envs.metrics.paper004_l2``; ``evaluate``'s ``l2_deg``, ``l2_deg_j1/j2``).

Controllers: ``baselines.ComputedTorque.from_env`` (the seed's exact model, K_p = 1500 s⁻²,
K_v = 77.5 s⁻¹) and ``agents.AdaptiveFuzzyCTC.from_env`` (no model parameter; same K_p, K_v).
Conditions: nominal; payload 0.5 kg and 2 kg at the tool (unknown to CTC's model; 2 kg needs more
than joint 2's 15 N·m on this trajectory, so both saturate); CTC given a 20 % link-mass error
(``with_link_scaling([1.2, 1.2])``; AFC is unchanged there, it uses no model); AFC with its
adaptation switched off (γ = 0) as an ablation; AFC with ``estimate="G"`` (the seed's theory
literally: fuzzy Ĝ ≈ M⁻¹ inverted for the control, law (3.24) with τ_j); in full mode a 60 s AFC
run for the boundedness of θ and a γ_f sensitivity sweep.
Fig. 4.4: F̂ and Ĝ⁻¹ along the nominal AFC run against F = −M⁻¹(Cq̇ + g + f) and G⁻¹ = M (the
seed's G = M⁻¹) of the seed's model, evaluated at the measured (q, q̇).
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pandas as pd

import fuzzy_envs  # noqa: F401  (registers the env ids)
from agents.adaptive_ctc import AdaptiveFuzzyCTC
from baselines.joint_control import ComputedTorque
from fuzzy_envs.evaluation import Trajectory, evaluate, write_csv_atomic
from fuzzy_envs.io import write_text_atomic
from fuzzy_envs.plotting import save_figure
from fuzzy_envs.robots import analytic_model
from fuzzybench.repro.common import markdown_table

ENV_ID = "DirectDrive2Track-v0"
SEED = 0
#: Seed-004 Table 5.1 / Fig. 5.1: L2[q̃] [deg].
PAPER_L2_DEG = {"CTC": 0.3421, "AFC": 0.4272}
#: Numbers legible in Fig. 5.2 (per-joint L2 [deg]); which bar each belongs to is not legible.
PAPER_FIG52_NUMBERS = (0.4361, 0.6497, 0.2480)
TORQUE_LIMITS = (150.0, 15.0)  # N·m, seed section 4.1
GOAL_AFC_L2_DEG = 0.5
MASS_ERROR_SCALE = 1.2
LONG_DURATION_S = 60.0
#: γ_f values [s⁻²] of the sensitivity rows (full mode; the default is 5000).
SWEEP_GAMMA_F = (500.0, 20000.0, 50000.0)
#: Episodes of the warm-start rows (θ kept across episodes; full mode).
WARM_EPISODES = 3
#: Plant ablations (full mode): the realism of the "paper" plant switched off in parts.
PLANT_VARIANTS: tuple[tuple[str, dict[str, Any]], ...] = (
    ("ideal plant: true state, seed friction only", {"realism": "ideal"}),
    ("paper sensing, no Stribeck excess", {"stribeck_ratio": 1.0}),
)
#: Seeds of the random-reference rows (full mode; the env's "random" trajectory family).
RANDOM_SEEDS = (0, 1, 2)
#: Conditions left out of the quick mode (it must take < 60 s).
QUICK_SKIP = ("payload 2 kg",)
#: (condition name, env kwargs, CTC model link scaling)
CONDITIONS: tuple[tuple[str, dict[str, Any], float], ...] = (
    ("nominal", {}, 1.0),
    ("payload 0.5 kg", {"payload_kg": 0.5}, 1.0),
    ("payload 2 kg", {"payload_kg": 2.0}, 1.0),
    ("CTC mass error +20 %", {}, MASS_ERROR_SCALE),
)


class Recorder:
    """Wraps a policy: keeps the observations and, for AFC, F̂, Ĝ⁻¹ and θ bounds per step."""

    def __init__(self, policy: Any) -> None:
        self.policy = policy
        self.obs: list[np.ndarray] = []
        self.f_hat: list[np.ndarray] = []
        self.ginv_hat: list[np.ndarray] = []
        self.theta: list[tuple[int, float, float, float]] = []  # (step, max|θ_f|, min eig, max eig)

    def reset(self) -> None:
        self.policy.reset()
        self.obs, self.f_hat, self.ginv_hat, self.theta = [], [], [], []

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[Any, Any]:
        out = self.policy.predict(observation, state, episode_start, deterministic)
        self.obs.append(np.array(observation, dtype=np.float64))
        if isinstance(self.policy, AdaptiveFuzzyCTC):
            p = self.policy
            self.f_hat.append(p.last_f_hat)
            self.ginv_hat.append(p.last_ginv_hat)
            if len(self.obs) % 40 == 1:  # every 0.1 s: max |θ_f| and the rule-matrix eigenvalue range
                a, b, d = p.theta_g[0], p.theta_g[1], p.theta_g[2]
                r = np.hypot(0.5 * (a - d), b)
                self.theta.append((len(self.obs), float(np.abs(p.theta_f).max()),
                                   float((0.5 * (a + d) - r).min()), float((0.5 * (a + d) + r).max())))
        return out


def _episode(
    name: str, policy: Any, env_kwargs: dict[str, Any]
) -> tuple[dict[str, Any], Trajectory, Recorder]:
    rec, trajs = Recorder(policy), list[Trajectory]()
    df = evaluate(rec, ENV_ID, [SEED], policy_name=name, trajectories=trajs, **env_kwargs)
    return df.iloc[0].to_dict(), trajs[0], rec


def _row(condition: str, controller: str, m: dict[str, Any]) -> dict[str, Any]:
    row: dict[str, Any] = {"condition": condition, "controller": controller}
    for k in ("l2_deg", "l2_deg_j1", "l2_deg_j2", "peak_input_j1", "peak_input_j2",
              "saturated_fraction_j1", "saturated_fraction_j2", "compute_mean_us", "compute_p99_us"):
        row[k] = float(m[k])
    row["paper_l2_deg"] = PAPER_L2_DEG.get(controller) if condition == "nominal" else None
    peaks = (m["peak_input_j1"], m["peak_input_j2"])
    row["within_torque_limits"] = bool(peaks[0] < TORQUE_LIMITS[0] and peaks[1] < TORQUE_LIMITS[1])
    return row


def true_functions(model: Any, q: np.ndarray, qd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """F = −M⁻¹(Cq̇ + g + f) [rad/s²] and G⁻¹ = M [kg·m²] of ``model`` at (q, q̇) ``(T, 2)``."""
    m = model.mass_matrix(q)
    rhs = model.coriolis(q, qd) + model.gravity(q) + model.friction(qd)
    return -np.linalg.solve(m, rhs[..., None])[..., 0], m


def _timing(observations: list[np.ndarray], env_like: Any) -> dict[str, float]:
    """Per-call cost of AFC.predict [µs], replaying the recorded observations in a tight loop."""
    pol = AdaptiveFuzzyCTC.from_env(env_like)
    clock, ts = time.perf_counter, np.empty(len(observations))
    obs32 = [o.astype(np.float32) for o in observations]
    for i, o in enumerate(obs32):
        t0 = clock()
        pol.predict(o)
        ts[i] = clock() - t0
    us = 1e6 * ts
    return {"mean": float(us.mean()), "median": float(np.median(us)), "p99": float(np.percentile(us, 99))}


def _plot_tracking(trajs: dict[str, Trajectory], path: Path) -> None:
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(3, len(trajs), figsize=(5.5 * len(trajs), 8), sharex=True, squeeze=False)
    for c, (name, tr) in enumerate(trajs.items()):
        for j in range(2):
            ax[0, c].plot(tr.t, np.degrees(tr.q_ref[:, j]), "k--", lw=0.8)
            ax[0, c].plot(tr.t, np.degrees(tr.q[:, j]), label=f"q{j + 1}")
            ax[1, c].plot(tr.t, np.degrees(tr.error[:, j]), label=f"q̃{j + 1}")
            ax[2, c].plot(tr.t, tr.applied[:, j], label=f"τ{j + 1}")
        ax[0, c].set_title(name)
        ax[0, c].set_ylabel("position [deg]")
        ax[1, c].set_ylabel("error [deg]")
        ax[2, c].set_ylabel("torque [N·m]")
        ax[2, c].set_xlabel("t [s]")
        for a in ax[:, c]:
            a.legend(loc="upper right", fontsize=7)
            a.grid(alpha=0.3)
    save_figure(fig, path)


def _plot_estimates(
    t: np.ndarray, est: list[np.ndarray], true: list[np.ndarray], names: list[str], path: Path
) -> None:
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(len(names), 1, figsize=(8, 2.0 * len(names)), sharex=True)
    for a, e, tr, n in zip(ax, est, true, names, strict=True):
        a.plot(t, tr, "k", lw=0.8, label="true (seed model)")
        a.plot(t, e, "C1", lw=0.9, label="fuzzy estimate")
        a.set_ylabel(n, fontsize=8)
        a.grid(alpha=0.3)
    ax[0].legend(fontsize=7)
    ax[-1].set_xlabel("t [s]")
    save_figure(fig, path)


def _plot_theta(theta: np.ndarray, dt: float, path: Path) -> None:
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    t = theta[:, 0] * dt
    ax[0].plot(t, theta[:, 1])
    ax[0].set_ylabel("max |θ_f| [rad/s²]")
    ax[1].plot(t, theta[:, 2], label="min eigenvalue")
    ax[1].plot(t, theta[:, 3], label="max eigenvalue")
    ax[1].set_ylabel("Ĝ⁻¹ rule matrices [kg·m²]")
    ax[1].set_xlabel("t [s]")
    ax[1].legend(fontsize=7)
    for a in ax:
        a.grid(alpha=0.3)
    save_figure(fig, path)


def run(out: Path, quick: bool = False) -> dict[str, Any]:
    """Run the seed-004 comparison, write ``report.md``, ``results.csv`` and plots into ``out``."""
    if not isinstance(out, Path):
        raise TypeError(f"out must be a pathlib.Path, got {type(out).__name__}")
    if not isinstance(quick, bool):
        raise TypeError(f"quick must be a bool, got {quick!r}")
    out.mkdir(parents=True, exist_ok=True)
    env = gym.make(ENV_ID)
    base: Any = env.unwrapped
    rows: list[dict[str, Any]] = []
    trajs: dict[str, Trajectory] = {}
    recs: dict[str, Recorder] = {}
    afc_nominal: dict[str, Any] | None = None
    for cond, kw, scale in CONDITIONS:
        if quick and cond in QUICK_SKIP:
            continue
        model = None if scale == 1.0 else analytic_model(base.base_spec.with_link_scaling([scale, scale]))
        m, tr, _ = _episode("CTC", ComputedTorque.from_env(env, model=model), kw)
        rows.append(_row(cond, "CTC", m))
        trajs[f"CTC {cond}"] = tr
        if scale != 1.0 and not kw and afc_nominal is not None:
            rows.append({**_row(cond, "AFC", afc_nominal), "note": "AFC uses no model: the nominal run"})
            continue
        m, tr, rec = _episode("AFC", AdaptiveFuzzyCTC.from_env(env), kw)
        rows.append(_row(cond, "AFC", m))
        trajs[f"AFC {cond}"], recs[cond] = tr, rec
        if cond == "nominal":
            afc_nominal = m
            m0, _, _ = _episode("AFC", AdaptiveFuzzyCTC.from_env(env, gamma_f=0.0, gamma_g=0.0), kw)
            rows.append(_row(cond, "AFC, adaptation off", m0))
            m0, _, _ = _episode("AFC", AdaptiveFuzzyCTC.from_env(env, estimate="G"), kw)
            rows.append(_row(cond, "AFC, seed law (3.24): G = M⁻¹ estimated", m0))
    assert afc_nominal is not None
    long_rec: Recorder | None = None
    if not quick:
        m, _, long_rec = _episode("AFC", AdaptiveFuzzyCTC.from_env(env), {"duration": LONG_DURATION_S})
        rows.append(_row(f"nominal, {LONG_DURATION_S:.0f} s", "AFC", m))
        warm = evaluate(AdaptiveFuzzyCTC.from_env(env, warm_start=True), ENV_ID, [SEED] * WARM_EPISODES)
        for i, m in enumerate(warm.to_dict("records")):
            rows.append(_row(f"nominal, warm start, episode {i + 1}", "AFC", m))
        for cond, kw in PLANT_VARIANTS:  # which part of the "paper" realism costs what
            for name, factory in (("CTC", ComputedTorque.from_env), ("AFC", AdaptiveFuzzyCTC.from_env)):
                m, _, _ = _episode(name, factory(env), kw)
                rows.append(_row(cond, name, m))
        for name, factory in (("CTC", ComputedTorque.from_env), ("AFC", AdaptiveFuzzyCTC.from_env)):
            df = evaluate(factory, ENV_ID, RANDOM_SEEDS, trajectory="random")
            agg = {**df.mean(numeric_only=True).to_dict(), **df.filter(like="peak_input").max().to_dict()}
            rows.append(_row(f"random q_d, seeds {list(RANDOM_SEEDS)} (mean L2, max peak)", name, agg))
        for g in SWEEP_GAMMA_F:  # sensitivity to the one gain that matters most (full mode only)
            m, _, _ = _episode("AFC", AdaptiveFuzzyCTC.from_env(env, gamma_f=g), {})
            rows.append(_row(f"nominal, gamma_f = {g:g}", "AFC", m))

    # --- Fig. 4.4: estimates vs the seed model's F and G⁻¹ along the nominal AFC run ----------------
    rec = recs["nominal"]
    obs = np.array(rec.obs)
    lay = base.obs_layout
    q, qd = obs[:, lay["q"]], obs[:, lay["qd"]]
    f_true, ginv_true = true_functions(base.nominal_model(), q, qd)
    f_hat, ginv_hat = np.array(rec.f_hat), np.array(rec.ginv_hat)
    t_obs = np.arange(len(obs)) * base.control_dt
    names = ["F1 [rad/s²]", "F2 [rad/s²]", "G⁻¹11 [kg·m²]", "G⁻¹12 [kg·m²]", "G⁻¹22 [kg·m²]"]
    est = [f_hat[:, 0], f_hat[:, 1], ginv_hat[:, 0, 0], ginv_hat[:, 0, 1], ginv_hat[:, 1, 1]]
    tru = [f_true[:, 0], f_true[:, 1], ginv_true[:, 0, 0], ginv_true[:, 0, 1], ginv_true[:, 1, 1]]
    estimates = {n.split(" ")[0]: {"rms_true": float(np.sqrt(np.mean(b**2))),
                                   "rms_estimate_error": float(np.sqrt(np.mean((a - b) ** 2)))}
                 for n, a, b in zip(names, est, tru, strict=True)}

    theta_src = long_rec if long_rec is not None else rec
    theta = np.array(theta_src.theta)
    bounded = {
        "duration_s": float(theta[-1, 0] * base.control_dt),
        "max_abs_theta_f": float(theta[:, 1].max()),
        "min_eig_ginv_rules": float(theta[:, 2].min()),
        "max_eig_ginv_rules": float(theta[:, 3].max()),
        "max_abs_theta_f_last_quarter_over_whole": float(
            theta[3 * len(theta) // 4 :, 1].max() / theta[:, 1].max()
        ),
    }
    timing = _timing(rec.obs, env)
    env.close()
    required = {}  # peak |τ| the plant's own model (with the payload) needs along q_d [N·m]
    for cond, kw, _ in CONDITIONS:
        if cond.startswith("payload") or cond == "nominal":
            e = gym.make(ENV_ID, **kw)
            u: Any = e.unwrapped
            t = np.arange(0.0, u.duration + 1e-9, u.control_dt)
            qr, qdr, qddr = u.reference(t)
            tau = u.nominal_model(include_payload=True).inverse_dynamics(qr, qdr, qddr)
            required[cond] = np.abs(tau).max(axis=0).tolist()
            e.close()

    files = ["results.csv", "report.md", "tracking_nominal.png", "tracking_payload.png",
             "estimates_fig44.png", "parameters.png"]
    write_csv_atomic(pd.DataFrame(rows), out / "results.csv")
    _plot_tracking({k: trajs[f"{k} nominal"] for k in ("CTC", "AFC")}, out / "tracking_nominal.png")
    payload = [f"{c} payload {p}" for p in ("0.5 kg", "2 kg") for c in ("CTC", "AFC")]
    _plot_tracking({k: trajs[k] for k in payload if k in trajs}, out / "tracking_payload.png")
    _plot_estimates(t_obs, est, tru, names, out / "estimates_fig44.png")
    _plot_theta(theta, base.control_dt, out / "parameters.png")

    by = {(r["condition"], r["controller"]): r for r in rows}
    afc, ctc = by[("nominal", "AFC")], by[("nominal", "CTC")]
    claims = {
        "afc_l2_le_0p5_deg": afc["l2_deg"] <= GOAL_AFC_L2_DEG,
        "both_track_nominal": afc["l2_deg"] < 1.0 and ctc["l2_deg"] < 1.0,
        "torques_within_limits_nominal": afc["within_torque_limits"] and ctc["within_torque_limits"],
        "paper_order_ctc_below_afc": ctc["l2_deg"] < afc["l2_deg"],
        "adaptation_improves_afc": afc["l2_deg"] < by[("nominal", "AFC, adaptation off")]["l2_deg"],
        "afc_beats_ctc_payload_0p5": by[("payload 0.5 kg", "AFC")]["l2_deg"]
        < by[("payload 0.5 kg", "CTC")]["l2_deg"],
        "afc_beats_ctc_mass_error": afc["l2_deg"] < by[("CTC mass error +20 %", "CTC")]["l2_deg"],
        "parameters_bounded": bool(np.isfinite(theta[:, 1:]).all() and theta[:, 2].min() > 0),
        "predict_le_50us_median": timing["median"] <= 50.0,
    }
    plant = {
        "realism": base.realism,
        "encoder_counts_per_rev": [round(2 * np.pi / r) for r in base.sensor_config.encoder_resolution],
        "velocity_estimate": base.sensor_config.velocity_estimate,
        "stribeck_ratio": base.stribeck_ratio,
        "control_dt_s": base.control_dt,
        "physics_dt_s": base.physics_dt,
    }
    result = {
        "paper": "004",
        "quick": quick,
        "quick_note": "quick: no 2 kg payload, no 60 s run (boundedness from the 10 s nominal run)"
        if quick
        else "full run",
        "units": {"l2_deg": "deg", "peak_input": "N·m", "saturated_fraction": "1", "compute": "µs",
                  "F": "rad/s²", "G_inv": "kg·m²"},
        "plant": plant,
        "paper_values": {"l2_deg": PAPER_L2_DEG, "fig52_legible_numbers_deg": list(PAPER_FIG52_NUMBERS),
                         "torque_limits_Nm": list(TORQUE_LIMITS)},
        "rows": rows,
        "claims": claims,
        "estimates_fig44": estimates,
        "boundedness": bounded,
        "required_peak_torque_Nm": required,
        "afc_predict_timing_us": timing,
        "files": files,
    }
    _report(out, result)
    return result


DEVIATIONS = """\
- Gains, ε, γ's, initial θ and bounds are not in the seed; they are `AdaptiveFuzzyCTC`'s documented
  defaults (K_p, K_v equal to the CTC preset; γ_f from the damping of the linearised loop).
- The default G law estimates G⁻¹ = M directly (seed section 4.2, SPEC) with the regressor w (the
  commanded acceleration) and a + sign; the printed (3.24) is for estimating G = M⁻¹ with τ_j and a −
  sign. The literal form is the row "seed law (3.24)" (`estimate="G"`).
- A projection (|θ_f| ≤ f_bound, eigenvalues of every Ĝ⁻¹ rule matrix in [λ_min, λ_max]) and a frozen
  update while the torque saturates are added; the seed has neither.
- The plant is simulated: its only effects beyond the seed model are quantised encoders, differenced
  velocity and a Stribeck excess (the "paper" realism of the env). The real arm's CTC error (0.3421°)
  is therefore not expected to be matched; see the plant-ablation rows of the full run.
- b, c, d of eq. (4.1) are the SPEC's (the seed omits them), so the trajectory is not the paper's.
"""


def _report(out: Path, res: dict[str, Any]) -> None:
    cols = ["condition", "controller", "l2_deg", "l2_deg_j1", "l2_deg_j2", "paper_l2_deg", "peak_input_j1",
            "peak_input_j2", "saturated_fraction_j2", "within_torque_limits"]
    table = markdown_table([{c: r.get(c) for c in cols} for r in res["rows"]])
    est = markdown_table([{"function": k, **v} for k, v in res["estimates_fig44"].items()])
    lines = [
        "# Seed 004 — adaptive fuzzy control vs computed torque (CICESE direct-drive arm)",
        "",
        "QUICK mode (shortened)." if res["quick"] else "Full run.",
        "",
        f"Plant: `{ENV_ID}`, {res['plant']}.",
        "",
        "L2[q̃] (eq. 4.2) in degrees, peak |τ| in N·m (limits 150 / 15 N·m). Paper (Table 5.1): "
        f"CTC {PAPER_L2_DEG['CTC']}°, AFC {PAPER_L2_DEG['AFC']}°. Fig. 5.2's per-joint bars carry the "
        "numbers "
        f"{', '.join(map(str, PAPER_FIG52_NUMBERS))}, but which bar is which is not legible in the seed text "
        "(two of them exceed the AFC total, so they cannot be eq. 4.2 per joint); not used as targets.",
        "",
        table,
        "## Deviations from the seed",
        "",
        DEVIATIONS,
        "",
        "## Claims",
        "",
        "\n".join(f"- {k}: **{v}**" for k, v in res["claims"].items()),
        "",
        "## Fig. 4.4 — estimates along the nominal AFC run vs the seed model (at the measured state)",
        "",
        est,
        "The seed notes the estimates need not follow the true functions; F̂ absorbs friction and all of "
        "what the (q1, q2) partition cannot represent.",
        "",
        f"Peak |τ| the plant's model (with the payload) needs along q_d [N·m]: {res['required_peak_torque_Nm']}"
        " — above 15 N·m on joint 2 no controller can track.",
        "",
        f"Boundedness of θ: {res['boundedness']}",
        "",
        f"AFC predict cost (tight loop over the recorded observations): {res['afc_predict_timing_us']} µs.",
        "",
    ]
    write_text_atomic(out / "report.md", "\n".join(lines))

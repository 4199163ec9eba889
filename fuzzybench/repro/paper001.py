"""Seed 001 — fuzzy inverse dynamic modelling of the wire-actuated digging manipulator.

``run(out, quick)``: collects excitation data on ``WireDiggerTrack-v0`` (harmonic + random
multisines under the nominal-model controller, encoder-quantised positions), identifies the fuzzy
inverse dynamics of the five actuators with :class:`agents.fuzzy_id.FuzzyInverseDynamics`
(the seed's pipeline: Butterworth 35 Hz + central differences, FCM + S_c, π-index main inputs,
trapezoids, weighted rules with gradient-descent weights) — once as in the seed (the whole
inverse dynamics) and once as a residual on the analytic nominal model (eq. 4) — validates both
on a *different* trajectory (NRMSE per actuator, Fig. 6 overlays), plots S_c vs c (Fig. 3) and
PI vs m (Fig. 4), lists the main inputs (Tables 1–2), compares the fuzzy model-based controller
with feedback alone, the nominal model and computed torque on tracking and digging (incl. the
share of the input supplied by the model), and shows the residual model on two other arms.
The seed reports no numbers for any of these; its claims are qualitative (see the report).
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import fuzzy_envs  # noqa: F401  (registers the envs)
from agents.fuzzy_id import FitSettings, FuzzyInverseDynamics, nrmse
from agents.fuzzy_id.controller import ActuatorNominalModel, FuzzyModelBasedController
from agents.fuzzy_id.miso import candidate_names
from baselines.joint_control import ComputedTorque
from fuzzy_envs import metrics
from fuzzy_envs.evaluation import write_csv_atomic
from fuzzy_envs.io import write_text_atomic
from fuzzy_envs.plotting import save_figure
from fuzzybench.id_data import CollectArgs, collect, prepare, prepare_segment, run_segment, save_npz_atomic
from fuzzybench.repro.common import markdown_table

ACTUATORS = ("joint 1", "joint 2", "wire 1", "wire 2", "wire 3")
NRMSE_GOAL = 0.15


def _rms(e: np.ndarray) -> np.ndarray:
    """RMS per column over every sample (:func:`fuzzy_envs.metrics.rms_error`, no time window)."""
    return metrics.rms_error(np.zeros(len(e)), e)


def _fit_settings(quick: bool) -> FitSettings:
    if quick:
        return FitSettings(m_grid=(1.5, 2.0), n_epochs=400, cluster_range=(2, 10), max_inputs=5)
    return FitSettings(m_grid=(1.5, 1.7, 2.0, 2.5), n_epochs=2000, cluster_range=(2, 15), max_inputs=5)


def _rollout(env: gym.Env, ctrl: FuzzyModelBasedController, seed: int) -> dict[str, Any]:
    """One episode; joint errors, actuator inputs, tensions and the model's share of the input."""
    obs, _ = env.reset(seed=seed)
    ctrl.reset()
    err, u, tension, t_compute = [], [], [], []
    info: dict[str, Any] = {}
    while True:
        t0 = time.perf_counter()
        action, _ = ctrl.predict(obs)
        t_compute.append(time.perf_counter() - t0)
        obs, _, term, trunc, info = env.step(action)
        if "failure" in info:
            break
        err.append(info["error"])
        u.append(info["applied_input"])
        tension.append(info["tension"])
        if term or trunc:
            break
    e, tn = np.asarray(err), np.asarray(tension)
    dt = env.unwrapped.control_dt
    row: dict[str, Any] = {
        "failed": "failure" in info,
        "rms_error_rad": _rms(e).tolist(),
        "max_error_rad": np.max(np.abs(e), axis=0).tolist(),
        "min_tension_N": tn.min(axis=0).tolist(),
        "peak_tension_N": tn.max(axis=0).tolist(),
        "effort": (np.sum(np.asarray(u) ** 2, axis=0) * dt).tolist(),
        "model_share": ctrl.model_share().tolist(),
        "compute_ms_mean": 1e3 * float(np.mean(t_compute)),
        "error_trace": e,
    }
    if "max_depth" in info:
        row.update(max_depth_m=info["max_depth"], soil_kg=info["collected_mass"] + info["delivered_mass"])
    return row


def _controllers(env: gym.Env, fuzzy: FuzzyInverseDynamics, residual: FuzzyInverseDynamics) -> dict[str, Any]:
    return {
        "feedback only (PD + robust)": FuzzyModelBasedController.from_env(env, model=None),
        "nominal model + feedback": FuzzyModelBasedController.from_env(env, model="nominal"),
        "CTC (nominal model)": FuzzyModelBasedController.from_env(env, model="nominal", law="ctc"),
        "fuzzy model + feedback": FuzzyModelBasedController.from_env(env, model=fuzzy),
        "fuzzy model + feedback, adaptive": FuzzyModelBasedController.from_env(env, model=fuzzy, adapt_every=20),
        "nominal + fuzzy residual + feedback": FuzzyModelBasedController.from_env(env, model=residual),
    }


def _residual_demo(env_id: str, kwargs: dict[str, Any], seeds: list[int], val_seed: int, duration: float) -> dict:
    """Fit a fuzzy residual τ − τ_nominal on CTC-tracked random excitations; RMS torque error of the
    nominal model and of nominal + residual on a held-out excitation [N·m]."""

    def data(seed: int) -> tuple[np.ndarray, ...]:
        env = gym.make(env_id, trajectory="random", duration=duration, **kwargs)
        ctrl = ComputedTorque.from_env(env)
        obs, _ = env.reset(seed=seed)
        lay = env.unwrapped.obs_layout
        qs, taus = [], []
        while True:
            qs.append(obs[lay["q"]].astype(float))
            obs, _, term, trunc, info = env.step(ctrl.predict(obs)[0])
            taus.append(info["joint_torque"])
            if term or trunc:
                break
        dt = env.unwrapped.control_dt
        env.close()
        return prepare_segment(np.asarray(qs), np.asarray(taus), dt, trim=round(0.1 / dt))

    env = gym.make(env_id, **kwargs)
    nominal = env.unwrapped.nominal_model()
    env.close()
    parts = [data(s) for s in seeds]
    q, qd, qdd, tau = (np.concatenate([p[i] for p in parts]) for i in range(4))
    model = FuzzyInverseDynamics.fit_residual(nominal, q, qd, qdd, tau, FitSettings(m_grid=(1.5, 2.0), n_epochs=500))
    vq, vqd, vqdd, vtau = data(val_seed)
    return {
        "env": env_id,
        "kwargs": kwargs,
        "rms_nominal_Nm": _rms(vtau - nominal.inverse_dynamics(vq, vqd, vqdd)).tolist(),
        "rms_residual_Nm": _rms(vtau - model.inverse_dynamics(vq, vqd, vqdd)).tolist(),
        "torque_std_Nm": np.std(vtau, axis=0).tolist(),
    }


def _plots(out: Path, reports: list, val: dict[str, np.ndarray], fuzzy_pred: np.ndarray, res_pred: np.ndarray) -> None:
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6))
    for k, rep in enumerate(reports):
        m = rep.m
        cs = sorted(rep.validity[m])
        sc = np.array([rep.validity[m][c] for c in cs])
        line = axes[0].plot(cs, sc / np.max(np.abs(sc)), "o-", label=f"{ACTUATORS[k]} (m={m}, c={rep.n_clusters})")
        axes[0].plot(
            [rep.n_clusters],
            [sc[cs.index(rep.n_clusters)] / np.max(np.abs(sc))],
            "s",
            ms=9,
            mfc="none",
            color=line[0].get_color(),
        )
        ms = sorted(rep.pi_vs_m)
        axes[1].plot(ms, [rep.pi_vs_m[v] for v in ms], "o-", label=ACTUATORS[k])
    axes[0].set(xlabel="number of clusters c", ylabel="S_c / max|S_c| (eq. 6)", title="Fig. 3: cluster validity")
    axes[1].set(xlabel="fuzziness m", ylabel="tuning PI (eq. 11) [(N·m)²]", yscale="log", title="Fig. 4: PI vs m")
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    save_figure(fig, out / "fig3_fig4_validity_pi.png", dpi=120)
    fig, axes = plt.subplots(5, 1, figsize=(9, 10), sharex=True)
    t = np.arange(len(val["tau"])) * float(val["dt"])
    for k, ax in enumerate(axes):
        ax.plot(t, val["tau"][:, k], "k-", lw=1.2, label="measured")
        ax.plot(t, fuzzy_pred[:, k], "r:", lw=1.2, label="fuzzy model")
        ax.plot(t, res_pred[:, k], "b--", lw=0.8, label="nominal + fuzzy residual")
        ax.set_ylabel(f"{ACTUATORS[k]} [N·m]")
    axes[0].legend(fontsize=7, ncol=3)
    axes[-1].set_xlabel("t [s]")
    fig.suptitle("Fig. 6: validation torques (a trajectory not used for identification)")
    fig.tight_layout()
    save_figure(fig, out / "fig6_validation_torques.png", dpi=120)


def run(out: Path, quick: bool = False) -> dict[str, Any]:
    """Reproduce seed 001 into ``out`` (report.md, CSV, plots); returns every reported figure."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t_start = time.perf_counter()
    dur = 4.0 if quick else 20.0
    args = CollectArgs(out=out / "id_data.npz", duration=dur, random_seeds=(1,) if quick else (1, 2, 3))
    data = collect(args)
    save_npz_atomic(args.out, data)
    q, qd, qdd, tau = prepare(data)
    settings = _fit_settings(quick)
    fuzzy = FuzzyInverseDynamics.fit(q, qd, qdd, tau, settings)
    env = gym.make("WireDiggerTrack-v0")
    geometry = env.unwrapped.nominal_model()
    limits = np.asarray(env.unwrapped.action_space.high, float)
    env.close()
    nominal_act = ActuatorNominalModel(geometry)
    residual = FuzzyInverseDynamics.fit_residual(nominal_act, q, qd, qdd, tau, settings)
    fuzzy.save(out / "fuzzy_inverse_dynamics.npz")
    # validation on a different trajectory (random seed 99), preprocessed like the training data
    seg = run_segment("random", 99, 3.0 if quick else 10.0)
    vq, vqd, vqdd, vtau = prepare_segment(seg["q"], seg["tau"], float(seg["dt"]))
    val = {"tau": vtau, "dt": seg["dt"]}
    pred_f = fuzzy.inverse_dynamics(vq, vqd, vqdd)
    pred_r = residual.inverse_dynamics(vq, vqd, vqdd)
    pred_n = nominal_act.inverse_dynamics(vq, vqd, vqdd)
    err = {"fuzzy": nrmse(vtau, pred_f), "residual": nrmse(vtau, pred_r), "nominal": nrmse(vtau, pred_n)}
    val_std = np.std(vtau, axis=0)
    rms_pct = {k: 100 * _rms(vtau - p) / limits for k, p in (("fuzzy", pred_f), ("residual", pred_r))}
    # the seed numbers the independent joints 1, 2, 4, 5: name the 12 candidates the same way
    names = [n[:-1] + "1245"[int(n[-1]) - 1] for n in candidate_names(4)]
    ident = [
        {
            "actuator": ACTUATORS[k],
            "c": rep.n_clusters,
            "m": rep.m,
            "main inputs": ", ".join(names[i] for i in rep.inputs),
            "NRMSE fuzzy": float(err["fuzzy"][k]),
            "NRMSE nominal+residual": float(err["residual"][k]),
            "NRMSE nominal only": float(err["nominal"][k]),
            "std of τ [N·m]": float(val_std[k]),
            "RMS err fuzzy [% of limit]": float(rms_pct["fuzzy"][k]),
            "RMS err residual [% of limit]": float(rms_pct["residual"][k]),
        }
        for k, rep in enumerate(fuzzy.reports)
    ]
    _plots(out, fuzzy.reports, val, pred_f, pred_r)
    # --- control comparison --------------------------------------------------------------------
    rows, traces = [], {}
    settings_ctrl = [
        ("track", "WireDiggerTrack-v0", {"trajectory": "random", "duration": 2.5 if quick else 10.0}, 99),
        ("dig (loose regolith)", "WireDiggerDig-v0", {"duration": 5.0 if quick else 12.0}, 0),
    ]
    for cond, env_id, kw, seed in settings_ctrl:
        env = gym.make(env_id, **kw)
        ctrls = _controllers(env, fuzzy, residual)
        if quick and cond.startswith("dig"):
            ctrls = {
                k: v for k, v in ctrls.items() if "adaptive" not in k and "fuzzy model +" not in k and "CTC" not in k
            }
        for name, ctrl in ctrls.items():
            r = _rollout(env, ctrl, seed)
            traces[(cond, name)] = r.pop("error_trace")
            rows.append({"condition": cond, "controller": name, **r})
        env.close()
    flat = []
    for r in rows:
        f = {k: v for k, v in r.items() if not isinstance(v, list)}
        for key in ("rms_error_rad", "max_error_rad", "model_share", "min_tension_N", "peak_tension_N"):
            for i, v in enumerate(r[key]):
                f[f"{key}_{i + 1}"] = v
        flat.append(f)
    import pandas as pd

    write_csv_atomic(pd.DataFrame(flat), out / "control_comparison.csv")
    write_csv_atomic(pd.DataFrame(ident), out / "identification.csv")
    # --- residual model on two other arms --------------------------------------------------------
    rdur = 3.0 if quick else 10.0
    seeds = [1, 2] if quick else [1, 2, 3, 4]
    demos = [
        _residual_demo("Planar2Track-v0", {"payload_kg": 0.205}, seeds, 99, rdur),
        _residual_demo("DirectDrive2Track-v0", {}, seeds, 99, rdur),
    ]
    results = {
        "quick": quick,
        "identification_samples": int(q.shape[0]),
        "nrmse_goal": NRMSE_GOAL,
        "nrmse_fuzzy": err["fuzzy"].tolist(),
        "nrmse_residual": err["residual"].tolist(),
        "nrmse_nominal": err["nominal"].tolist(),
        "identification": ident,
        "paper": {
            "nrmse": "not reported (Fig. 6: qualitative overlay 'with good accuracy')",
            "rules_c": [5, 5, 6, 5, 5],
            "fuzziness_m": [2, 2, 1.5, 1.7, 1.8],
            "main_inputs": "Table 2: joint 1 qd5, qdd1, qdd2, qdd4, qdd5; joint 2 qd4, qd5, qdd1, qdd4, qdd5; "
            "wires qd5, qdd1, qdd2, qdd4, qdd5",
            "controller": "main part of the control input produced by the fuzzy model (no number)",
        },
        "control": rows,
        "residual_demos": demos,
        "runtime_s": time.perf_counter() - t_start,
    }
    _report(out, results, flat)
    return results


def _report(out: Path, res: dict[str, Any], flat: list[dict[str, Any]]) -> None:
    ctrl_rows = [
        {
            "condition": r["condition"],
            "controller": r["controller"],
            "RMS e q1..q5 [mrad]": " / ".join(f"{1e3 * r[f'rms_error_rad_{i}']:.1f}" for i in range(1, 5)),
            "model share u1..u5": " / ".join(f"{r[f'model_share_{i}']:.2f}" for i in range(1, 6)),
            "min T [N]": min(r[f"min_tension_N_{i}"] for i in range(1, 4)),
            "peak T [N]": max(r[f"peak_tension_N_{i}"] for i in range(1, 4)),
            "depth [m]": r.get("max_depth_m", ""),
            "soil [kg]": r.get("soil_kg", ""),
            "failed": r["failed"],
        }
        for r in flat
    ]
    demo_rows = [
        {
            "env": d["env"],
            "RMS τ error nominal [N·m]": " / ".join(f"{v:.4f}" for v in d["rms_nominal_Nm"]),
            "RMS τ error nominal + fuzzy residual [N·m]": " / ".join(f"{v:.4f}" for v in d["rms_residual_Nm"]),
        }
        for d in res["residual_demos"]
    ]
    text = (
        "# Seed 001 — fuzzy inverse dynamics of the wire-actuated digging arm\n\n"
        f"quick = {res['quick']}; {res['identification_samples']} identification samples; "
        f"runtime {res['runtime_s']:.0f} s. The paper gives no numbers for its fit or controller; "
        "its c, m and main inputs are listed beside ours.\n\n"
        "## Identification (validation on a trajectory not used for fitting; goal NRMSE ≤ 0.15)\n\n"
        + markdown_table(res["identification"], ".3f")
        + "\nPaper: c = 5, 5, 6, 5, 5; m = 2, 2, 1.5, 1.7, 1.8; main inputs of Table 2.\n"
        "Figures: fig3_fig4_validity_pi.png (S_c vs c, PI vs m), fig6_validation_torques.png.\n\n"
        "## Control (same feedback gains for every controller)\n\n"
        + markdown_table(ctrl_rows, ".3g")
        + "\n## Residual model on other arms (held-out excitation)\n\n"
        + markdown_table(demo_rows)
    )
    write_text_atomic(out / "report.md", text)

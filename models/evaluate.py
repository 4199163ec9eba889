"""Evaluate the shipped RL models against the fuzzy PD (seed 002) with fuzzy_envs.evaluation.evaluate.

    .venv/bin/python models/evaluate.py [--seeds 3] [--out models/evaluation]

Conditions, all at the models' control period (10 ms action repeat): Planar2Track-v0 nominal and
with the 0.205 kg payload (unknown to every controller) on the training reference (parabolic
blend, 10 s) and on two references never seen in training (cubic, sinusoid); DirectDrive2Track-v0
(seed-004 reference, "paper" plant) nominal and with a 0.5 kg payload unknown to the CTC model.
Writes ``results.csv`` (a row per episode) and ``results.md`` (means over seeds).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import pandas as pd

import fuzzy_envs  # noqa: F401
from agents.lyapunov_pd import LyapunovFuzzyPD
from baselines.joint_control import PD, ComputedTorque, PDGravity
from baselines.rl import ResidualPolicy, SB3Policy
from fuzzy_envs.evaluation import Condition, evaluate, write_csv_atomic
from fuzzy_envs.io import write_text_atomic
from fuzzybench.benchmark.stats import summarize
from fuzzybench.repro.common import markdown_table

HERE = Path(__file__).resolve().parent
SAC = HERE / "sac_planar2"
RESIDUAL = HERE / "residual_sac_fuzzypd_planar2"
RESIDUAL_CTC = HERE / "residual_sac_ctc_directdrive2"
METRICS = ["l2_deg", "rms_j1", "rms_j2", "max_error_j1", "max_error_j2", "paper002_norm_j1", "paper002_norm_j2",
           "peak_input_j1", "peak_input_j2", "saturated_fraction_j1", "compute_mean_us", "failed"]


def planar2_policies() -> dict[str, object]:
    """name → factory env -> Policy on Planar2Track-v0 (only the models that are present)."""
    pols: dict[str, object] = {
        "PD (seed 002 gains)": PD.from_env,
        "fuzzy PD (seed 002)": LyapunovFuzzyPD.from_env,
        "CTC nominal model": ComputedTorque.from_env,
    }
    if (SAC / "metadata.json").is_file():
        pols["SAC"] = lambda env: SB3Policy.load(SAC, env)
    if (RESIDUAL / "metadata.json").is_file():
        pols["residual SAC + fuzzy PD"] = lambda env: ResidualPolicy.load(RESIDUAL, env, LyapunovFuzzyPD.from_env)
    return pols


def direct_drive_policies() -> dict[str, object]:
    """name → factory on DirectDrive2Track-v0 (seed-004 plant, "paper" realism)."""
    pols: dict[str, object] = {"PD+g": PDGravity.from_env, "CTC nominal model": ComputedTorque.from_env}
    if (RESIDUAL_CTC / "metadata.json").is_file():
        pols["residual SAC + CTC"] = lambda env: ResidualPolicy.load(RESIDUAL_CTC, env, ComputedTorque.from_env)
    return pols


def experiments() -> list[tuple[Condition, dict[str, object]]]:
    """(condition, policies) pairs, all at a 10 ms control period as the models were trained."""
    out = []
    for traj in ("parabolic_blend", "cubic", "sinusoid"):
        for payload in (0.0, 0.205):
            cond = Condition(f"Planar2 {traj} payload {payload} kg", "Planar2Track-v0",
                             {"control_dt": 0.01, "trajectory": traj, "payload_kg": payload})
            out.append((cond, planar2_policies()))
    for payload in (0.0, 0.5):
        cond = Condition(f"DirectDrive2 exp_sinusoid payload {payload} kg", "DirectDrive2Track-v0",
                         {"control_dt": 0.01, "payload_kg": payload})
        out.append((cond, direct_drive_policies()))
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--out", type=Path, default=HERE / "evaluation")
    args = ap.parse_args(argv)
    frames = []
    for cond, pols in experiments():
        for name, factory in pols.items():
            df = evaluate(factory, cond.env_id, seeds=range(args.seeds), policy_name=name, **cond.env_kwargs)
            df.insert(1, "condition", cond.name)
            frames.append(df)
    table = pd.concat(frames, ignore_index=True)
    args.out.mkdir(parents=True, exist_ok=True)
    write_csv_atomic(table, args.out / "results.csv")
    # the benchmark's summary (mean per cell; failed = failed episodes), in this file's column order
    summary = summarize(table, [m for m in METRICS if m != "failed"])[["condition", "env_id", "policy", *METRICS]]
    lines = ["# Shipped RL models vs the fuzzy PD (seed 002) and CTC (control_dt 10 ms)", "",
             f"Command: `.venv/bin/python models/evaluate.py --seeds {args.seeds}`. Errors in rad (after t0 = 2 s),",
             "paper002_norm = sqrt(sum e^2) at 1 ms, l2_deg = seed-004 index [deg], inputs in V (Planar2) or N·m;",
             "payloads are unknown to every controller; the Planar2 models were trained on parabolic_blend only",
             "(cubic and sinusoid are unseen references); the env is deterministic, so seeds repeat.", "",
             markdown_table(summary.to_dict("records"))]
    write_text_atomic(args.out / "results.md", "\n".join(lines))
    print(summary.to_string(index=False))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""Evaluate the shipped RL models against the fuzzy PD (seed 002) with fuzzy_envs.evaluation.evaluate.

    .venv/bin/python models/evaluate.py [--seeds 3] [--out models/results]

Conditions: Planar2Track-v0 at the models' control period (10 ms action repeat), nominal and
with the 0.205 kg payload (unknown to every controller), on the training reference
(parabolic blend, 10 s) and on two references never seen in training (cubic, sinusoid).
Writes ``results.csv`` (a row per episode) and ``results.md`` (means over seeds).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "scripts"))

import pandas as pd  # noqa: E402
from repro.common import markdown_table, write_text_atomic  # noqa: E402

import fuzzy_envs  # noqa: E402, F401
from agents.lyapunov_pd import LyapunovFuzzyPD  # noqa: E402
from baselines.joint_control import PD, ComputedTorque  # noqa: E402
from baselines.residual import ResidualPolicy  # noqa: E402
from baselines.rl import SB3Policy  # noqa: E402
from fuzzy_envs.evaluation import Condition, evaluate, summarize, write_csv_atomic  # noqa: E402

HERE = Path(__file__).resolve().parent
SAC = HERE / "sac_planar2"
RESIDUAL = HERE / "residual_sac_fuzzypd_planar2"
RESIDUAL_CTC = HERE / "residual_sac_ctc_planar2"
METRICS = ["rms_j1", "rms_j2", "max_error_j1", "max_error_j2", "seed002_norm_j1", "seed002_norm_j2",
           "peak_input_j1", "peak_input_j2", "saturated_fraction_j1", "compute_mean_us", "failed"]


def conditions() -> list[Condition]:
    """The evaluation settings (10 ms control period, as the models were trained)."""
    out = []
    for traj in ("parabolic_blend", "cubic", "sinusoid"):
        for payload in (0.0, 0.205):
            name = f"{traj} payload {payload} kg"
            out.append(Condition(name, "Planar2Track-v0", {"control_dt": 0.01, "trajectory": traj,
                                                            "payload_kg": payload}))
    return out


def policies() -> dict[str, object]:
    """name → factory env -> Policy (only the models that are present)."""
    pols: dict[str, object] = {
        "PD (seed 002 gains)": PD.from_env,
        "fuzzy PD (seed 002)": LyapunovFuzzyPD.from_env,
        "CTC nominal model": ComputedTorque.from_env,
    }
    if (SAC / "metadata.json").is_file():
        pols["SAC"] = lambda env: SB3Policy.load(SAC, env)
    if (RESIDUAL / "metadata.json").is_file():
        pols["residual SAC + fuzzy PD"] = lambda env: ResidualPolicy.load(RESIDUAL, env, LyapunovFuzzyPD.from_env)
    if (RESIDUAL_CTC / "metadata.json").is_file():
        pols["residual SAC + CTC"] = lambda env: ResidualPolicy.load(RESIDUAL_CTC, env, ComputedTorque.from_env)
    return pols


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--out", type=Path, default=HERE / "results")
    args = ap.parse_args(argv)
    frames = []
    for cond in conditions():
        for name, factory in policies().items():
            df = evaluate(factory, cond.env_id, seeds=range(args.seeds), policy_name=name, **cond.env_kwargs)
            df.insert(1, "condition", cond.name)
            frames.append(df)
    table = pd.concat(frames, ignore_index=True)
    args.out.mkdir(parents=True, exist_ok=True)
    write_csv_atomic(table, args.out / "results.csv")
    summary = summarize(table, METRICS)
    lines = ["# Shipped RL models vs the seed-002 fuzzy PD (Planar2Track-v0, control_dt 10 ms)", "",
             f"Command: `.venv/bin/python models/evaluate.py --seeds {args.seeds}`. Errors in rad (after t0 = 2 s),",
             "seed002_norm = sqrt(sum e^2) at 1 ms, inputs in V; the payload is unknown to every controller;",
             "the models were trained on parabolic_blend only (cubic and sinusoid are unseen references).", "",
             markdown_table(summary.to_dict("records"))]
    write_text_atomic(args.out / "results.md", "\n".join(lines))
    print(summary.to_string(index=False))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""The benchmark report: every available policy × tracking env × condition × seeds, one table.

``python scripts/benchmark.py --out results/benchmark [--quick]`` writes ``results.csv`` (a row per
episode), ``summary.csv``, ``report.md`` (means over seeds) and tracking plots per condition.
Policies are picked up as they exist (see ``scripts/policies.py``).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import pandas as pd
from policies import available_policies
from repro.common import markdown_table, write_text_atomic

import fuzzy_envs  # noqa: F401
from fuzzy_envs.evaluation import Condition, compare, summarize, write_csv_atomic

KEY_METRICS = ["rms_j1", "rms_j2", "max_error_j1", "max_error_j2", "l2_deg", "peak_input_j1", "peak_input_j2",
               "saturated_fraction_j1", "compute_mean_us", "failed"]


def conditions(quick: bool) -> list[Condition]:
    """Nominal and unknown-payload settings of each tracking env (shortened with ``quick``)."""
    short = {"duration": 4.0} if quick else {}
    return [
        Condition("Planar2 nominal", "Planar2Track-v0", dict(short)),
        Condition("Planar2 payload 0.205 kg", "Planar2Track-v0", {"payload_kg": 0.205, **short}),
        Condition("DirectDrive2 paper plant", "DirectDrive2Track-v0", dict(short)),
        Condition("DirectDrive2 payload 0.5 kg", "DirectDrive2Track-v0", {"payload_kg": 0.5, **short}),
        Condition("SCARA step", "ScaraTrack-v0", {}),
        Condition("SCARA step payload 4 kg", "ScaraTrack-v0", {"payload_kg": 4.0}),
    ]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("results/benchmark"))
    ap.add_argument("--quick", action="store_true", help="2 seeds, shortened episodes")
    ap.add_argument("--seeds", type=int, default=None, help="number of seeds (default 5, quick 2)")
    args = ap.parse_args(argv)
    n_seeds = args.seeds or (2 if args.quick else 5)
    seeds = list(range(n_seeds))
    policies = available_policies()
    start = time.perf_counter()
    frames = []
    for cond in conditions(args.quick):
        chosen = {name: f for name, (f, envs) in policies.items() if envs is None or cond.env_id in envs}
        print(f"[{time.perf_counter() - start:6.1f}s] {cond.name}: {', '.join(chosen)}", flush=True)
        frames.append(compare(chosen, [cond], seeds=seeds, out_dir=args.out / "plots"))
    table = pd.concat(frames, ignore_index=True)
    args.out.mkdir(parents=True, exist_ok=True)
    write_csv_atomic(table, args.out / "results.csv")
    summary = summarize(table, KEY_METRICS)
    write_csv_atomic(summary, args.out / "summary.csv")
    lines = [
        "# fuzzy_envs benchmark",
        "",
        f"Seeds: {seeds}; quick: {args.quick}; wall time {time.perf_counter() - start:.0f} s.",
        "Errors in rad (rms, max after the metric start time), l2_deg = seed-004 index in degrees,",
        "inputs in V (planar2) or N·m, compute time of predict() in µs measured in the same loop.",
        "",
        markdown_table(summary.to_dict("records")),
    ]
    write_text_atomic(args.out / "report.md", "\n".join(lines))
    print(summary.to_string(index=False))
    print(f"wrote {args.out / 'report.md'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

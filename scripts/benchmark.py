"""The benchmark report — the project's main job.

``python scripts/benchmark.py --out results/benchmark [--quick] [--executor local|ray] [--workers N]``

Every available policy × every env it applies to × condition × seeds → ``results.csv`` (a row per
episode), ``summary.csv`` and ``report.md`` (mean, 95 % bootstrap CI over seeds, IQM for RL agents),
bar plots, error curves and each paper's reproduction (``--no-repro`` skips them). What is run, how
and how it is summarised: :mod:`fuzzybench.benchmark`.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from fuzzybench.benchmark import BenchmarkOptions, IdenticalSeedsError, run_benchmark, select


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("results/benchmark"))
    ap.add_argument("--quick", action="store_true", help="shortened episodes and quick reproductions")
    ap.add_argument("--seeds", type=int, default=None,
                    help="seeds per multi-seed condition (default 5, quick as well); one-episode ones: seed 0")
    ap.add_argument("--executor", default="local", help="local (processes) or ray")
    ap.add_argument("--workers", type=int, default=2, help="parallel processes / Ray CPUs")
    ap.add_argument("--policies", nargs="*", default=None, help="restrict to these policy names")
    ap.add_argument("--envs", nargs="*", default=None, help="restrict to these env ids")
    ap.add_argument("--no-repro", action="store_true", help="skip the paper reproductions")
    args = ap.parse_args(argv)
    start = time.perf_counter()
    try:
        options = BenchmarkOptions(args.out, args.quick, args.seeds or 5, args.executor, args.workers,
                                   args.policies, args.envs, not args.no_repro)
        policies, env_ids = select(options.policies, options.envs)
    except ValueError as exc:
        ap.error(str(exc))
    try:
        result = run_benchmark(options, policies, env_ids)
    except IdenticalSeedsError as exc:  # results.csv is written, the report refused
        raise SystemExit(str(exc)) from exc
    summary = result.summary
    print(summary[["env_id", "condition", "policy", *[m for m in ("rms_j1", "l2_deg") if m in summary]]]
          .to_string(index=False))
    print(f"wrote {result.report} ({time.perf_counter() - start:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

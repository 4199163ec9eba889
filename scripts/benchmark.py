"""The benchmark report — the project's main job.

``python scripts/benchmark.py --out results/benchmark [--quick] [--executor local|ray] [--workers N]``

Every available policy × every env it applies to × condition × seeds → ``results.csv`` (a row per
episode), ``summary.csv`` and ``report.md`` (mean, 95 % bootstrap CI over seeds, IQM for RL agents),
bar plots, error curves and each paper's reproduction (``--no-repro`` skips them). What is run, how
and how it is summarised: :mod:`fuzzybench.benchmark`.

The same as ``fuzzy-envs benchmark``: the flags are parsed and the work is called in :mod:`fuzzybench.cli`.
"""

from __future__ import annotations

from fuzzybench.cli import run_command


def main(argv: list[str] | None = None) -> int:
    return run_command("benchmark", argv)


if __name__ == "__main__":
    raise SystemExit(main())

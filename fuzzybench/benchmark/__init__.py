"""The benchmark report — the project's main job, as a library.

Every available policy (PD, PD+g, CTC, each fuzzy method, shipped SB3 models) × every env it applies
to × condition × seeds → one tidy table ``results.csv`` (a row per episode), ``summary.csv`` and
``report.md`` with the mean and a 95 % bootstrap CI over seeds (and the IQM for RL agents), bar
plots and error curves, and each paper's reproduction table. The sweep runs on local processes by
default, or on a Ray cluster; the table is identical either way (each task is a pure function of
its arguments) except the measured compute-time columns.

Modules, in the order a run uses them:

* :mod:`~fuzzybench.benchmark.conditions` — what is run: the conditions of every env (and what each
  seed draws), the sweep's tasks;
* :mod:`~fuzzybench.benchmark.executor` — how: one task in any process, all tasks on local
  processes or Ray;
* :mod:`~fuzzybench.benchmark.stats` — the seeds-are-samples check, the bootstrap CI, the IQM and
  the summary table;
* :mod:`~fuzzybench.benchmark.report` — ``report.md``, its bar plots and error curves, the
  reproductions' sections;
* :mod:`~fuzzybench.benchmark.run` — :func:`run_benchmark` (:class:`BenchmarkOptions` → files), what
  ``scripts/benchmark.py`` calls.

**Checked, not assumed.** After the sweep, :func:`identical_seed_groups` compares the per-seed
metric rows (every column but the ids and the measured compute times) of each multi-seed cell;
if a cell's rows are all identical the condition is deterministic and its "CI" would be fake:
the benchmark writes ``results.csv`` and refuses to write the report
(:class:`IdenticalSeedsError`), naming the cells. In the report a CI is printed only over ≥ 2
distinct episodes (``distinct_episodes`` in ``summary.csv``); a one-episode row shows its value alone.
"""

from fuzzybench.benchmark.conditions import PAPER_REFERENCE, TRACKING_ENVS, Setting, Task, conditions, plan
from fuzzybench.benchmark.executor import execute, run_task
from fuzzybench.benchmark.report import format_ci, report_rows
from fuzzybench.benchmark.run import BenchmarkOptions, BenchmarkResult, run_benchmark, select
from fuzzybench.benchmark.stats import (
    IdenticalSeedsError,
    bootstrap_ci,
    check_seeds_differ,
    distinct_episodes,
    identical_seed_groups,
    iqm,
    summarize,
)

__all__ = [
    "PAPER_REFERENCE",
    "TRACKING_ENVS",
    "BenchmarkOptions",
    "BenchmarkResult",
    "IdenticalSeedsError",
    "Setting",
    "Task",
    "bootstrap_ci",
    "check_seeds_differ",
    "conditions",
    "distinct_episodes",
    "execute",
    "format_ci",
    "identical_seed_groups",
    "iqm",
    "plan",
    "report_rows",
    "run_benchmark",
    "run_task",
    "select",
    "summarize",
]

"""Reproduce a paper's comparison: ``python scripts/reproduce.py --paper 002 --out results/002 [--quick]``.

Each paper lives in ``fuzzybench/repro/paperNNN.py`` exposing ``run(out: Path, quick: bool) -> dict``;
the returned dict holds every figure the report states (ours and the paper's, with units) and is
written to ``OUT/results.json`` atomically (:func:`fuzzybench.repro.reproduce`). The paper module
writes its own ``report.md``, CSV and plots into ``OUT``.

The same as ``fuzzy-envs reproduce``: the flags are parsed and the work is called in :mod:`fuzzybench.cli`.
"""

from __future__ import annotations

from fuzzybench.cli import run_command


def main(argv: list[str] | None = None) -> int:
    return run_command("reproduce", argv)


if __name__ == "__main__":
    raise SystemExit(main())

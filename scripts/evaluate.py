"""Evaluate one policy on one env: ``python scripts/evaluate.py --policy CTC --env DirectDrive2Track-v0
--seeds 0 1 2 --kw realism=ideal --out results/eval``. Writes ``results.csv`` and tracking plots.
``--backend batched`` scores all seeds in one rollout on the numpy envs of :mod:`fuzzy_envs.vector`
(tracking, Reach and PathTrack ids; the same rows to round-off).

The same as ``fuzzy-envs evaluate``: the flags are parsed and the work is called in :mod:`fuzzybench.cli`.
"""

from __future__ import annotations

from fuzzybench.cli import run_command


def main(argv: list[str] | None = None) -> int:
    return run_command("evaluate", argv)


if __name__ == "__main__":
    raise SystemExit(main())

"""A small hyperparameter sweep of one RL suite family on one env (:mod:`fuzzybench.sweep`):

    python scripts/sweep.py SAC-HER Planar2Reach-v0 --steps 150000 --trial base --trial gamma98 gamma:0.98

Each trial trains the suite's run with the trial's YAML overrides into ``logs/sweep/<family>/<env>/<trial>`` and is
scored on the PyBullet env (held-out and paper settings); the table goes to ``logs/sweep/<family>/<env>/sweep.csv``.
The same as ``fuzzy-envs sweep``.
"""

from __future__ import annotations

from fuzzybench.cli import run_command


def main(argv: list[str] | None = None) -> int:
    return run_command("sweep", argv)


if __name__ == "__main__":
    raise SystemExit(main())

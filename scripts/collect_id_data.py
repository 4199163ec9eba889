"""Collect identification data of the wire digger (seed 001, §2.1) and save it as ``.npz`` (atomically).

Usage:  python scripts/collect_id_data.py --out data/wire_digger_id.npz [--duration 20] [--random-seeds 1 2 3]
        [--fit data/wire_digger_fuzzy_id.npz]

What is recorded and how it is prepared: :mod:`fuzzybench.id_data`.

The same as ``fuzzy-envs collect-id-data``: the flags are parsed and the work is called in :mod:`fuzzybench.cli`.
"""

from __future__ import annotations

from fuzzybench.cli import run_command


def main(argv: list[str] | None = None) -> int:
    return run_command("collect-id-data", argv)


if __name__ == "__main__":
    raise SystemExit(main())

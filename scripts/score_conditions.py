"""Score policies or trained model folders in a tracking env's quick benchmark conditions (PD = 1, lower is better):

    python scripts/score_conditions.py DirectDrive2Track-v0 AdaptiveFuzzyCTC \
        logs/sweep/residual_ppo_afc/DirectDrive2Track-v0/ia1

The leaderboard's normalised score (the mean over joints of the mean RMS joint error over PD's on the same
episodes), on PyBullet, for candidates the report does not run — a sweep trial against its base in every condition
(:func:`fuzzybench.sweep.condition_scores`). Prints the table; ``--csv FILE`` also writes it.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("env", help="tracking env id, e.g. DirectDrive2Track-v0")
    ap.add_argument("policies", nargs="+", help="policy names (fuzzybench.policies) or model folders")
    ap.add_argument("--seeds", type=int, default=5, help="episodes per multi-seed condition")
    ap.add_argument("--all-rates", action="store_true", help="also the conditions at the paper's control period")
    ap.add_argument("--csv", type=Path, default=None, help="also write the table here")
    a = ap.parse_args(argv)
    from fuzzy_envs.evaluation import write_csv_atomic
    from fuzzybench.sweep import condition_scores

    try:
        table = condition_scores(a.env, a.policies, a.seeds, rl_rate_only=not a.all_rates)
    except (KeyError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(table.round(4).to_string())
    if a.csv is not None:
        write_csv_atomic(table.rename_axis("condition").reset_index(), a.csv)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""Evaluate one policy on one env: ``python scripts/evaluate.py --policy CTC --env DirectDrive2Track-v0
--seeds 0 1 2 --kw realism=ideal --out results/eval``. Writes ``results.csv`` and tracking plots."""

from __future__ import annotations

import argparse
import ast
from pathlib import Path
from typing import Any

import gymnasium as gym

import fuzzy_envs
from fuzzy_envs.evaluation import Condition, compare
from fuzzybench.policies import policy_factory


def parse_kwargs(items: list[str]) -> dict[str, Any]:
    """``["payload_kg=0.2", "trajectory=cubic"]`` → dict (values parsed as Python literals if possible)."""
    out: dict[str, Any] = {}
    for item in items:
        if "=" not in item:
            raise SystemExit(f"--kw expects name=value, got {item!r}")
        key, raw = item.split("=", 1)
        try:
            out[key] = ast.literal_eval(raw)
        except (ValueError, SyntaxError):
            out[key] = raw
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--policy", required=True)
    ap.add_argument("--env", required=True, help=f"one of {fuzzy_envs.ENV_IDS}")
    ap.add_argument("--seeds", type=int, nargs="+", default=[0])
    ap.add_argument("--kw", nargs="*", default=[], help="env kwargs as name=value")
    ap.add_argument("--out", type=Path, default=Path("results/eval"))
    args = ap.parse_args(argv)
    if args.env not in gym.registry:
        ap.error(f"unknown env {args.env!r}; registered: {', '.join(fuzzy_envs.ENV_IDS)}")
    factory = policy_factory(args.policy)
    kwargs = parse_kwargs(args.kw)
    table = compare({args.policy: factory}, [Condition(args.env, args.env, kwargs)], seeds=args.seeds, out_dir=args.out)
    cols = [c for c in table.columns if c.startswith(("rms_", "max_error", "l2_deg", "peak_input", "compute_mean"))]
    print(table[["policy", "seed", *cols]].to_string(index=False))
    print(f"wrote {args.out / 'results.csv'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""Collect identification data of the wire digger (seed 001, §2.1) and save it as ``.npz`` (atomically).

Usage:  python scripts/collect_id_data.py --out data/wire_digger_id.npz [--duration 20] [--random-seeds 1 2 3]
        [--fit data/wire_digger_fuzzy_id.npz]

What is recorded and how it is prepared: :mod:`fuzzybench.id_data`.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from fuzzybench.id_data import CollectArgs, collect, fit, save_npz_atomic


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=CollectArgs.out)
    parser.add_argument("--duration", type=float, default=CollectArgs.duration)
    parser.add_argument("--no-harmonic", action="store_true")
    parser.add_argument("--random-seeds", type=int, nargs="*", default=list(CollectArgs.random_seeds))
    parser.add_argument("--torque-noise", type=float, default=0.0)
    parser.add_argument("--fit", type=Path, default=None, help="also fit a FuzzyInverseDynamics and save it here")
    a = parser.parse_args(argv)
    args = CollectArgs(a.out, a.duration, not a.no_harmonic, tuple(a.random_seeds), a.torque_noise)
    data = collect(args)
    save_npz_atomic(args.out, data)
    print(f"wrote {args.out}: {len(data['q'])} samples, {len(np.unique(data['segment']))} segments")
    if a.fit is not None:
        model = fit(data)
        model.save(a.fit)
        print(f"wrote {a.fit}: rules {[m.n_rules for m in model.models]}, validation NRMSE {model.validation_nrmse}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

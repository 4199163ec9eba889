"""Reproduce a paper's comparison: ``python scripts/reproduce.py --paper 002 --out results/002 [--quick]``.

Each paper lives in ``fuzzybench/repro/paperNNN.py`` exposing ``run(out: Path, quick: bool) -> dict``;
the returned dict holds every figure the report states (ours and the paper's, with units) and is
written to ``OUT/results.json`` atomically (:func:`fuzzybench.repro.reproduce`). The paper module
writes its own ``report.md``, CSV and plots into ``OUT``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from fuzzybench.repro import PAPERS, reproduce


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--paper", required=True, help=f"one of {', '.join(PAPERS)} or 'all'")
    parser.add_argument("--out", type=Path, default=Path("results"), help="output folder")
    parser.add_argument("--quick", action="store_true", help="shortened settings for CI")
    args = parser.parse_args(argv)
    papers = list(PAPERS) if args.paper == "all" else [args.paper]
    for paper in papers:
        if paper not in PAPERS:
            parser.error(f"unknown paper {paper!r}; allowed: {', '.join(PAPERS)} or 'all'")
    for paper in papers:
        out = args.out / paper if len(papers) > 1 else args.out
        reproduce(paper, out, quick=args.quick)
        print(f"paper {paper}: wrote {out / 'results.json'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

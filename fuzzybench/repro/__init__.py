"""The five papers' reproductions: ``fuzzybench.repro.paperNNN.run(out, quick) -> dict`` each, and
:func:`reproduce`, which runs one and writes its ``results.json`` (what ``scripts/reproduce.py`` and the
benchmark report call).

A paper module writes its own ``report.md``, CSV and plots into ``out``; the returned dict holds every
figure the report states (ours and the paper's, with units).
"""

from __future__ import annotations

import importlib
from pathlib import Path
from typing import Any

from fuzzybench.repro.common import PAPERS, write_json_atomic

__all__ = ["PAPERS", "reproduce"]


def reproduce(paper: str, out: Path, quick: bool = False) -> dict[str, Any]:
    """Run paper ``paper``'s reproduction into ``out`` (created) and write ``out/results.json``
    atomically; returns the results. An unknown paper id raises ``ValueError``."""
    if paper not in PAPERS:
        raise ValueError(f"unknown paper {paper!r}; allowed: {', '.join(PAPERS)}")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    module = importlib.import_module(f"fuzzybench.repro.paper{paper}")
    results = module.run(out, quick=quick)
    write_json_atomic(out / "results.json", results)
    return results

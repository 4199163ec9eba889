"""Helpers shared by the reproduction modules: atomic writes and report tables."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from fuzzy_envs.io import write_text_atomic as _write_text_atomic

#: Paper ids (the seed files' prefixes) with a reproduction module ``fuzzybench.repro.paperNNN``.
PAPERS = ("000", "001", "002", "003", "004")


def _jsonable(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, float) and not np.isfinite(obj):
        return None
    return obj


def write_text_atomic(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file and a rename (never half-written)."""
    _write_text_atomic(path, text)


def write_json_atomic(path: Path, data: Any) -> None:
    """Write ``data`` as indented JSON, atomically (NaN/inf become null)."""
    write_text_atomic(path, json.dumps(_jsonable(data), indent=2, sort_keys=False) + "\n")


def markdown_table(rows: list[dict[str, Any]], floatfmt: str = ".4g") -> str:
    """A GitHub markdown table from a list of dicts sharing keys (first row's keys are the columns)."""
    if not rows:
        return "(no rows)\n"
    cols = list(rows[0])

    def fmt(v: Any) -> str:
        if isinstance(v, float | np.floating):
            return format(float(v), floatfmt)
        return str(v)

    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    lines += ["| " + " | ".join(fmt(r.get(c, "")) for c in cols) + " |" for r in rows]
    return "\n".join(lines) + "\n"

"""Helpers shared by the reproduction modules and the benchmark report: JSON results and markdown tables
(files are written through :mod:`fuzzy_envs.io`)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from fuzzy_envs.io import jsonable, write_text_atomic

#: Paper ids (the seed files' prefixes) with a reproduction module ``fuzzybench.repro.paperNNN``.
PAPERS = ("000", "001", "002", "003", "004")


def write_json_atomic(path: Path, data: Any) -> None:
    """Write ``data`` as indented JSON, atomically (:func:`fuzzy_envs.io.jsonable`: NaN/inf become null)."""
    write_text_atomic(path, json.dumps(jsonable(data), indent=2, sort_keys=False) + "\n")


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

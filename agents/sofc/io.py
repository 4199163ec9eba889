"""Saving, loading and plotting the learned rule table of the seed-003 self-organizing controller.

File format (JSON, UTF-8, one object): ``format`` = ``"fuzzy_envs.sofc_rule_table"``,
``format_version`` = 1, ``n_joints``, ``labels`` (the 7 linguistic values), ``rule_table``
(n_joints × 7 × 7 consequent levels on the normalised universe [−6, 6]; row = error set, column =
error-change set), ``ge`` [1/rad], ``gc`` [s/rad], ``gu`` [N·m or V per level] (the scaling
factors when saved), ``trials`` (completed trials) and ``sha256`` over the canonical JSON of those
fields. A file of another format/version, missing or unknown fields, another joint count, a wrong
shape or nesting (checked before the checksum or numpy recurse into it; JSON nested too deeply to
parse is refused too), values outside [−6, 6], non-finite numbers or a checksum mismatch raises
``ValueError`` naming the file and the field. Writes go to a temporary
file in the target directory, are fsync'ed and renamed over the target (never half-written).
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from fuzzy_envs.io import atomic_path

Array = NDArray[np.float64]
FORMAT_NAME = "fuzzy_envs.sofc_rule_table"
FORMAT_VERSION = 1
_CHECKED = ("n_joints", "labels", "rule_table", "ge", "gc", "gu", "trials")

__all__ = ["FORMAT_NAME", "FORMAT_VERSION", "plot_rule_table", "read_rule_table", "write_rule_table"]


def _digest(payload: dict[str, Any]) -> str:
    canon = json.dumps({k: payload[k] for k in _CHECKED}, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(canon.encode("utf-8")).hexdigest()


def write_rule_table(
    path: str | Path, rule_table: Array, ge: Array, gc: Array, gu: Array, labels: tuple[str, ...], trials: int
) -> Path:
    """Write the rule table and scaling factors to ``path`` atomically; returns the path."""
    path = Path(path)
    payload: dict[str, Any] = {
        "format": FORMAT_NAME,
        "format_version": FORMAT_VERSION,
        "n_joints": int(rule_table.shape[0]),
        "labels": list(labels),
        "rule_table": np.asarray(rule_table, dtype=np.float64).tolist(),
        "ge": np.asarray(ge, dtype=np.float64).tolist(),
        "gc": np.asarray(gc, dtype=np.float64).tolist(),
        "gu": np.asarray(gu, dtype=np.float64).tolist(),
        "trials": int(trials),
    }
    payload["sha256"] = _digest(payload)
    text = json.dumps(payload, indent=1)
    with atomic_path(path) as tmp, open(tmp, "w", encoding="utf-8") as fh:
        fh.write(text)
        fh.flush()
        os.fsync(fh.fileno())
    return path


def _is_number(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)


def _check_structure(path: Path, payload: dict[str, Any], m: int) -> None:
    """Types and nesting of the checked fields, before anything recurses into them (checksum, numpy):
    a table nested deeper than n_joints × m × m is refused here, not by a RecursionError."""
    n = payload["n_joints"]
    if not isinstance(n, int) or isinstance(n, bool) or n < 1:
        raise ValueError(f"{path}: n_joints={n!r} must be an int >= 1")
    labels = payload["labels"]
    if not isinstance(labels, list) or not all(isinstance(x, str) for x in labels):
        raise ValueError(f"{path}: labels must be a list of {m} strings, got {type(labels).__name__}")
    table = payload["rule_table"]
    rows_ok = isinstance(table, list) and len(table) == n and all(
        isinstance(t, list) and len(t) == m and all(isinstance(r, list) and len(r) == m for r in t) for t in table
    )
    if not rows_ok or not all(_is_number(v) for t in table for r in t for v in r):
        raise ValueError(
            f"{path}: rule_table must be a list of n_joints={n} tables of {m} × {m} numbers "
            "(nested exactly 3 deep)"
        )
    for k in ("ge", "gc", "gu"):
        g = payload[k]
        if not isinstance(g, list) or len(g) != n or not all(_is_number(v) for v in g):
            raise ValueError(f"{path}: {k} must be a list of n_joints={n} numbers, got {str(g)[:80]}")
    trials = payload["trials"]
    if not isinstance(trials, int) or isinstance(trials, bool) or trials < 0:
        raise ValueError(f"{path}: trials={trials!r} must be an int >= 0")
    if not isinstance(payload["sha256"], str):
        raise ValueError(f"{path}: sha256 must be a hex string, got {type(payload['sha256']).__name__}")


def read_rule_table(path: str | Path, n_joints: int, labels: tuple[str, ...]) -> dict[str, Any]:
    """Read and validate a file written by :func:`write_rule_table`.

    Returns ``{"rule_table": (n, 7, 7), "ge", "gc", "gu": (n,), "trials": int}``; raises
    ``ValueError`` naming the file and what is wrong — also for unknown fields and for JSON nested
    too deeply to parse (``FileNotFoundError`` if the file is missing).
    """
    path = Path(path)
    try:
        payload = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise
    except (UnicodeDecodeError, json.JSONDecodeError, OSError) as exc:
        raise ValueError(f"{path}: not a readable SOFC rule-table JSON file ({exc})") from exc
    except (RecursionError, ValueError) as exc:  # nesting beyond the parser's depth; oversized integers
        raise ValueError(
            f"{path}: not a readable SOFC rule-table JSON file ({type(exc).__name__}: {str(exc)[:120]}; "
            "nested too deeply or a number too large — expected rule_table nested n_joints × 7 × 7)"
        ) from exc
    if not isinstance(payload, dict):
        raise ValueError(f"{path}: expected a JSON object, got {type(payload).__name__}")
    if payload.get("format") != FORMAT_NAME:
        raise ValueError(f"{path}: format {str(payload.get('format'))[:80]!r} is not {FORMAT_NAME!r}")
    if payload.get("format_version") != FORMAT_VERSION:
        raise ValueError(
            f"{path}: format_version {str(payload.get('format_version'))[:80]!r} not supported; "
            f"allowed: {FORMAT_VERSION}"
        )
    known = {"format", "format_version", *_CHECKED, "sha256"}
    missing, extra = sorted(known - set(payload)), sorted(set(payload) - known)
    if missing or extra:
        raise ValueError(f"{path}: missing field(s) {missing}, unexpected field(s) {extra}")
    m = len(labels)
    _check_structure(path, payload, m)
    if payload["n_joints"] != n_joints:
        raise ValueError(f"{path}: file has n_joints={payload['n_joints']!r}, the controller has {n_joints}")
    if list(payload["labels"]) != list(labels):
        raise ValueError(f"{path}: labels {payload['labels']!r} differ from {list(labels)}")
    if payload["sha256"] != _digest(payload):
        raise ValueError(f"{path}: checksum mismatch (file corrupted or edited)")
    try:
        table = np.asarray(payload["rule_table"], dtype=np.float64)
        gains = {k: np.asarray(payload[k], dtype=np.float64) for k in ("ge", "gc", "gu")}
    except (TypeError, ValueError, OverflowError) as exc:
        raise ValueError(f"{path}: rule_table/ge/gc/gu are not numeric arrays ({exc})") from exc
    if table.shape != (n_joints, m, m):
        raise ValueError(f"{path}: rule_table has shape {table.shape}, expected {(n_joints, m, m)}")
    if not np.all(np.isfinite(table)) or np.any(np.abs(table) > 6.0):
        raise ValueError(f"{path}: rule_table values must be finite and within [-6, 6]")
    for k, g in gains.items():
        if g.shape != (n_joints,) or not np.all(np.isfinite(g)) or np.any(g <= 0):
            raise ValueError(f"{path}: {k}={payload[k]!r} must be {n_joints} finite values > 0")
    return {"rule_table": table, **gains, "trials": payload["trials"]}


def plot_rule_table(
    rule_table: Array, labels: tuple[str, ...], path: str | Path | None = None, title: str = ""
) -> Any:
    """Heat maps of the per-joint rule tables (consequent level, −6..6) with the values printed.

    Uses a bare matplotlib ``Figure`` (no GUI backend needed). With ``path``: saved atomically and
    the path is returned; otherwise the figure is returned.
    """
    from matplotlib.figure import Figure

    table = np.asarray(rule_table, dtype=np.float64)
    n = table.shape[0]
    fig = Figure(figsize=(4.6 * n, 4.2))
    axes = fig.subplots(1, n, squeeze=False)[0]
    for j, ax in enumerate(axes):
        im = ax.imshow(table[j], cmap="coolwarm", vmin=-6, vmax=6, origin="lower")
        for (r, c), v in np.ndenumerate(table[j]):
            ax.text(c, r, f"{v:.1f}", ha="center", va="center", fontsize=7)
        ax.set_xticks(range(len(labels)), labels, fontsize=8)
        ax.set_yticks(range(len(labels)), labels, fontsize=8)
        ax.set_xlabel("error change (ė) set")
        ax.set_ylabel("error (e) set")
        ax.set_title(f"joint {j + 1}")
        fig.colorbar(im, ax=ax, fraction=0.046)
    if title:
        fig.suptitle(title)
    if path is None:
        return fig
    path = Path(path)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110, bbox_inches="tight")
    return path

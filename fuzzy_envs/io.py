"""Atomic file writes: nothing half-written is ever left at a destination path.

Every file this project writes (URDFs, CSV tables, figures, saved models, rule tables, reports)
goes through :func:`atomic_path`: the content is written to a temporary sibling and renamed over
the destination only once complete; on any error the temporary file is removed and the old file,
if any, is untouched.

File mode: the file ends with the mode a plain ``open(path, "w")`` would leave — a new file gets
``0o666 & ~umask`` (the kernel applies the process umask when the temporary file is created with
mode 0o666, so the umask is never read or changed, which would race with other threads), and an
existing destination keeps its permission bits (``open`` truncates it in place; here its mode is
copied to the replacement). Owner and group are those of the writing process, as for any new file.
"""

from __future__ import annotations

import math
import os
import secrets
import stat
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

_CREATE_FLAGS = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0) | getattr(os, "O_NOFOLLOW", 0)


def _create_temp(folder: Path, prefix: str, suffix: str) -> Path:
    """A new empty file ``folder/prefix<random>suffix`` created with mode 0o666 & ~umask."""
    for _ in range(100):
        tmp = folder / f"{prefix}{secrets.token_hex(6)}{suffix}"
        try:
            fd = os.open(tmp, _CREATE_FLAGS, 0o666)
        except FileExistsError:
            continue
        os.close(fd)
        return tmp
    raise FileExistsError(f"could not create a temporary file in {str(folder)!r} (100 names taken)")


@contextmanager
def atomic_path(path: str | Path, suffix: str | None = None) -> Iterator[Path]:
    """Yield a temporary path beside ``path`` (same suffix, so writers that pick a format by the
    extension — matplotlib, numpy — behave); rename it to ``path`` when the block succeeds.

    The result has the mode a plain write would give it (see the module docstring): an existing
    ``path`` keeps its permission bits, a new one gets ``0o666 & ~umask``.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = _create_temp(path.parent, f".{path.stem}.", suffix or path.suffix or ".tmp")
    try:
        yield tmp
        try:
            keep = stat.S_IMODE(os.stat(path).st_mode)
        except FileNotFoundError:
            keep = None
        if keep is not None:
            os.chmod(tmp, keep)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_text_atomic(path: str | Path, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


def write_bytes_atomic(path: str | Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically."""
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)


def jsonable(obj: Any) -> Any:
    """``obj`` with numpy arrays and scalars as Python lists and numbers, tuples as lists, mapping keys
    as strings and NaN/±inf as ``None`` (strict JSON has no NaN); anything else is returned as is,
    so ``json.dumps`` still refuses what it cannot write."""
    if isinstance(obj, Mapping):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, np.generic):
        return jsonable(obj.item())
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj

"""The model folder: what :func:`baselines.rl.train` writes and :class:`~baselines.rl.SB3Policy` reads.

A model folder holds ``model.zip`` (SB3), ``vecnormalize.pkl`` (if used), ``command.txt`` and
``metadata.json``, each written atomically and the metadata last (a folder with it is complete).
The metadata's ``file_sha256`` maps ``model.zip`` (and ``vecnormalize.pkl``) to their SHA-256;
:func:`check_file_hashes` refuses a file swapped in from another folder before anything unpickles it.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from fuzzy_envs.io import atomic_path


def atomic_file(path: Path, write: Callable[[Path], object]) -> None:
    """Write file ``path`` through :func:`fuzzy_envs.io.atomic_path` (a temporary sibling renamed into
    place; the mode a plain write would give): ``write(tmp)`` fills the temporary file."""
    with atomic_path(path) as tmp:
        write(tmp)


def is_finished(meta: Mapping[str, Any], n_timesteps: int | None = None) -> bool:
    """Whether the run of metadata ``meta`` finished: not interrupted and ``steps_done`` ≥ ``n_timesteps``
    (default: the run's own ``n_timesteps``)."""
    target = int(meta.get("n_timesteps", 0) if n_timesteps is None else n_timesteps)
    return not meta.get("interrupted") and int(meta.get("steps_done", 0)) >= target


def read_metadata(path: str | Path) -> tuple[Path, dict[str, Any]]:
    """(model folder, metadata) of a model folder or of a ``model.zip`` inside one."""
    p = Path(path)
    folder = p.parent if p.suffix == ".zip" else p
    meta_path = folder / "metadata.json"
    if not meta_path.is_file():
        raise FileNotFoundError(
            f"{str(folder)!r} has no metadata.json: not a model folder written by baselines.rl"
        )
    try:
        meta = json.loads(meta_path.read_text())
    except json.JSONDecodeError as exc:
        raise ValueError(f"{meta_path}: corrupt metadata ({exc})") from exc
    for key in ("algo", "env_id", "obs_layout"):
        if key not in meta:
            raise ValueError(f"{meta_path}: metadata lacks {key!r}")
    return folder, meta


MODEL_FILES = ("model.zip", "vecnormalize.pkl")


def file_sha256(path: str | Path) -> str:
    """SHA-256 (hex) of the file's bytes, read in 1 MiB chunks."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def check_file_hashes(folder: Path, meta: Mapping[str, Any]) -> None:
    """Refuse (``ValueError``) a ``model.zip``/``vecnormalize.pkl`` whose SHA-256 is not the one
    ``metadata.json`` records in ``file_sha256`` (the vecnormalize entry is needed when
    ``normalize`` is set)."""
    meta_path = folder / "metadata.json"
    hashes = meta.get("file_sha256")
    if hashes is None:
        raise ValueError(
            f"{meta_path}: metadata lacks 'file_sha256' (SHA-256 of {' and '.join(MODEL_FILES)}), so the model "
            "files cannot be checked against it; if you trust them, add it with "
            "baselines.rl.record_file_hashes(folder)"
        )
    needed = ["model.zip"] + (["vecnormalize.pkl"] if meta.get("normalize") else [])
    if not isinstance(hashes, Mapping) or any(
        not (isinstance(hashes.get(n), str) and len(hashes[n]) == 64) for n in needed
    ):
        raise ValueError(
            f"{meta_path}: 'file_sha256' = {str(hashes)[:200]}; expected {{name: 64 hex digits}} for {needed}"
        )
    for name in needed:
        path = folder / name
        try:
            actual = file_sha256(path)
        except OSError as exc:
            raise ValueError(f"{path}: missing or unreadable ({exc}); metadata.json expects it") from exc
        if actual != hashes[name]:
            what = "corrupt or unreadable SB3 model" if name == "model.zip" else "corrupt VecNormalize statistics"
            raise ValueError(
                f"{path}: {what}, or a file swapped in from another model folder: its SHA-256 is {actual}, "
                f"metadata.json 'file_sha256' expects {hashes[name]}"
            )


def jsonable(value: Any) -> Any:
    """``value`` with JSON types only (numpy → Python; anything else as its ``repr``)."""
    if isinstance(value, Mapping):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, str | int | float | bool) or value is None:
        return value
    return repr(value)


def check_output_dir(out: Path) -> None:
    """Refuse an existing non-empty output folder (never mix two runs)."""
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise FileExistsError(f"output folder {str(out)!r} exists and is not empty; choose a new one")


def save_folder(folder: Path, model: Any, meta: Mapping[str, Any], command: str) -> None:
    """Write model.zip, vecnormalize.pkl, command.txt and (last) metadata.json, each atomically."""
    folder.mkdir(parents=True, exist_ok=True)

    def save_zip(tmp: Path) -> None:
        with open(tmp, "wb") as fh:
            model.save(fh)

    atomic_file(folder / "model.zip", save_zip)
    vn = model.get_vec_normalize_env()
    if vn is not None:
        atomic_file(folder / "vecnormalize.pkl", lambda tmp: vn.save(str(tmp)))
    atomic_file(folder / "command.txt", lambda tmp: tmp.write_text(command + "\n"))
    hashes = {name: file_sha256(folder / name) for name in MODEL_FILES if (folder / name).is_file()}
    write_metadata(folder, {**meta, "file_sha256": hashes})


def write_metadata(folder: Path, meta: Mapping[str, Any]) -> None:
    """Write ``metadata.json`` atomically (JSON types via :func:`jsonable`, indented)."""
    atomic_file(folder / "metadata.json", lambda tmp: tmp.write_text(json.dumps(jsonable(meta), indent=2)))


def record_file_hashes(path: str | Path) -> dict[str, str]:
    """Add ``file_sha256`` (SHA-256 of the folder's ``model.zip`` and ``vecnormalize.pkl``) to the
    ``metadata.json`` of a model folder saved before the hashes were recorded; returns the hashes.

    Only for files you trust: from then on :class:`SB3Policy` refuses any other ``model.zip`` or
    ``vecnormalize.pkl``. A folder that already records hashes is refused (``ValueError``).
    """
    folder, meta = read_metadata(path)
    if "file_sha256" in meta:
        raise ValueError(f"{folder / 'metadata.json'} already records file_sha256; refusing to overwrite it")
    if not (folder / "model.zip").is_file():
        raise FileNotFoundError(f"{folder / 'model.zip'} does not exist")
    hashes = {name: file_sha256(folder / name) for name in MODEL_FILES if (folder / name).is_file()}
    write_metadata(folder, {**meta, "file_sha256": hashes})
    return hashes

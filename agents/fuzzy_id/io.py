"""Versioned, atomic save/load of :class:`~agents.fuzzy_id.model.FuzzyInverseDynamics`.

File layout (``.npz``, no pickles): a ``header`` entry holding UTF-8 JSON — format name and
version, n_dof, number of outputs, residual flag, per output the main inputs (indices and names),
fuzziness m, output scale and number of rules, the fit settings, the summary/hash of the fit data,
the validation NRMSE and a SHA-256 over all arrays — and the arrays ``inputs_k``, ``corners_k``
(antecedent trapezoids), ``y_rep_k`` (consequents), ``weights_k`` (rule weights) per output k and
``fd_step``. A file of another format version, another n_dof, or with any inconsistency raises
``ValueError``. Writes go to a temporary file in the target directory, are fsync'ed and then
renamed over the target, so a failure never leaves a half-written model behind.
"""

from __future__ import annotations

import hashlib
import json
import os
import zipfile
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from agents.fuzzy_id.miso import FitSettings, MisoFuzzyModel
from fuzzy_envs.io import atomic_path

if TYPE_CHECKING:
    from agents.fuzzy_id.model import FuzzyInverseDynamics, InverseDynamicsLike

FORMAT_NAME = "fuzzy_envs.fuzzy_inverse_dynamics"
FORMAT_VERSION = 1


def _arrays_digest(arrays: dict[str, NDArray[Any]]) -> str:
    h = hashlib.sha256()
    for key in sorted(arrays):
        a = np.ascontiguousarray(arrays[key])
        h.update(key.encode())
        h.update(str(a.dtype).encode() + str(a.shape).encode())
        h.update(a.tobytes())
    return h.hexdigest()


def save_model(model: FuzzyInverseDynamics, path: str | Path) -> Path:
    """Write ``model`` to ``path`` atomically (temp file + fsync + rename); returns the path."""
    from agents.fuzzy_id.model import candidate_names

    path = Path(path)
    names = candidate_names(model.n_dof)
    arrays: dict[str, NDArray[Any]] = {"fd_step": np.asarray(model.fd_step, dtype=np.float64)}
    outputs = []
    for k, mdl in enumerate(model.models):
        arrays[f"inputs_{k}"] = np.asarray(mdl.inputs, dtype=np.int64)
        arrays[f"corners_{k}"] = np.asarray(mdl.corners, dtype=np.float64)
        arrays[f"y_rep_{k}"] = np.asarray(mdl.y_rep, dtype=np.float64)
        arrays[f"weights_{k}"] = np.asarray(mdl.weights, dtype=np.float64)
        outputs.append(
            {
                "inputs": [int(i) for i in mdl.inputs],
                "input_names": [names[int(i)] for i in mdl.inputs],
                "m": mdl.m,
                "scale": mdl.scale,
                "n_rules": mdl.n_rules,
            }
        )
    header = {
        "format": FORMAT_NAME,
        "format_version": FORMAT_VERSION,
        "n_dof": model.n_dof,
        "n_outputs": model.n_outputs,
        "residual": model.residual,
        "outputs": outputs,
        "settings": model.settings_dict(),
        "data": model.summary,
        "validation_nrmse": None if model.validation_nrmse is None else model.validation_nrmse.tolist(),
        "arrays_sha256": _arrays_digest(arrays),
    }
    blob = np.frombuffer(json.dumps(header, allow_nan=True).encode("utf-8"), dtype=np.uint8)
    with atomic_path(path) as tmp, open(tmp, "wb") as fh:
        np.savez(fh, header=blob, **arrays)
        fh.flush()
        os.fsync(fh.fileno())
    return path


def _settings_from(d: dict[str, Any]) -> FitSettings:
    tuples = {"cluster_range", "m_grid", "core_quantiles", "fractions"}
    kw = {k: (tuple(v) if k in tuples and v is not None else v) for k, v in d.items()}
    if kw.get("inputs") is not None:
        kw["inputs"] = tuple(tuple(int(i) for i in row) for row in kw["inputs"])
    return FitSettings(**kw)


def load_model(
    path: str | Path, *, nominal_model: InverseDynamicsLike | None = None, n_dof: int | None = None
) -> FuzzyInverseDynamics:
    """Read a model written by :func:`save_model`.

    Args:
        path: the ``.npz`` file.
        nominal_model: required if the file holds a residual model (it is not serialised).
        n_dof: if given, the number of joints the caller expects; a mismatch raises ValueError.
    """
    from agents.fuzzy_id.model import FuzzyInverseDynamics

    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as npz:
            arrays = {k: npz[k] for k in npz.files}
    except FileNotFoundError:
        raise
    except (zipfile.BadZipFile, ValueError, OSError, EOFError, KeyError) as exc:
        raise ValueError(f"{path}: not a readable fuzzy inverse-dynamics file ({exc})") from exc
    if "header" not in arrays:
        raise ValueError(f"{path}: no 'header' entry; not a fuzzy inverse-dynamics file")
    try:
        header = json.loads(arrays.pop("header").tobytes().decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ValueError(f"{path}: corrupt header ({exc})") from exc
    if not isinstance(header, dict):
        raise ValueError(f"{path}: corrupt header (not a JSON object)")
    if header.get("format") != FORMAT_NAME:
        raise ValueError(f"{path}: format {header.get('format')!r}, expected {FORMAT_NAME!r}")
    version = header.get("format_version")
    if version != FORMAT_VERSION:
        raise ValueError(f"{path}: format version {version!r}; this code reads version {FORMAT_VERSION} only")
    if n_dof is not None and header.get("n_dof") != n_dof:
        raise ValueError(f"{path}: model has n_dof={header.get('n_dof')!r} but n_dof={n_dof} was expected")
    if header.get("arrays_sha256") != _arrays_digest(arrays):
        raise ValueError(f"{path}: array checksum mismatch; the file is corrupt or was modified")
    if header.get("residual") and nominal_model is None:
        raise ValueError(f"{path}: holds a residual model; pass the nominal_model it was fitted on")
    try:
        models = []
        for k, out in enumerate(header["outputs"]):
            mdl = MisoFuzzyModel(
                arrays[f"inputs_{k}"].astype(np.intp),
                arrays[f"corners_{k}"],
                arrays[f"y_rep_{k}"],
                arrays[f"weights_{k}"],
                float(out["m"]),
                float(out["scale"]),
            )
            c, r = mdl.corners.shape[:2]
            if mdl.y_rep.shape != (c,) or mdl.weights.shape != (c,) or mdl.inputs.shape != (r,):
                raise ValueError(f"output {k}: inconsistent array shapes")
            models.append(mdl)
        if len(models) != header["n_outputs"]:
            raise ValueError(f"{len(models)} outputs stored, header says {header['n_outputs']}")
        nrmse = header.get("validation_nrmse")
        return FuzzyInverseDynamics(
            models,
            int(header["n_dof"]),
            arrays["fd_step"],
            settings=_settings_from(header["settings"]),
            nominal_model=nominal_model if header["residual"] else None,
            residual=bool(header["residual"]),
            summary=header.get("data", {}),
            validation_nrmse=None if nrmse is None else np.asarray(nrmse),
        )
    except (KeyError, TypeError) as exc:
        raise ValueError(f"{path}: incomplete or inconsistent model file ({exc!r})") from exc

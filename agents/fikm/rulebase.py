"""The generated FIKM rule base of an arm: one fuzzy model per Jacobian element (seed 000, Fig. 2).

:func:`generate_rule_base` runs the generation of :mod:`agents.fikm.generation` for every element of
the position Jacobian of a :class:`~fuzzy_envs.robots.dh.DHTable` (elements with equal J_max share one
model; elements that are identically zero get none).  A rule base can be

* evaluated (the *direct* scheme, eqs. 4, 15): dθ_ij = FM_ij(dr_i, J_ij) for all i, j at once,
* printed as the seed's Table II (:meth:`FIKMRuleBase.table`),
* saved and loaded (:meth:`FIKMRuleBase.save`, :meth:`FIKMRuleBase.load`): a versioned ``.npz``
  (no pickles) with a SHA-256 over all its entries, written through a temporary file and an atomic
  rename; a file of another format/version, a corrupt or edited file (checksum, and every entry's
  dtype, shape, finiteness and consistency — also when the checksum was recomputed) or one
  generated for different DH parameters raises ``ValueError`` naming the file and the entry.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import time
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from agents.fikm.generation import (
    ElementModel,
    GenerationConfig,
    evaluate_element,
    generate_element_model,
    jacobian_bounds,
)
from fuzzy_envs.io import atomic_path
from fuzzy_envs.robots.dh import DHTable

Array = NDArray[np.float64]

__all__ = ["FORMAT", "FORMAT_VERSION", "FIKMRuleBase", "generate_rule_base"]

FORMAT = "fikm-rule-base"
FORMAT_VERSION = 2  #: 2 added the ``sha256`` entry over all other entries
_BASE_KEYS = ("format", "version", "sha256", "dh_params", "config", "bounds", "element_index", "generation_time")
_CACHE: dict[tuple[float, GenerationConfig], ElementModel] = {}
_DEFAULT_CONFIG = GenerationConfig()


def _dh_array(dh: DHTable) -> Array:
    return np.array([dh.a, dh.alpha, dh.d, dh.theta_offset], dtype=float)


@dataclass(frozen=True)
class FIKMRuleBase:
    """Generated fuzzy models of dθ_ij = dr_i / J_ij for every position-Jacobian element.

    Attributes:
        dh_params: rows a [m], α [rad], d [m], θ_offset [rad] of the arm it was generated for, (4, n).
        config: the generation parameters.
        bounds: J_max per element (eq. 8), (task_dim, n) [m].
        element_index: index into ``elements`` per element, −1 where J_ij ≡ 0, (task_dim, n).
        elements: the distinct generated models (one per distinct J_max).
        generation_time: wall time of the whole generation [s].
    """

    dh_params: Array
    config: GenerationConfig
    bounds: Array
    element_index: NDArray[np.int64]
    elements: tuple[ElementModel, ...]
    generation_time: float

    @property
    def n_rules(self) -> int:
        """Total rules over all distinct element models."""
        return sum(e.n_rules for e in self.elements)

    @property
    def max_inference_error(self) -> float:
        """Largest final e_inf (eq. 17) of the element models [rad]."""
        return max((e.inference_error for e in self.elements), default=0.0)

    def matches(self, dh: DHTable) -> bool:
        """True when this rule base was generated for the DH parameters of ``dh``."""
        ref = _dh_array(dh)
        return ref.shape == self.dh_params.shape and bool(np.allclose(ref, self.dh_params, atol=1e-12))

    def evaluate(self, dr: Array, jac: Array) -> Array:
        """Direct fuzzy outputs dθ_ij [rad] (eq. 15) for dr (task_dim,) [m] and J (task_dim, n) [m]."""
        dr = np.asarray(dr, dtype=float)
        jac = np.asarray(jac, dtype=float)
        out = np.zeros(jac.shape)
        drb = np.broadcast_to(dr[..., :, None], jac.shape)
        for k, model in enumerate(self.elements):  # ≤ a few distinct models; elements vectorised
            sel = self.element_index == k
            out[..., sel] = evaluate_element(model, drb[..., sel], jac[..., sel])
        return out

    def table(self, i: int = 0, j: int = 0, digits: int = 4) -> str:
        """The rule base of element (i, j) in the layout of the seed's Table II (rows dr, columns J)."""
        k = int(self.element_index[i, j])
        if k < 0:
            return f"J[{i},{j}] is identically zero: no rules"
        m = self.elements[k]
        letters = [chr(ord("A") + t) if t < 26 else f"{t}" for t in range(max(m.weights.shape))]
        head = "dr\\J   " + " ".join(f"{'M2' + letters[r]:>{digits + 4}}" for r in range(m.j_centers.size))
        rows = [
            f"Rule base generated for dθ_{i + 1}{j + 1}, J ∈ [{-m.j_max:g}, {m.j_max:g}] m: "
            f"{m.dr_centers.size} × {m.j_centers.size} = {m.n_rules} rules, e_inf = {m.inference_error:.5f}",
            head,
        ]
        for q in range(m.dr_centers.size):
            vals = " ".join(f"{w:>{digits + 4}.{digits}f}" for w in m.weights[q])
            rows.append(f"M1{letters[q]:<4} {vals}")
        return "\n".join(rows)

    # ------------------------------------------------------------------ persistence
    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write a versioned ``.npz`` with a SHA-256 over every entry, atomically (temporary file in the
        same folder, then rename)."""
        path = Path(path)
        if path.suffix != ".npz":
            raise ValueError(f"rule-base path {str(path)!r} must end in '.npz'")
        arrays: dict[str, NDArray[Any]] = {
            "format": np.array(FORMAT),
            "version": np.array(FORMAT_VERSION),
            "dh_params": np.asarray(self.dh_params, dtype=np.float64),
            "config": np.array(json.dumps(dataclasses.asdict(self.config))),
            "bounds": np.asarray(self.bounds, dtype=np.float64),
            "element_index": np.asarray(self.element_index, dtype=np.int64),
            "generation_time": np.array(float(self.generation_time)),
        }
        for k, e in enumerate(self.elements):
            arrays[f"e{k}_dr"], arrays[f"e{k}_j"] = np.asarray(e.dr_centers, float), np.asarray(e.j_centers, float)
            arrays[f"e{k}_w"] = np.asarray(e.weights, float)
            arrays[f"e{k}_meta"] = np.array(
                [e.j_max, e.inference_error, e.passes, e.generation_time, float(e.converged)], dtype=np.float64
            )
        arrays["sha256"] = np.array(_digest(arrays))
        with atomic_path(path) as tmp, open(tmp, "wb") as fh:
            np.savez(fh, **arrays)
        return path

    @classmethod
    def load(cls, path: str | os.PathLike[str], dh: DHTable | None = None) -> FIKMRuleBase:
        """Read a file written by :meth:`save`; with ``dh``, also check it was generated for that arm.

        Raises ``ValueError`` naming the file and the entry for: an unreadable file, another format
        or version, missing or unexpected entries, a checksum mismatch, and — checked even when the
        checksum matches — wrong dtypes or shapes, non-finite numbers, unsorted set centres, an
        element index out of range or inconsistent with the J bounds, or invalid generation settings.
        """
        path = Path(path)
        try:
            with np.load(path, allow_pickle=False) as f:
                data = {k: f[k] for k in f.files}
        except (OSError, ValueError, zipfile.BadZipFile, EOFError) as exc:
            raise ValueError(f"{str(path)!r} is not a readable FIKM rule-base .npz file: {exc}") from exc
        rb = cls(**_validated_fields(path, data))
        if dh is not None and not rb.matches(dh):
            raise ValueError(
                f"{str(path)!r} was generated for other DH parameters than {dh.name!r}; "
                "regenerate it with generate_rule_base(dh)"
            )
        return rb


def _digest(arrays: dict[str, NDArray[Any]]) -> str:
    """SHA-256 over name, dtype, shape and bytes of every entry except ``sha256``."""
    h = hashlib.sha256()
    for key in sorted(k for k in arrays if k != "sha256"):
        a = np.ascontiguousarray(arrays[key])
        h.update(key.encode() + str(a.dtype).encode() + str(a.shape).encode())
        h.update(a.tobytes())
    return h.hexdigest()


def _scalar(where: str, data: dict[str, NDArray[Any]], key: str, kind: type) -> Any:
    """The 0-d entry ``key`` of numpy kind ``kind`` (np.str_, np.integer, np.floating) as a Python value."""
    if key not in data:
        raise ValueError(f"{where} has no {key!r} entry; expected a 0-d {kind.__name__} array")
    a = data[key]
    if a.ndim != 0 or not np.issubdtype(a.dtype, kind):
        raise ValueError(f"{where}: entry {key!r} is {a.dtype} of shape {a.shape}; expected a 0-d {kind.__name__}")
    return a.item()


def _real_array(
    where: str, data: dict[str, NDArray[Any]], key: str, ndim: int, low: float | None = None, increasing: bool = False
) -> Array:
    a = data[key]
    ok = a.ndim == ndim and np.issubdtype(a.dtype, np.floating) and bool(np.all(np.isfinite(a)))
    ok = ok and (low is None or bool(np.all(a >= low)))
    ok = ok and (not increasing or (a.size >= 2 and bool(np.all(np.diff(a) > 0))))
    if not ok:
        want = f"a finite {ndim}-D float array" + ("" if low is None else f" >= {low}")
        want += ", strictly increasing with >= 2 entries" if increasing else ""
        raise ValueError(f"{where}: entry {key!r} ({a.dtype}, shape {a.shape}) is not {want}")
    return a.astype(np.float64)


def _config(where: str, text: str) -> GenerationConfig:
    try:
        raw = json.loads(text)
    except (ValueError, RecursionError) as exc:
        raise ValueError(f"{where}: entry 'config' is not valid JSON ({type(exc).__name__}: {exc})") from exc
    fields = {f.name: f for f in dataclasses.fields(GenerationConfig)}
    if not isinstance(raw, dict) or set(raw) != set(fields):
        got = sorted(raw) if isinstance(raw, dict) else type(raw).__name__
        raise ValueError(f"{where}: entry 'config' has keys {got}; expected {sorted(fields)}")
    for name, value in raw.items():
        default = getattr(_DEFAULT_CONFIG, name)
        allowed: tuple[type, ...] = (int, float) if isinstance(default, float) else (type(default),)
        if isinstance(value, bool) is not isinstance(default, bool) or not isinstance(value, allowed):
            raise ValueError(
                f"{where}: entry 'config' field {name!r} = {value!r}; expected a {type(default).__name__}"
            )
    if raw["max_passes"] < 1 or raw["max_sets"] < 3:
        raise ValueError(f"{where}: entry 'config' has max_passes={raw['max_passes']}, max_sets={raw['max_sets']}; "
                         "expected >= 1 and >= 3")
    try:
        return GenerationConfig(**raw)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{where}: entry 'config' is invalid ({exc})") from exc


def _validated_fields(path: Path, data: dict[str, NDArray[Any]]) -> dict[str, Any]:
    """The constructor arguments of :class:`FIKMRuleBase` from a file's entries, all checked."""
    where = repr(str(path))
    fmt = data.get("format")
    if fmt is None or fmt.ndim != 0 or not np.issubdtype(fmt.dtype, np.str_) or fmt.item() != FORMAT:
        shown = None if fmt is None else (fmt.item() if fmt.ndim == 0 else f"array of shape {fmt.shape}")
        raise ValueError(f"{where} is not a FIKM rule base (format {shown!r}, expected {FORMAT!r})")
    version = _scalar(where, data, "version", np.integer)
    if version != FORMAT_VERSION:
        hint = " (version 1 had no checksum; regenerate it with generate_rule_base(dh))" if version == 1 else ""
        raise ValueError(
            f"{where} has rule-base format version {version}; this code reads version {FORMAT_VERSION}{hint}"
        )
    stored = _scalar(where, data, "sha256", np.str_)
    if stored != _digest(data):
        raise ValueError(
            f"{where}: checksum mismatch in entry 'sha256' (stored {stored!r}, computed {_digest(data)!r}); "
            "the file is corrupt or was modified"
        )
    index_arr = data.get("element_index")
    if index_arr is None or index_arr.ndim != 2 or not np.issubdtype(index_arr.dtype, np.integer):
        shown = None if index_arr is None else f"{index_arr.dtype} of shape {index_arr.shape}"
        raise ValueError(f"{where}: entry 'element_index' is {shown}; expected a 2-D integer array")
    index = index_arr.astype(np.int64)
    if np.any(index < -1) or np.any(index >= index.size):
        raise ValueError(
            f"{where}: entry 'element_index' = {index.tolist()}; expected values in [-1, {index.size - 1}]"
        )
    n_el = int(index.max()) + 1 if index.size else 0
    expected = {*_BASE_KEYS, *(f"e{k}_{p}" for k in range(n_el) for p in ("dr", "j", "w", "meta"))}
    if set(data) != expected:
        raise ValueError(
            f"{where}: entries missing {sorted(expected - set(data))}, unexpected {sorted(set(data) - expected)} "
            f"(element_index refers to {n_el} element models)"
        )
    dh_params = _real_array(where, data, "dh_params", 2)
    bounds = _real_array(where, data, "bounds", 2, low=0.0)
    if dh_params.shape[0] != 4 or dh_params.shape[1] < 1 or bounds.shape[1] != dh_params.shape[1]:
        raise ValueError(
            f"{where}: entries 'dh_params' {dh_params.shape} and 'bounds' {bounds.shape}; "
            "expected (4, n) and (task_dim, n)"
        )
    used = np.unique(index[index >= 0])
    if index.shape != bounds.shape or not np.array_equal(index < 0, bounds <= 0) or used.size != n_el:
        raise ValueError(
            f"{where}: entry 'element_index' = {index.tolist()}; expected shape {bounds.shape}, -1 exactly where "
            f"'bounds' is 0, every model 0..{n_el - 1} used"
        )
    elements = []
    for k in range(n_el):
        dr = _real_array(where, data, f"e{k}_dr", 1, increasing=True)
        jc = _real_array(where, data, f"e{k}_j", 1, increasing=True)
        w = _real_array(where, data, f"e{k}_w", 2)
        meta = _real_array(where, data, f"e{k}_meta", 1, low=0.0)
        if w.shape != (dr.size, jc.size) or meta.shape != (5,):
            raise ValueError(
                f"{where}: entries 'e{k}_w' {w.shape}, 'e{k}_meta' {meta.shape}; expected {(dr.size, jc.size)} and (5,)"
            )
        j_max, e_inf, passes, gen_t, conv = meta.tolist()
        if j_max <= 0 or passes != int(passes) or conv not in (0.0, 1.0) or not np.allclose(
            bounds[index == k], j_max, rtol=1e-9, atol=0.0
        ):
            raise ValueError(
                f"{where}: entry 'e{k}_meta' = {meta.tolist()}; expected [J_max > 0 equal to its 'bounds', "
                "e_inf, integer passes, time, converged 0 or 1]"
            )
        elements.append(ElementModel(j_max, dr, jc, w, e_inf, int(passes), gen_t, bool(conv)))
    gen_time = _scalar(where, data, "generation_time", np.floating)
    if not (np.isfinite(gen_time) and gen_time >= 0):
        raise ValueError(f"{where}: entry 'generation_time' = {gen_time!r}; expected a finite number >= 0 [s]")
    config = _config(where, _scalar(where, data, "config", np.str_))
    return {"dh_params": dh_params, "config": config, "bounds": bounds, "element_index": index,
            "elements": tuple(elements), "generation_time": float(gen_time)}


def generate_rule_base(dh: DHTable, config: GenerationConfig = _DEFAULT_CONFIG) -> FIKMRuleBase:
    """Generate the FIKM rule base of ``dh`` from its DH parameters alone (seed Fig. 2).

    Element models are cached per (J_max, config) within the process, so arms sharing link lengths
    (and repeated calls) do not regenerate them.
    """
    t0 = time.perf_counter()
    bounds = jacobian_bounds(dh)
    index = -np.ones(bounds.shape, dtype=np.int64)
    distinct: list[float] = []
    for (i, j), b in np.ndenumerate(bounds):
        if b <= 0:
            continue
        hit = [k for k, v in enumerate(distinct) if abs(v - b) <= 1e-12 * max(1.0, b)]
        if not hit:
            distinct.append(float(b))
        index[i, j] = hit[0] if hit else len(distinct) - 1
    elements = []
    for b in distinct:
        key = (round(b, 12), config)
        if key not in _CACHE:
            _CACHE[key] = generate_element_model(b, config)
        elements.append(_CACHE[key])
    return FIKMRuleBase(_dh_array(dh), config, bounds, index, tuple(elements), time.perf_counter() - t0)

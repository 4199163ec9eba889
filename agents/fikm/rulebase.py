"""The generated FIKM rule base of an arm: one fuzzy model per Jacobian element (seed 000, Fig. 2).

:func:`generate_rule_base` runs the generation of :mod:`agents.fikm.generation` for every element of
the position Jacobian of a :class:`~fuzzy_envs.robots.dh.DHTable` (elements with equal J_max share one
model; elements that are identically zero get none).  A rule base can be

* evaluated (the *direct* scheme, eqs. 4, 15): dθ_ij = FM_ij(dr_i, J_ij) for all i, j at once,
* printed as the seed's Table II (:meth:`FIKMRuleBase.table`),
* saved and loaded (:meth:`FIKMRuleBase.save`, :meth:`FIKMRuleBase.load`): a versioned ``.npz``,
  written through a temporary file and an atomic rename; a file of another format/version, a corrupt
  file or one generated for different DH parameters raises ``ValueError``.
"""

from __future__ import annotations

import dataclasses
import json
import os
import time
import zipfile
from dataclasses import dataclass
from pathlib import Path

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
FORMAT_VERSION = 1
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
        """Write a versioned ``.npz`` atomically (temporary file in the same folder, then rename)."""
        path = Path(path)
        if path.suffix != ".npz":
            raise ValueError(f"rule-base path {str(path)!r} must end in '.npz'")
        arrays: dict[str, Array] = {
            "format": np.array(FORMAT),
            "version": np.array(FORMAT_VERSION),
            "dh_params": self.dh_params,
            "config": np.array(json.dumps(dataclasses.asdict(self.config))),
            "bounds": self.bounds,
            "element_index": self.element_index,
            "generation_time": np.array(self.generation_time),
        }
        for k, e in enumerate(self.elements):
            arrays[f"e{k}_dr"], arrays[f"e{k}_j"], arrays[f"e{k}_w"] = e.dr_centers, e.j_centers, e.weights
            arrays[f"e{k}_meta"] = np.array(
                [e.j_max, e.inference_error, e.passes, e.generation_time, float(e.converged)]
            )
        with atomic_path(path) as tmp, open(tmp, "wb") as fh:
            np.savez(fh, **arrays)
        return path

    @classmethod
    def load(cls, path: str | os.PathLike[str], dh: DHTable | None = None) -> FIKMRuleBase:
        """Read a file written by :meth:`save`; with ``dh``, also check it was generated for that arm."""
        path = Path(path)
        try:
            with np.load(path, allow_pickle=False) as f:
                data = {k: f[k] for k in f.files}
        except (OSError, ValueError, zipfile.BadZipFile, EOFError) as exc:
            raise ValueError(f"{str(path)!r} is not a readable FIKM rule-base .npz file: {exc}") from exc
        if str(data.get("format", "")) != FORMAT:
            raise ValueError(
                f"{str(path)!r} is not a FIKM rule base (format {data.get('format')!r}, expected {FORMAT!r})"
            )
        if int(data["version"]) != FORMAT_VERSION:
            raise ValueError(
                f"{str(path)!r} has rule-base format version {int(data['version'])}; "
                f"this code reads version {FORMAT_VERSION}"
            )
        try:
            index = data["element_index"].astype(np.int64)
            elements = []
            for k in range(int(index.max()) + 1 if index.size else 0):
                j_max, e_inf, passes, gen_t, conv = data[f"e{k}_meta"].tolist()
                elements.append(
                    ElementModel(
                        j_max, data[f"e{k}_dr"], data[f"e{k}_j"], data[f"e{k}_w"], e_inf, int(passes), gen_t, bool(conv)
                    )
                )
            rb = cls(
                data["dh_params"],
                GenerationConfig(**json.loads(str(data["config"]))),
                data["bounds"],
                index,
                tuple(elements),
                float(data["generation_time"]),
            )
        except (KeyError, TypeError, ValueError) as exc:
            raise ValueError(f"{str(path)!r} is a corrupt FIKM rule-base file: {exc}") from exc
        if dh is not None and not rb.matches(dh):
            raise ValueError(
                f"{str(path)!r} was generated for other DH parameters than {dh.name!r}; "
                "regenerate it with generate_rule_base(dh)"
            )
        return rb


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

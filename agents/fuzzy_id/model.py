"""The fitted fuzzy inverse dynamics of seed 001 as a :class:`fuzzy_envs.policy.DynamicsModel`.

One MISO rule base per actuator output (§1.2: a MIMO system with independent outputs is a set of
MISO systems); the candidate inputs of every output are x = [q, q̇, q̈] of all n joints (3n
candidates; the seed: 12 for 4 joints). ``inverse_dynamics`` evaluates all rule bases on a batch.

Residual mode (seed 001, eq. 4: F = F̂ + F̃): ``fit_residual(nominal, …)`` identifies the part
τ − τ_nominal that a nominal model misses, and ``inverse_dynamics`` returns τ_nominal + τ̃_fuzzy.

The split of τ̂ into M, C q̇, g and friction is not unique for a fuzzy model; here (documented
choice, consistent at q̈ = 0): ``gravity(q) = τ̂(q, 0, 0)``, ``coriolis(q, q̇) = τ̂(q, q̇, 0) − τ̂(q, 0, 0)``
(so it *includes* velocity-dependent friction of the fuzzy part), ``friction`` is zero for the
fuzzy part, and ``mass_matrix(q)`` is the central difference ∂τ̂/∂q̈ at (q, 0, 0) with a step of
``FD_STEP_FRACTION`` × the standard deviation of each q̈_j in the fit data — trapezoidal sets are
piecewise linear, so an infinitesimal step would only see a local (often zero) slope. The result
is symmetrised; it need not be positive definite. In residual mode every part is the nominal
model's part (or a finite difference of its ``inverse_dynamics`` if it lacks one) plus the fuzzy part.
"""

from __future__ import annotations

import hashlib
from collections.abc import Sequence
from dataclasses import asdict
from pathlib import Path
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from agents.fuzzy_id.io import ModelFile, read_model, write_model
from agents.fuzzy_id.miso import FitSettings, MisoFuzzyModel, MisoReport, fit_miso
from agents.fuzzy_id.preprocess import split_indices
from agents.fuzzy_id.rules import tune_weights_online

Array = NDArray[np.float64]
FD_STEP_FRACTION = 0.1
"""Finite-difference step of ``mass_matrix`` as a fraction of std(q̈_j) of the fit data."""


class InverseDynamicsLike(Protocol):
    """Anything with ``inverse_dynamics(q, qd, qdd) -> τ`` (a nominal model for residual mode)."""

    def inverse_dynamics(self, q: Array, qd: Array, qdd: Array) -> Array: ...


def nrmse(y_true: Array, y_pred: Array) -> Array:
    """Normalised RMS error per output: RMS(y − ŷ) / std(y) (0 = perfect, 1 = predicting the mean)."""
    err = np.sqrt(np.mean((np.asarray(y_true) - np.asarray(y_pred)) ** 2, axis=0))
    return np.asarray(err / np.fmax(np.std(y_true, axis=0), 1e-300))


def data_summary(q: Array, qd: Array, qdd: Array, tau: Array) -> dict[str, Any]:
    """SHA-256 and ranges of the fit data (stored in the model file for provenance)."""
    h = hashlib.sha256()
    for a in (q, qd, qdd, tau):
        h.update(np.ascontiguousarray(a, dtype=np.float64).tobytes())
    return {
        "sha256": h.hexdigest(),
        "n_samples": int(q.shape[0]),
        "x_min": np.concatenate([q, qd, qdd], axis=1).min(axis=0).tolist(),
        "x_max": np.concatenate([q, qd, qdd], axis=1).max(axis=0).tolist(),
        "tau_std": np.std(tau, axis=0).tolist(),
    }


def _check_states(n_dof: int, **arrays: Array) -> tuple[Array, ...]:
    out = []
    for name, a in arrays.items():
        arr = np.asarray(a, dtype=np.float64)
        if arr.ndim == 0 or arr.shape[-1] != n_dof:
            raise ValueError(f"{name} of shape {arr.shape}: the last axis must have n_dof={n_dof} entries")
        out.append(arr)
    return tuple(out)


class FuzzyInverseDynamics:
    """Fuzzy-logic inverse dynamic model (seed 001), one weighted rule base per actuator output.

    Construct with :meth:`fit`, :meth:`fit_residual` or :meth:`load`. States are ``(n,)`` or
    ``(..., n)`` arrays of q [rad], q̇ [rad/s], q̈ [rad/s²]; torques [N·m] (or N for wires) are
    ``(..., n_outputs)``.
    """

    def __init__(
        self,
        models: Sequence[MisoFuzzyModel],
        n_dof: int,
        fd_step: Array,
        *,
        settings: FitSettings | None = None,
        nominal_model: InverseDynamicsLike | None = None,
        residual: bool = False,
        reports: Sequence[MisoReport] = (),
        summary: dict[str, Any] | None = None,
        validation_nrmse: Array | None = None,
    ) -> None:
        if residual and nominal_model is None:
            raise ValueError("residual=True needs a nominal_model with inverse_dynamics(q, qd, qdd)")
        if int(n_dof) != n_dof or n_dof < 1:
            raise ValueError(f"n_dof={n_dof!r}: must be an integer ≥ 1")
        self.models = list(models)
        self.n_dof = int(n_dof)
        self.fd_step = np.asarray(fd_step, dtype=np.float64)
        self.settings = settings if settings is not None else FitSettings()
        self.nominal_model = nominal_model
        self.residual = bool(residual)
        self.reports = list(reports)
        self.summary = dict(summary or {})
        self.validation_nrmse = None if validation_nrmse is None else np.asarray(validation_nrmse, float)

    # ------------------------------------------------------------------ fitting
    @classmethod
    def fit(
        cls,
        q: Array,
        qd: Array,
        qdd: Array,
        tau: Array,
        settings: FitSettings | None = None,
        *,
        _nominal: InverseDynamicsLike | None = None,
    ) -> FuzzyInverseDynamics:
        """Identify the model from (preprocessed) data (seed 001, §2.2, Fig. 2).

        Args:
            q, qd, qdd: joint states ``(N, n)``, e.g. from
                :func:`agents.fuzzy_id.preprocess.prepare_identification_data`.
            tau: measured actuator torques/forces ``(N, n_outputs)``.
            settings: identification settings (default :class:`FitSettings`).

        The data are split (structure / tuning / validation) by ``settings``; the validation NRMSE
        per output is kept in ``validation_nrmse``.
        """
        settings = settings if settings is not None else FitSettings()
        q2 = np.atleast_2d(np.asarray(q, dtype=np.float64))
        n = q2.shape[-1]
        q2, qd2, qdd2 = _check_states(n, q=q2, qd=qd, qdd=qdd)
        tau2 = np.asarray(tau, dtype=np.float64)
        tau2 = tau2[:, None] if tau2.ndim == 1 else tau2
        if not (q2.ndim == qd2.ndim == qdd2.ndim == tau2.ndim == 2):
            raise ValueError(f"q, qd, qdd, tau must be 2-D (N, ·) arrays; got q of shape {q2.shape}")
        if not q2.shape[0] == qd2.shape[0] == qdd2.shape[0] == tau2.shape[0]:
            raise ValueError(
                f"sample counts differ: q {q2.shape[0]}, qd {qd2.shape[0]}, "
                f"qdd {qdd2.shape[0]}, tau {tau2.shape[0]}; they must be equal"
            )
        for name, a in (("q", q2), ("qd", qd2), ("qdd", qdd2), ("tau", tau2)):
            if not np.all(np.isfinite(a)):
                raise ValueError(f"{name} contains non-finite values (NaN or inf); clean the data first")
        if settings.inputs is not None and len(settings.inputs) != tau2.shape[1]:
            raise ValueError(
                f"settings.inputs has {len(settings.inputs)} entries; need one per output ({tau2.shape[1]})"
            )
        summary = data_summary(q2, qd2, qdd2, tau2)
        target = tau2 - _nominal.inverse_dynamics(q2, qd2, qdd2) if _nominal is not None else tau2
        x = np.concatenate([q2, qd2, qdd2], axis=1)
        i_s, i_t, i_v = split_indices(
            x.shape[0], settings.fractions, seed=settings.seed, block_size=settings.block_size
        )
        if min(i_s.size, i_t.size) < 10:
            raise ValueError(f"{x.shape[0]} samples leave too few for structure/tuning sets; need more data")
        models, reports = [], []
        for k in range(target.shape[1]):  # one MISO model per actuator output (§1.2)
            fixed = None if settings.inputs is None else settings.inputs[k]
            mdl, rep = fit_miso(x[i_s], target[i_s, k], x[i_t], target[i_t, k], settings, fixed)
            models.append(mdl)
            reports.append(rep)
        fd_step = FD_STEP_FRACTION * np.fmax(np.std(qdd2[i_s], axis=0), 1e-6)
        out = cls(
            models,
            n,
            fd_step,
            settings=settings,
            nominal_model=_nominal,
            residual=_nominal is not None,
            reports=reports,
            summary=summary,
        )
        if i_v.size:
            out.validation_nrmse = nrmse(tau2[i_v], out.inverse_dynamics(q2[i_v], qd2[i_v], qdd2[i_v]))
        return out

    @classmethod
    def fit_residual(
        cls,
        nominal_model: InverseDynamicsLike,
        q: Array,
        qd: Array,
        qdd: Array,
        tau: Array,
        settings: FitSettings | None = None,
    ) -> FuzzyInverseDynamics:
        """Identify τ̃ = τ − τ_nominal (eq. 4); the model then predicts τ_nominal + τ̃_fuzzy."""
        if not callable(getattr(nominal_model, "inverse_dynamics", None)):
            raise ValueError(f"nominal_model={nominal_model!r}: needs a method inverse_dynamics(q, qd, qdd)")
        return cls.fit(q, qd, qdd, tau, settings, _nominal=nominal_model)

    # --------------------------------------------------------------- evaluation
    @property
    def n_outputs(self) -> int:
        """Number of actuator outputs (MISO models)."""
        return len(self.models)

    def fuzzy_torque(self, q: Array, qd: Array, qdd: Array) -> Array:
        """Output of the rule bases alone (eq. 10 per output) ``(..., n_outputs)``."""
        q, qd, qdd = _check_states(self.n_dof, q=q, qd=qd, qdd=qdd)
        q, qd, qdd = np.broadcast_arrays(q, qd, qdd)
        x = np.concatenate([q, qd, qdd], axis=-1)
        return np.stack([mdl.predict(x) for mdl in self.models], axis=-1)

    def predict_torque(self, q: Array, qd: Array, qdd: Array) -> Array:
        """Predicted actuator torques ``(..., n_outputs)``; nominal + fuzzy in residual mode."""
        tau = self.fuzzy_torque(q, qd, qdd)
        if self.residual:
            assert self.nominal_model is not None
            tau = tau + np.asarray(self.nominal_model.inverse_dynamics(q, qd, qdd))
        return tau

    def inverse_dynamics(self, q: Array, qd: Array, qdd: Array) -> Array:
        """τ̂(q, q̇, q̈) [N·m] — the ``DynamicsModel`` name of :meth:`predict_torque`."""
        return self.predict_torque(q, qd, qdd)

    def _nominal(self, name: str, *args: Array) -> Array | None:
        if not self.residual:
            return None
        fn = getattr(self.nominal_model, name, None)
        return np.asarray(fn(*args)) if callable(fn) else None

    def _fd_mass(self, fn: Any, q: Array) -> Array:
        q = np.asarray(q, dtype=np.float64)
        eye = np.eye(self.n_dof) * self.fd_step  # (n, n): row j is the step on q̈_j
        qb = np.broadcast_to(q[..., None, :], (*q.shape[:-1], self.n_dof, self.n_dof))
        zero = np.zeros_like(qb)
        jac = (fn(qb, zero, zero + eye) - fn(qb, zero, zero - eye)) / (2.0 * self.fd_step[:, None])
        mass = np.swapaxes(jac, -1, -2)  # (..., n_out, n): column j = ∂τ/∂q̈_j
        return 0.5 * (mass + np.swapaxes(mass, -1, -2)) if mass.shape[-1] == mass.shape[-2] else mass

    def mass_matrix(self, q: Array) -> Array:
        """M̂(q) = ∂τ̂/∂q̈ at (q, 0, 0) by central differences, symmetrised ``(..., n, n)`` [kg·m²]."""
        (q,) = _check_states(self.n_dof, q=q)
        fuzzy = self._fd_mass(self.fuzzy_torque, q)
        if not self.residual:
            return fuzzy
        nominal = self._nominal("mass_matrix", q)
        if nominal is None:
            assert self.nominal_model is not None
            nominal = self._fd_mass(self.nominal_model.inverse_dynamics, q)
        return nominal + fuzzy

    def gravity(self, q: Array) -> Array:
        """ĝ(q) = τ̂(q, 0, 0) of the fuzzy part (+ nominal gravity) ``(..., n_outputs)`` [N·m]."""
        (q,) = _check_states(self.n_dof, q=q)
        zero = np.zeros_like(q)
        g = self.fuzzy_torque(q, zero, zero)
        nominal = self._nominal("gravity", q)
        if self.residual and nominal is None:
            assert self.nominal_model is not None
            nominal = np.asarray(self.nominal_model.inverse_dynamics(q, zero, zero)) - self._nominal_friction(
                zero
            )
        return g if nominal is None else g + nominal

    def _nominal_friction(self, qd: Array) -> Array:
        f = self._nominal("friction", qd)
        return np.zeros((*qd.shape[:-1], self.n_outputs)) if f is None else f

    def coriolis(self, q: Array, qd: Array) -> Array:
        """Ĉ(q, q̇) q̇ = τ̂(q, q̇, 0) − τ̂(q, 0, 0) of the fuzzy part (incl. its velocity friction)."""
        q, qd = _check_states(self.n_dof, q=q, qd=qd)
        q, qd = np.broadcast_arrays(q, qd)
        zero = np.zeros_like(q)
        c = self.fuzzy_torque(q, qd, zero) - self.fuzzy_torque(q, zero, zero)
        if not self.residual:
            return c
        nominal = self._nominal("coriolis", q, qd)
        if nominal is None:
            assert self.nominal_model is not None
            idyn = self.nominal_model.inverse_dynamics
            nominal = np.asarray(idyn(q, qd, zero)) - np.asarray(idyn(q, zero, zero))
            nominal = nominal - self._nominal_friction(qd) + self._nominal_friction(zero)
        return c + nominal

    def friction(self, qd: Array) -> Array:
        """f̂(q̇): zero for the fuzzy part (lumped into :meth:`coriolis`); the nominal friction if residual."""
        (qd,) = _check_states(self.n_dof, qd=qd)
        return self._nominal_friction(qd)

    # ------------------------------------------------------------------ online
    def adapt(self, q: Array, qd: Array, qdd: Array, tau: Array, learning_rate: float = 0.01) -> Array:
        """Online rule-weight update (eq. 13 with N = 1) on consecutive samples, in time order.

        Args:
            q, qd, qdd: states ``(N, n)`` (or one state ``(n,)``).
            tau: measured torques ``(N, n_outputs)`` (or ``(n_outputs,)``).
            learning_rate: α in (0, 1] on the normalised outputs.

        Returns:
            Prediction errors τ − τ̂ before each update ``(N, n_outputs)``.
        """
        q, qd, qdd = (np.atleast_2d(a) for a in _check_states(self.n_dof, q=q, qd=qd, qdd=qdd))
        tau2 = np.atleast_2d(np.asarray(tau, dtype=np.float64))
        if tau2.shape != (q.shape[0], self.n_outputs):
            raise ValueError(f"tau of shape {tau2.shape}: need ({q.shape[0]}, {self.n_outputs})")
        target = tau2
        if self.residual:
            assert self.nominal_model is not None
            target = tau2 - np.asarray(self.nominal_model.inverse_dynamics(q, qd, qdd))
        x = np.concatenate([q, qd, qdd], axis=-1)
        errors = np.empty_like(target)
        for k, mdl in enumerate(self.models):
            w, errors[:, k] = tune_weights_online(
                mdl.rule_outputs(x) / mdl.scale,
                target[:, k] / mdl.scale,
                mdl.weights,
                learning_rate=learning_rate,
            )
            self.models[k] = mdl.with_weights(w)
            errors[:, k] *= mdl.scale
        return errors

    # --------------------------------------------------------------------- I/O
    def save(self, path: str | Path) -> Path:
        """Write the model to a versioned ``.npz`` file (atomically); see :mod:`agents.fuzzy_id.io`."""
        return write_model(
            path,
            ModelFile(
                models=tuple(self.models),
                n_dof=self.n_dof,
                fd_step=self.fd_step,
                settings=self.settings,
                residual=self.residual,
                summary=self.summary,
                validation_nrmse=self.validation_nrmse,
            ),
        )

    @classmethod
    def load(
        cls, path: str | Path, *, nominal_model: InverseDynamicsLike | None = None, n_dof: int | None = None
    ) -> FuzzyInverseDynamics:
        """Read a model written by :meth:`save` (``ValueError`` on any inconsistency, see
        :mod:`agents.fuzzy_id.io`); ``nominal_model`` is required for residual models (it is not
        serialised), ``n_dof`` if given is the number of joints the caller expects."""
        file = read_model(path, n_dof=n_dof)
        if file.residual and nominal_model is None:
            raise ValueError(f"{path}: holds a residual model; pass the nominal_model it was fitted on")
        return cls(
            file.models,
            file.n_dof,
            file.fd_step,
            settings=file.settings,
            nominal_model=nominal_model if file.residual else None,
            residual=file.residual,
            summary=file.summary,
            validation_nrmse=file.validation_nrmse,
        )

    def settings_dict(self) -> dict[str, Any]:
        """The fit settings as plain JSON-able data."""
        return asdict(self.settings)

    def __repr__(self) -> str:
        rules = [m.n_rules for m in self.models]
        return (
            f"FuzzyInverseDynamics(n_dof={self.n_dof}, n_outputs={self.n_outputs}, "
            f"rules={rules}, residual={self.residual})"
        )

"""Fuzzy model-based adaptive robust control of the wire-actuated digger (seed 001, §2.2 and its ref. [15]).

The seed validates its identified fuzzy inverse dynamics "as a model-based component of the
proposed control methodology of [15]" and reports that "the main part of the control input was
produced by the fuzzy inverse dynamic model". [15] is not reproduced in the seed, so this module
implements the standard structure it names — model-based feed-forward + error-based PD + a
robust (boundary-layer sliding) term, with online adaptation of the model's rule weights:

    u = u_model + D(q) [ K_p e + K_d ė + K_s tanh(s / φ) ],    s = ė + Λ e,   e = q_d − q,

* ``u_model`` — the model at the desired motion (q_d, q̇_d, q̈_d) ("desired compensation": noise-
  free model inputs; the fuzzy model's main inputs are velocities and accelerations, which the
  test-bed cannot measure well). A model with five outputs (the seed's fuzzy model: joint 1,
  joint 2, wire 1–3 actuator torques) gives actuator torques directly; a joint-space model (four
  outputs, e.g. the analytic :class:`~fuzzy_envs.robots.wire_digger.WireDiggerModel`) is mapped to
  actuators through the tension distribution.
* ``D(q)`` maps joint-space feedback torques to actuators: joints 1, 2 directly; q4, q5 through the
  minimum-norm wire tensions ΔT = A⁺ τ₄₅ (A = −J_w[:, 2:]ᵀ), after which all tensions are lifted
  along the positive null vector of A to at least the pre-tension (never a negative tension).
* adaptation — if the model has ``adapt`` (:class:`agents.fuzzy_id.FuzzyInverseDynamics`), every
  ``adapt_every`` steps its rule weights take gradient steps (seed eq. 13, N = 1 per sample) toward
  the actuator inputs actually applied at the desired states — the error-based part is gradually
  absorbed by the model (a desired-compensation adaptive law). The model is copied at ``reset`` so
  episodes are independent.

``law="ctc"`` instead evaluates the model at the measured state with the outer-loop acceleration
(computed torque, seed 004 eq. 2.2 form): u = Φ(model(q, q̇, q̈_d + K_v ė + K_p e)), no robust term.

Gains (:func:`default_gains`) follow from the nominal inertia at the excitation centre: K_p = M_jj ω²,
K_d = 2 ζ ω M_jj with ω = (20, 20, 20, 30) rad/s, ζ = 1 (the light scoop joint gets a higher
bandwidth), Λ = 10 1/s, K_s = 2 % of each joint's nominal gravity-plus-inertia scale.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

from fuzzy_envs import validation as check
from fuzzy_envs.controller import Controller
from fuzzy_envs.policy import observation_fields, observation_size
from fuzzy_envs.robots.wire_digger import WireDiggerModel, feedback_gains, wire_torque_map
from fuzzy_envs.tasks.digger_references import EXCITATION_CENTER
from fuzzy_envs.validation import all_finite

Array = NDArray[np.float64]
FIELDS = ("q", "qd", "q_ref", "qd_ref", "qdd_ref")
LAWS = ("robust", "ctc")
HOME = np.asarray(EXCITATION_CENTER, float)  # the excitation centre [rad]


def default_gains(geometry: WireDiggerModel) -> dict[str, Array]:
    """K_p [N·m/rad], K_d [N·m·s/rad], K_s [N·m], Λ [1/s] and the CTC K_p [1/s²], K_v [1/s] (module doc;
    K_p, K_d and the CTC gains are :func:`~fuzzy_envs.robots.wire_digger.feedback_gains` at :data:`HOME`)."""
    m_diag = np.diag(geometry.mass_matrix(HOME))
    scale = np.abs(geometry.gravity(HOME)) + m_diag * 10.0  # ~ holding + 10 rad/s² torque
    return {**feedback_gains(m_diag), "ks": 0.02 * scale, "lam": np.full(4, 10.0)}


class ActuatorNominalModel:
    """The analytic model in the seed's output space: the five actuator torques (joint 1, joint 2
    [N·m], wire drums 1–3 [N·m]) of a motion, via the tension distribution with the pre-tension
    of ``geometry`` — the nominal model that a residual fuzzy model (eq. 4) is fitted on."""

    n_outputs = 5

    def __init__(self, geometry: WireDiggerModel) -> None:
        self.geometry = geometry
        self.n_dof = geometry.n_dof

    def inverse_dynamics(self, q: Array, qd: Array, qdd: Array) -> Array:
        """Actuator torques ``(..., 5)`` [N·m] for states ``(..., 4)``."""
        return self.geometry.actuator_inverse_dynamics(q, qd, qdd)


class FuzzyModelBasedController(Controller):
    """The seed-001 controller as a :class:`~fuzzy_envs.policy.Policy` for ``WireDigger*-v0``.

    Stateful (the adapted model copy and the episode's statistics): ``predict``
    (:class:`fuzzy_envs.controller.Controller`'s) takes ``(obs_dim,)`` or ``(1, obs_dim)`` and returns
    the five actuator torques [N·m] (joints 1, 2, wire drums 1–3), clipped to the bounds; a true
    ``episode_start`` calls :meth:`reset` first.

    Args:
        model: inverse dynamics with ``inverse_dynamics(q, q̇, q̈)`` returning 5 actuator torques
            (fuzzy model) or 4 joint torques (analytic model); ``None`` — feedback only (PD +
            robust term with the wires at pre-tension): the "same feedback without the model".
        geometry: the robot's :class:`WireDiggerModel` (wire Jacobian, drum radii, pre-tension).
        obs_layout, action_low, action_high: from the env.
        law: ``"robust"`` (default, the seed's structure) or ``"ctc"``.
        kp, kd, ks, lam, ctc_kp, ctc_kv, boundary: gains (defaults :func:`default_gains`),
            ``boundary`` φ [rad/s] of the robust term.
        adapt_every: steps between rule-weight updates (0: no adaptation); ``learning_rate`` α.
    """

    stateful = True
    #: feedback gains (set from the arguments or :func:`default_gains`, per joint, shape (4,))
    kp: Array
    kd: Array
    ks: Array
    lam: Array
    ctc_kp: Array
    ctc_kv: Array

    def __init__(
        self,
        model: Any,
        geometry: WireDiggerModel,
        obs_layout: Mapping[str, slice],
        action_low: Array,
        action_high: Array,
        *,
        law: str = "robust",
        kp: Any = None,
        kd: Any = None,
        ks: Any = None,
        lam: Any = None,
        ctc_kp: Any = None,
        ctc_kv: Any = None,
        boundary: float = 0.05,
        adapt_every: int = 0,
        learning_rate: float = 0.01,
    ) -> None:
        if law not in LAWS:
            raise ValueError(f"law must be one of {LAWS}, got {law!r}")
        if model is not None and not callable(getattr(model, "inverse_dynamics", None)):
            raise TypeError(f"model must have inverse_dynamics(q, qd, qdd) or be None, got {type(model).__name__}")
        if not isinstance(geometry, WireDiggerModel):
            raise TypeError(f"geometry must be a WireDiggerModel, got {type(geometry).__name__}")
        missing = [f for f in FIELDS if f not in obs_layout]
        if missing:
            raise KeyError(f"observation layout lacks {missing}; has {list(obs_layout)}")
        if not isinstance(adapt_every, int) or adapt_every < 0:
            raise ValueError(f"adapt_every must be an int >= 0 (steps), got {adapt_every!r}")
        if adapt_every and not callable(getattr(model, "adapt", None)):
            raise ValueError("adapt_every > 0 needs a model with adapt(q, qd, qdd, tau) (a FuzzyInverseDynamics)")
        if not (np.isfinite(boundary) and boundary > 0):
            raise ValueError(f"boundary must be > 0 [rad/s], got {boundary!r}")
        self.law, self.geometry, self.obs_layout = law, geometry, dict(obs_layout)
        low, high = np.asarray(action_low, float), np.asarray(action_high, float)
        if low.shape != (5,) or high.shape != (5,):
            raise ValueError(f"action bounds must have shape (5,), got {low.shape} and {high.shape}")
        super().__init__(observation_size(self.obs_layout, FIELDS), 5, low, high)
        gains = default_gains(geometry)
        given = {"kp": kp, "kd": kd, "ks": ks, "lam": lam, "ctc_kp": ctc_kp, "ctc_kv": ctc_kv}
        for name, value in given.items():
            setattr(self, name, check.per_joint(name, gains[name] if value is None else value, 4, 0.0))
        self.boundary = float(boundary)
        self.adapt_every, self.learning_rate = adapt_every, float(learning_rate)
        self._model0 = model
        outputs = getattr(model, "n_outputs", 4) if model is not None else 0
        if model is not None and outputs not in (4, 5):
            raise ValueError(f"model must have 4 (joint) or 5 (actuator) outputs, has {outputs}")
        self.actuator_model = outputs == 5
        self.reset()

    @classmethod
    def from_env(cls, env: Any, model: Any = "nominal", **overrides: Any) -> FuzzyModelBasedController:
        """Controller for a ``WireDigger*-v0`` env; ``model`` a fitted model, ``"nominal"`` (the env's
        analytic nominal model) or ``None`` (feedback only)."""
        base = env.unwrapped
        geometry = base.nominal_model()
        if isinstance(model, str):
            if model != "nominal":
                raise ValueError(f"model must be a DynamicsModel, 'nominal' or None, got {model!r}")
            model = geometry
        kwargs: dict[str, Any] = {
            "model": model,
            "geometry": geometry,
            "obs_layout": base.obs_layout,
            "action_low": base.action_space.low,
            "action_high": base.action_space.high,
        }
        kwargs.update(overrides)
        return cls(**kwargs)

    def reset(self) -> None:
        """New episode: a fresh copy of the model (adaptation restarts) and zeroed statistics."""
        self.model = copy.deepcopy(self._model0) if self.adapt_every else self._model0
        self._buffer: list[Array] = []
        self.abs_model = np.zeros(5)
        self.abs_feedback = np.zeros(5)
        self.steps = 0

    # --- mapping joint torques to actuators -----------------------------------------------------
    def _to_actuators(self, q: Array, u_base: Array, tau_fb: Array) -> tuple[Array, Array]:
        """(u_base + D(q) τ_fb with every wire at ≥ the pre-tension, the pure feedback part)."""
        geo = self.geometry
        amap = wire_torque_map(geo.wire_jacobian(q))
        (a0, a1, a2), (b0, b1, b2) = amap.tolist()
        g00, g01, g11 = a0 * a0 + a1 * a1 + a2 * a2, a0 * b0 + a1 * b1 + a2 * b2, b0 * b0 + b1 * b1 + b2 * b2
        det = g00 * g11 - g01 * g01
        y0, y1 = (g11 * tau_fb[2] - g01 * tau_fb[3]) / det, (g00 * tau_fb[3] - g01 * tau_fb[2]) / det
        d_tension = np.array([a0 * y0 + b0 * y1, a1 * y0 + b1 * y1, a2 * y0 + b2 * y1])
        null = np.cross(amap[0], amap[1])
        null = null / np.linalg.norm(null) * (1.0 if null.sum() > 0 else -1.0)
        tension = u_base[2:] / geo.drum_radius + d_tension
        lift = max(0.0, float(np.max((geo.t_min - tension) / np.fmax(null, 1e-9))))
        tension = tension + lift * null
        u = np.concatenate([u_base[:2] + tau_fb[:2], tension * geo.drum_radius])
        return u, u - u_base

    def _model_actuators(self, q: Array, qd: Array, qdd: Array) -> Array:
        if self.model is None:
            return np.concatenate([np.zeros(2), np.full(3, self.geometry.t_min) * self.geometry.drum_radius])
        tau = np.asarray(self.model.inverse_dynamics(q, qd, qdd), float)
        return tau if self.actuator_model else self.geometry.actuator_inputs(q, tau)

    # --- the control law -----------------------------------------------------------------------
    def _act(self, obs: NDArray[Any], values: list[float]) -> Array:
        """Actuator torques ``(5,)`` [N·m] for one observation, already clipped: the episode's
        statistics and the adaptation record the input actually applied. ``ValueError`` if the law
        or the model overflows on it; nothing is recorded or adapted then."""
        q, qd, q_ref, qd_ref, qdd_ref = observation_fields(obs, self.obs_layout, FIELDS)
        e, de = q_ref - q, qd_ref - qd
        try:
            if self.law == "ctc":
                v = qdd_ref + self.ctc_kv * de + self.ctc_kp * e
                u_model = self._model_actuators(q, qd, v)
                u, _ = self._to_actuators(q, u_model, np.zeros(4))
            else:
                u_model = self._model_actuators(q_ref, qd_ref, qdd_ref)
                s = de + self.lam * e
                tau_fb = self.kp * e + self.kd * de + self.ks * np.tanh(s / self.boundary)
                u, _ = self._to_actuators(q, u_model, tau_fb)
        except (ValueError, ArithmeticError) as exc:  # e.g. math.cos(inf) once an angle sum overflows
            raise ValueError(
                f"{type(self).__name__}.predict: the model or the tension distribution failed ({exc}) although "
                "the observation is finite (observation far outside the digger's workspace?)"
            ) from exc
        u = self.clip_action(u)  # the base clips again: a no-op on these values
        if not (all_finite(u) and all_finite(u_model)):
            raise ValueError(
                f"{type(self).__name__}.predict: the model part {u_model.tolist()} or the action {u.tolist()} "
                "is not finite although the observation is; the model or the tension distribution "
                "overflowed (observation far outside the digger's workspace?)"
            )
        self.abs_model += np.abs(u_model)
        self.abs_feedback += np.abs(u - u_model)
        self.steps += 1
        if self.adapt_every:
            self._buffer.append(np.concatenate([q_ref, qd_ref, qdd_ref, u]))
            if len(self._buffer) >= self.adapt_every:
                batch = np.asarray(self._buffer)
                self.model.adapt(batch[:, :4], batch[:, 4:8], batch[:, 8:12], batch[:, 12:], self.learning_rate)
                self._buffer.clear()
        return u

    def model_share(self) -> Array:
        """Per actuator, Σ|u_model| / (Σ|u_model| + Σ|u − u_model|) over the episode so far [-]."""
        total = self.abs_model + self.abs_feedback
        return np.divide(self.abs_model, total, out=np.zeros(5), where=total > 0)


__all__ = ["LAWS", "ActuatorNominalModel", "FuzzyModelBasedController", "default_gains"]

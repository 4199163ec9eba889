"""Classical joint-space controllers: PD, PD + gravity compensation, computed torque.

All are deterministic :class:`~fuzzy_envs.policy.Policy` objects in the env's physical action
units. They read (q, q̇, q_d, q̇_d, q̈_d) from the observation through the env's ``obs_layout``;
model-based ones get a :class:`~fuzzy_envs.policy.DynamicsModel` at construction (the analytic
nominal model, a mismatched one, or a fitted fuzzy inverse dynamics) — never the env itself.

On the wire digger (``WireDigger*-v0``: 4 joints, 5 actuators, the passive joints q4, q5 pulled by
three wires) each law gives joint torques, and an ``actuator_map`` — the nominal model's
:meth:`~fuzzy_envs.robots.wire_digger.WireDiggerModel.actuator_inputs`, the same tension
distribution (every wire at ≥ the pre-tension) as seed 001's controller — turns them into the five
actuator torques. Its presets are that controller's feedback gains
(:func:`~fuzzy_envs.robots.wire_digger.feedback_gains` at the excitation centre).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from fuzzy_envs import validation as check
from fuzzy_envs.controller import Controller
from fuzzy_envs.policy import DynamicsModel, check_obs_layout, observation_fields, observation_size
from fuzzy_envs.robots.wire_digger import feedback_gains
from fuzzy_envs.tasks.digger_references import EXCITATION_CENTER

Array = NDArray[np.float64]
FIELDS = ("q", "qd", "q_ref", "qd_ref", "qdd_ref")

#: PD presets per robot: seed 002's gains (Kp [V/rad], Kd [V·s/rad]) for planar2; for the
#: torque-driven arms, gains [N·m/rad, N·m·s/rad] giving ω_n = √(K_p/M_ii) ≈ 13–20 rad/s on
#: direct_drive2 and 25–45 rad/s on scara over the workspace (no paper gives PD gains for them),
#: for the env's default control period; :meth:`PD.from_env` scales them for a coarser one
#: (:func:`period_gain_scale`).
PD_PRESETS: dict[str, tuple[tuple[float, ...], tuple[float, ...]]] = {
    "planar2": ((40.0, 30.0), (0.01, 0.005)),
    "direct_drive2": ((400.0, 40.0), (40.0, 4.0)),
    "scara": ((1500.0, 400.0), (120.0, 30.0)),
}
#: Computed-torque presets per robot, Kp [1/s²], Kv [1/s], critically damped: ω_n = √K_p ≈ 39 rad/s
#: for direct_drive2 at its 2.5 ms period, 40 rad/s for scara, 20 rad/s for the ±10 V planar2.
CTC_PRESETS: dict[str, tuple[tuple[float, ...], tuple[float, ...]]] = {
    "planar2": ((400.0, 400.0), (40.0, 40.0)),
    "direct_drive2": ((1500.0, 1500.0), (77.5, 77.5)),
    "scara": ((1600.0, 1600.0), (80.0, 80.0)),
}


#: Inertia factor the period check assumes: the lightest arm of the benchmark's ``plant ±20 %`` condition
PERIOD_CHECK_INERTIA = 0.8


def zoh_pd_radius(model: DynamicsModel, kp: Array, kd: Array, period: float, q: Array,
                  inertia_factor: float = 1.0) -> Array:
    """Spectral radius of the sampled PD loop at each configuration ``q`` (…, n) [rad].

    The plant is q̈ = M(q)⁻¹ u with M the model's mass matrix × ``inertia_factor``, frozen at q (gravity,
    Coriolis and friction left out), u = K_p e + K_d ė held over each ``period`` [s] (zero-order hold, exact
    for a constant M); the loop is stable at q when the radius is below 1. Gains per joint: ``kp``
    [N·m/rad], ``kd`` [N·m·s/rad]."""
    m_inv = np.linalg.inv(inertia_factor * model.mass_matrix(np.asarray(q, float)))
    n = m_inv.shape[-1]
    eye, zero = np.eye(n), np.zeros((n, n))
    a = np.block([[eye, period * eye], [zero, eye]])
    b = np.concatenate([0.5 * period**2 * m_inv, period * m_inv], axis=-2)
    gains = np.hstack([np.diag(np.asarray(kp, float)), np.diag(np.asarray(kd, float))])
    return np.abs(np.linalg.eigvals(a - b @ gains)).max(axis=-1)


def _configuration_grid(env: Any) -> Array:
    """Configurations (m, n) [rad] the period check covers: joint 1 at 0 (it does not enter M of a serial arm
    with a vertical first axis or of a planar arm), the other joints over their range (clipped to ±π) — 73
    points for two joints, 9 per joint beyond."""
    joints = env.unwrapped.base_spec.joints
    axes = [np.zeros(1)] + [np.linspace(max(j.lower, -np.pi), min(j.upper, np.pi), 73 if len(joints) == 2 else 9)
                            for j in joints[1:]]
    return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(joints))


def period_gain_scale(model: DynamicsModel, kp: Array, kd: Array, period: float, q: Array,
                      inertia_factor: float = PERIOD_CHECK_INERTIA) -> float:
    """The largest s in (0, 1] at which the PD gains (K_p s², K_d s: ω_n × s at the same damping ratio) keep
    the sampled loop (:func:`zoh_pd_radius`, inertia × ``inertia_factor``) stable at every configuration of
    ``q`` at the control ``period`` [s]; 1 when the gains as given are (bisection to 1e-6 otherwise)."""
    def stable(s: float) -> bool:
        return bool((zoh_pd_radius(model, kp * s * s, kd * s, period, q, inertia_factor) < 1.0).all())

    if stable(1.0):
        return 1.0
    low, high = 0.0, 1.0
    while high - low > 1e-6:
        mid = 0.5 * (low + high)
        low, high = (mid, high) if stable(mid) else (low, mid)
    return low


#: A map (q (…, n_joints) [rad], τ (…, n_joints) [N·m]) → actuator inputs (…, n_actions)
ActuatorMap = Callable[[Array, Array], Array]


def _robot(env: Any) -> str:
    return str(getattr(env.unwrapped, "robot_name", ""))


def _spaces(env: Any) -> dict[str, Any]:
    """The constructor arguments every joint controller takes from its env: layout and action bounds."""
    base = env.unwrapped
    return {"obs_layout": base.obs_layout, "action_low": base.action_space.low,
            "action_high": base.action_space.high}


def _digger(env: Any) -> tuple[Any, dict[str, Array]] | None:
    """On the wire digger its nominal model (joint dynamics + ``actuator_inputs``) and seed 001's feedback gains
    at the excitation centre; None on any other robot."""
    if _robot(env) != "wire_digger":
        return None
    model = env.unwrapped.nominal_model()
    return model, feedback_gains(np.diag(model.mass_matrix(np.asarray(EXCITATION_CENTER, float))))


class _JointController(Controller):
    """What the joint controllers share: the five fields (q, q̇, q_d, q̇_d, q̈_d) read through
    ``obs_layout``, and one law for a row or a batch (numpy broadcasts it over rows); the
    :class:`~fuzzy_envs.controller.Controller` base does the checks, the clipping to the action bounds
    and the float32 output. The law gives one input per joint (:attr:`n_joints`, the width of ``q``);
    ``actuator_map`` (q, τ) → u maps it onto the actuators where they differ from the joints (the wire
    digger), and is required exactly then."""

    def __init__(self, obs_layout: Mapping[str, slice], action_low: Array, action_high: Array,
                 actuator_map: ActuatorMap | None = None) -> None:
        self.obs_layout = check_obs_layout(obs_layout, FIELDS)
        low, high = np.asarray(action_low, float), np.asarray(action_high, float)
        q = self.obs_layout["q"]
        self.n_joints = len(range(q.start or 0, q.stop, q.step or 1))
        if actuator_map is None and self.n_joints != low.shape[0]:
            raise ValueError(f"{type(self).__name__}: {self.n_joints} joints but {low.shape[0]} actuators; "
                             "pass an actuator_map (q, tau) -> inputs (the wire digger's actuator_inputs)")
        if actuator_map is not None and not callable(actuator_map):
            raise ValueError(f"actuator_map must be callable (q, tau) -> inputs, got {actuator_map!r}")
        self.actuator_map = actuator_map
        super().__init__(observation_size(self.obs_layout, FIELDS), low.shape[0], low, high)

    def _fields(self, obs: NDArray[Any]) -> tuple[Array, ...]:
        """(q, q̇, q_d, q̇_d, q̈_d) of one observation ``(obs_dim,)`` or a batch ``(N, obs_dim)``, float64."""
        return observation_fields(obs, self.obs_layout, FIELDS)

    def _act(self, obs: NDArray[Any], values: list[float]) -> Array:
        return self._act_batch(obs)  # the law broadcasts: one row is a batch of one

    def _act_batch(self, obs: NDArray[Any]) -> Array:
        """Unclipped actions ``(n,)`` / ``(N, n)`` for ``(obs_dim,)`` / ``(N, obs_dim)`` observations: the law,
        through the actuator map if there is one."""
        fields = self._fields(obs)
        u = self._law(*fields)
        return u if self.actuator_map is None else np.asarray(self.actuator_map(fields[0], u), float)

    def _law(self, q: Array, qd: Array, q_ref: Array, qd_ref: Array, qdd_ref: Array) -> Array:
        """The law on the fields [rad, rad/s, rad/s²] → one input per joint ``(n_joints,)`` / ``(N, n_joints)``."""
        raise NotImplementedError


class PD(_JointController):
    """u = K_p e + K_d ė with e = q_d − q, ė = q̇_d − q̇ (independent joints), clipped to the bounds.

    ``PD.from_env(env)`` uses seed 002's gains on ``Planar2Track-v0`` (K_p = 40, 30 V/rad,
    K_d = 0.01, 0.005 V·s/rad) and the :data:`PD_PRESETS` on the other robots. On the torque-driven arms
    the presets are for the env's default control period: at a coarser ``control_dt`` where the sampled
    loop would be unstable somewhere in the workspace (:func:`zoh_pd_radius` on the nominal inertia ×
    :data:`PERIOD_CHECK_INERTIA`), ``from_env`` lowers ω_n by the factor :func:`period_gain_scale` gives
    (K_p s², K_d s) — on the SCARA at 10 ms s = 0.34, where the preset itself swings between its bounds
    every period. ``from_env(env, scale_to_period=False)`` keeps the preset.
    """

    def __init__(
        self,
        kp: Sequence[float] | Array,
        kd: Sequence[float] | Array,
        obs_layout: Mapping[str, slice],
        action_low: Array,
        action_high: Array,
        actuator_map: ActuatorMap | None = None,
    ) -> None:
        super().__init__(obs_layout, action_low, action_high, actuator_map)
        self.kp = check.per_joint("kp", kp, self.n_joints, 0.0)
        self.kd = check.per_joint("kd", kd, self.n_joints, 0.0)

    @classmethod
    def _preset_kwargs(cls, env: Any) -> dict[str, Any]:
        digger = _digger(env)
        if digger is not None:
            model, gains = digger
            return {"kp": gains["kp"], "kd": gains["kd"], **_spaces(env), "actuator_map": model.actuator_inputs}
        kp, kd = PD_PRESETS.get(_robot(env), ((1.0,) * 2, (0.1,) * 2))
        return {"kp": kp, "kd": kd, **_spaces(env)}

    @classmethod
    def from_env(cls, env: Any, *, scale_to_period: bool = True, **overrides: Any) -> PD:
        """The robot's PD preset (:data:`PD_PRESETS`), on a torque-driven arm scaled to the env's control
        period unless ``scale_to_period`` is False (see the class docstring); keyword overrides replace any
        argument (given gains are used as they are)."""
        kwargs = cls._preset_kwargs(env)
        base = env.unwrapped
        if (scale_to_period and _robot(env) in PD_PRESETS and base.action_unit == "N·m"
                and not {"kp", "kd"} & overrides.keys()):
            kp, kd = np.asarray(kwargs["kp"], float), np.asarray(kwargs["kd"], float)
            s = period_gain_scale(base.nominal_model(), kp, kd, base.control_dt, _configuration_grid(env))
            kwargs = {**kwargs, "kp": kp * s * s, "kd": kd * s}
        return cls(**{**kwargs, **overrides})

    def _law(self, q: Array, qd: Array, q_ref: Array, qd_ref: Array, qdd_ref: Array) -> Array:
        return self.kp * (q_ref - q) + self.kd * (qd_ref - qd)


class PDGravity(PD):
    """PD plus the nominal model's gravity torque: u = K_p e + K_d ė + ĝ(q) (torque-driven arms)."""

    def __init__(self, model: DynamicsModel, kp: Any, kd: Any, obs_layout: Mapping[str, slice],
                 action_low: Array, action_high: Array, actuator_map: ActuatorMap | None = None) -> None:
        super().__init__(kp, kd, obs_layout, action_low, action_high, actuator_map)
        self.model = model

    @classmethod
    def _preset_kwargs(cls, env: Any) -> dict[str, Any]:
        return {"model": env.unwrapped.nominal_model(), **super()._preset_kwargs(env)}

    def _law(self, q: Array, qd: Array, q_ref: Array, qd_ref: Array, qdd_ref: Array) -> Array:
        return self.kp * (q_ref - q) + self.kd * (qd_ref - qd) + self.model.gravity(q)


class ComputedTorque(_JointController):
    """Computed-torque control (inverse dynamics + PD), seed 004 eq. (2.2)::

        τ = M̂(q) [q̈_d + K_v ė + K_p e] + Ĉ(q, q̇) q̇ + ĝ(q) + f̂(q̇)

    evaluated as one call ``model.inverse_dynamics(q, q̇, q̈_d + K_v ė + K_p e)`` so any
    :class:`DynamicsModel` works — the exact or a mismatched analytic model, or a fitted fuzzy
    inverse dynamics. ``K_p`` [1/s²], ``K_v`` [1/s]. For a voltage-driven arm the torque is
    converted to volts through the actuator's static gain and back-EMF (``torque_to_input``).
    """

    def __init__(
        self,
        model: DynamicsModel,
        kp: Sequence[float] | Array,
        kv: Sequence[float] | Array,
        obs_layout: Mapping[str, slice],
        action_low: Array,
        action_high: Array,
        input_gain: Array | None = None,
        velocity_damping: Array | None = None,
        actuator_map: ActuatorMap | None = None,
    ) -> None:
        super().__init__(obs_layout, action_low, action_high, actuator_map)
        n = self.n_joints
        self.model = model
        self.kp, self.kv = check.per_joint("kp", kp, n, 0.0), check.per_joint("kv", kv, n, 0.0)
        self.input_gain = None if input_gain is None else np.asarray(input_gain, float)
        self.velocity_damping = np.zeros(n) if velocity_damping is None else np.asarray(velocity_damping, float)

    @classmethod
    def from_env(cls, env: Any, model: DynamicsModel | None = None, **overrides: Any) -> ComputedTorque:
        """CTC with the env's nominal model (or ``model``) and the robot's preset gains (on the wire digger seed
        001's feedback gains and the nominal model's actuator map whatever ``model`` is)."""
        base = env.unwrapped
        digger = _digger(env)
        if digger is not None:
            if model is not None and getattr(model, "n_outputs", 4) != 4:
                raise ValueError(f"CTC on the wire digger needs a joint-space model (4 outputs: joint torques); "
                                 f"{type(model).__name__} has {model.n_outputs} (an actuator-space model is "
                                 "agents.FuzzyModelBasedController's)")
            nominal, gains = digger
            return cls(**{"model": model if model is not None else nominal, "kp": gains["ctc_kp"],
                          "kv": gains["ctc_kv"], **_spaces(env), "actuator_map": nominal.actuator_inputs,
                          **overrides})
        kp, kv = CTC_PRESETS.get(_robot(env), ((100.0,) * 2, (20.0,) * 2))
        spec = base.base_spec
        gain = np.array([j.actuator.input_gain for j in spec.joints])
        damping = np.array([j.actuator.velocity_damping for j in spec.joints])
        kwargs: dict[str, Any] = {
            "model": model if model is not None else base.nominal_model(),
            "kp": kp, "kv": kv, **_spaces(env),
            "input_gain": None if np.all(gain == 1.0) else gain,
            "velocity_damping": damping,
        }
        kwargs.update(overrides)
        return cls(**kwargs)

    def _law(self, q: Array, qd: Array, q_ref: Array, qd_ref: Array, qdd_ref: Array) -> Array:
        v = qdd_ref + self.kv * (qd_ref - qd) + self.kp * (q_ref - q)
        tau = self.model.inverse_dynamics(q, qd, v)
        if self.input_gain is not None:  # voltage drive: τ = k V − b q̇  ⇒  V = (τ + b q̇)/k
            tau = (tau + self.velocity_damping * qd) / self.input_gain
        return tau

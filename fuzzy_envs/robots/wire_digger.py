"""``wire_digger`` — the 4-DOF wire-actuated digging / soil-sampling manipulator of seed 001.

**What the seed gives** (§2): a constraining linkage whose four degrees of freedom are the
independent joints q1, q2 (each a 24 V DC servo motor behind a 134:1 internal and a 4:1 external
planetary gearbox) and the passive joints q4, q5 (encoders, no motors), moved by three pull-only
wires whose 24 V motors have gearboxes of 12.5:1, 12.5:1 and 45.5:1. Five actuators, four DOF:
redundant actuation, because a wire can only pull.

**Equivalent serial linkage (documented choice).** The seed's closed constraining linkage is
fully described by its four independent joints (§2.1, [11]), so the plant is the open chain of
those four revolute joints — the PyBullet body and the analytic RNEA model are built from one
:class:`~fuzzy_envs.robots.spec.RobotSpec` — and the wires act on it as generalised forces::

    τ_wire = −J_w(q)ᵀ T,     J_w = ∂l/∂q  (3 × 4),   T ≥ 0,

with l_k(q) the length of wire k: a polyline from its winch anchor on the upper arm (link 2)
through frictionless eyelets to its end point (virtual work −T δl: pulling shortens the wire).
Both ends of every wire ride on link 2 or beyond, so ∂l/∂q1 = ∂l/∂q2 = 0: the wires load only
q4, q5. The geometry (:mod:`~fuzzy_envs.robots.wire_geometry`) gives force closure over the joint
ranges (the 2 × 3 matrix A = −J_w[:, 2:]ᵀ has a strictly positive null vector), so every q4/q5
torque is reachable with tensions ≥ any pre-tension (:func:`distribute_tensions`; tested over the
workspace).

**Geometry and masses** (not in the seed; a planetary-rover-scale arm, ≈1.1 m reach). World z up,
soil surface at z = 0; the arm base (joint 1, azimuth about world z) sits 0.35 m above it on the
rover deck. Joints 2, 4, 5 pitch about their link y axes; a positive angle turns the next link
*down* (right-hand rule about +y maps x toward −z). q = 0 is the arm stretched out horizontally.

======  ==========================  =========  =========================================
link    length / offset [m]         mass [kg]  reason
======  ==========================  =========  =========================================
1       turret, shoulder at         2.0        joint-2 motor and gearboxes on the turret
        (0.06, 0, 0.10)
2       upper arm 0.55              1.6        CFRP tube 0.6 kg + three winches 1.0 kg
4       forearm 0.40                0.7        aluminium tube with wire eyelets
5       scoop, tip at (0.16, 0,     0.6        0.5 L scoop (capacity 5·10⁻⁴ m³)
        −0.02)
======  ==========================  =========  =========================================

**Actuators** (current-controlled servo amplifiers, so the seed's τ_i = N_Gi η_i K_Ti i_m holds):
Maxon-RE-25-class 24 V motors, K_T = 0.0234 N·m/A, rotor inertia 1.08·10⁻⁶ kg·m², peak current
6 A. Joints: N = 134·4 = 536, η = 0.54 (three-stage planetary 0.6 × single stage 0.9) → limit
536·0.54·0.0234·6 = 40.64 N·m; the reflected rotor inertia J_m N² = 0.31 kg·m² is lumped into
links 1 and 2 as disk tensors (0.31 about the joint axis, half of it transverse, which keeps the
tensor physical; for the turret, which only spins about its axis, the transverse part is inert).
Winches: drum radius r = 10 mm; wires 1, 2: N = 12.5, η = 0.85 →
1.49 N·m drum torque (149 N); wire 3: N = 45.5, η = 0.75 → 4.79 N·m (479 N): wire 3 is the
common antagonist of wires 1 and 2 at the elbow and carries their sum, hence its larger gear.
The actuator input is the *output torque* of each drive (joint torque [N·m] or drum torque
[N·m]); drum friction (viscous 5·10⁻⁴ N·m·s/rad, Coulomb 5·10⁻³ N·m at the drum) is lost before
the wire, and a wire's tension T = max(0, (τ_drum − f_drum(ω))/r) with ω = −l̇/r the reel-in speed
never goes negative. Winch rotor inertia is neglected (ideal tension sources).

**Friction** (tanh-regularised, :class:`~fuzzy_envs.robots.spec.Friction`): joints 1, 2 (geared):
viscous 1.0 N·m·s/rad, Coulomb 0.8 N·m; passive joints 4, 5: viscous 0.02, Coulomb 0.05.

**Modules.** Spec, constants, wire routing and arm-plane IK: :mod:`~fuzzy_envs.robots.wire_geometry`;
kinematics and wire Jacobian: :mod:`~fuzzy_envs.robots.wire_kinematics`; tension distribution:
:mod:`~fuzzy_envs.robots.wire_tensions`; this module holds :class:`WireDiggerModel` and re-exports
the public names of the other three, so ``fuzzy_envs.robots.wire_digger`` stays the import path.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from fuzzy_envs.robots.dynamics import RigidBodyModel
from fuzzy_envs.robots.spec import RobotSpec
from fuzzy_envs.robots.wire_geometry import ACTUATOR_NAMES as ACTUATOR_NAMES
from fuzzy_envs.robots.wire_geometry import BASE_HEIGHT as BASE_HEIGHT
from fuzzy_envs.robots.wire_geometry import FOREARM as FOREARM
from fuzzy_envs.robots.wire_geometry import I_MAX as I_MAX
from fuzzy_envs.robots.wire_geometry import JOINT_EFFICIENCY as JOINT_EFFICIENCY
from fuzzy_envs.robots.wire_geometry import JOINT_GEAR as JOINT_GEAR
from fuzzy_envs.robots.wire_geometry import JOINT_NAMES as JOINT_NAMES
from fuzzy_envs.robots.wire_geometry import JOINT_TORQUE_LIMIT as JOINT_TORQUE_LIMIT
from fuzzy_envs.robots.wire_geometry import K_T as K_T
from fuzzy_envs.robots.wire_geometry import REFLECTED as REFLECTED
from fuzzy_envs.robots.wire_geometry import ROTOR_INERTIA as ROTOR_INERTIA
from fuzzy_envs.robots.wire_geometry import SCOOP_CAPACITY_M3 as SCOOP_CAPACITY_M3
from fuzzy_envs.robots.wire_geometry import SHOULDER as SHOULDER
from fuzzy_envs.robots.wire_geometry import TOOL_OFFSET as TOOL_OFFSET
from fuzzy_envs.robots.wire_geometry import UPPER_ARM as UPPER_ARM
from fuzzy_envs.robots.wire_geometry import WIRES as WIRES
from fuzzy_envs.robots.wire_geometry import WireSpec as WireSpec
from fuzzy_envs.robots.wire_geometry import arm_plane_ik as arm_plane_ik
from fuzzy_envs.robots.wire_geometry import wire_digger_spec as wire_digger_spec
from fuzzy_envs.robots.wire_kinematics import WireDiggerKinematics
from fuzzy_envs.robots.wire_tensions import distribute_tensions, wire_torque_map

Array = NDArray[np.float64]
#: Joint-space feedback bandwidths ω [rad/s] of q1, q2, q4, q5: seed 001's controller
#: (``agents.FuzzyModelBasedController``) and the classical baselines on the digger use the same
FEEDBACK_OMEGA = (20.0, 20.0, 20.0, 30.0)


def feedback_gains(m_diag: Array, omega: Array | tuple[float, ...] = FEEDBACK_OMEGA) -> dict[str, Array]:
    """Critically damped joint gains from the mass matrix's diagonal ``m_diag`` [kg·m²] at a configuration:
    PD ``kp`` = M_ii ω² [N·m/rad], ``kd`` = 2 M_ii ω [N·m·s/rad]; CTC ``ctc_kp`` = ω² [1/s²], ``ctc_kv`` = 2 ω [1/s]."""
    w = np.asarray(omega, float)
    return {"kp": m_diag * w**2, "kd": 2.0 * m_diag * w, "ctc_kp": w**2, "ctc_kv": 2.0 * w}


class WireDiggerModel(RigidBodyModel):
    """Analytic model of the wire digger: joint-space :class:`DynamicsModel` (RNEA over q1, q2, q4,
    q5 with the spec's friction) plus the wire Jacobian and the joint ↔ actuator maps.

    Actuator vector u = (τ_1, τ_2 [N·m at the joints], τ_w1, τ_w2, τ_w3 [N·m at the drums]).
    """

    def __init__(self, spec: RobotSpec, include_friction: bool = True, t_min: float = 10.0) -> None:
        super().__init__(spec, include_friction=include_friction)
        if np.any(self._origin_r != np.eye(3)):
            raise ValueError("WireDiggerModel needs joint origins without rotation (origin_rpy = 0)")
        self._p1, self._axis1 = self._origin_p.tolist(), self._axis.tolist()
        self._com1, self._inertia1, self._mass1 = self._com.tolist(), self._inertia.tolist(), self._mass.tolist()
        self.kin = WireDiggerKinematics(spec)
        self.wires = self.kin.wires
        self.t_min = float(t_min)
        self.drum_radius = np.array([w.drum_radius for w in self.wires])
        self.tension_limit = np.array([w.tension_limit for w in self.wires])

    def rnea(self, q: Array, qd: Array, qdd: Array, gravity: bool = True) -> Array:
        """RNEA; one state ``(4,)`` goes through a plain-float loop (~20× faster than the batch)."""
        if np.ndim(q) == np.ndim(qd) == np.ndim(qdd) == 1:
            return self._rnea_1(np.asarray(q, float), np.asarray(qd, float), np.asarray(qdd, float), gravity)
        return super().rnea(q, qd, qdd, gravity)

    def _rnea_1(self, q: Array, qd: Array, qdd: Array, gravity: bool) -> Array:
        def cross(a: list[float], b: list[float]) -> list[float]:
            return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]

        def mat_t_vec(r: list[list[float]], v: list[float]) -> list[float]:  # Rᵀ v
            return [r[0][i] * v[0] + r[1][i] * v[1] + r[2][i] * v[2] for i in range(3)]

        def mat_vec(r: list[list[float]], v: list[float]) -> list[float]:
            return [r[i][0] * v[0] + r[i][1] * v[1] + r[i][2] * v[2] for i in range(3)]

        def add(*vs: list[float]) -> list[float]:
            return [sum(v[i] for v in vs) for i in range(3)]

        rots = []
        for i in range(4):
            c, s = math.cos(q[i]), math.sin(q[i])
            rots.append(
                [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]] if i == 0 else [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]
            )
        w, dw = [0.0] * 3, [0.0] * 3
        dv = [-v for v in self._gravity.tolist()] if gravity else [0.0] * 3
        forces, torques = [], []
        for i in range(4):
            p, a, com, inertia = self._p1[i], self._axis1[i], self._com1[i], self._inertia1[i]
            dv_parent = add(dv, cross(dw, p), cross(w, cross(w, p)))
            w_in = mat_t_vec(rots[i], w)
            qa = [qd[i] * x for x in a]
            w = add(w_in, qa)
            dw = add(mat_t_vec(rots[i], dw), [qdd[i] * x for x in a], cross(w_in, qa))
            dv = mat_t_vec(rots[i], dv_parent)
            dvc = add(dv, cross(dw, com), cross(w, cross(w, com)))
            forces.append([self._mass1[i] * x for x in dvc])
            torques.append(add(mat_vec(inertia, dw), cross(w, mat_vec(inertia, w))))
        tau = np.empty(4)
        f_next, n_next = [0.0] * 3, [0.0] * 3
        for i in range(3, -1, -1):
            if i < 3:
                f_child = mat_vec(rots[i + 1], f_next)
                moment = add(mat_vec(rots[i + 1], n_next), cross(self._p1[i + 1], f_child))
            else:
                f_child, moment = [0.0] * 3, [0.0] * 3
            f_next = add(forces[i], f_child)
            n_next = add(torques[i], moment, cross(self._com1[i], forces[i]))
            tau[i] = sum(n_next[k] * self._axis1[i][k] for k in range(3))
        return tau

    def wire_jacobian(self, q: Array) -> Array:
        """J_w = ∂l/∂q ``(..., 3, 4)`` [m/rad]."""
        return self.kin.wire_state(q)[1]

    def actuator_inputs(self, q: Array, tau_joint: Array, t_min: float | None = None) -> Array:
        """Actuator torques ``(..., 5)`` realising joint torques ``(..., 4)`` [N·m] with wire
        tensions ≥ ``t_min`` (default the model's pre-tension); drum friction is not modelled."""
        tau = np.asarray(tau_joint, float)
        amap = wire_torque_map(self.wire_jacobian(q))
        tension, _ = distribute_tensions(amap, tau[..., 2:], self.t_min if t_min is None else t_min)
        return np.concatenate([tau[..., :2], tension * self.drum_radius], axis=-1)

    def joint_torques(self, q: Array, u: Array) -> Array:
        """Joint torques ``(..., 4)`` [N·m] produced by actuator torques ``(..., 5)`` (ideal drums,
        negative drum torques as slack wires)."""
        u = np.asarray(u, float)
        tension = np.fmax(u[..., 2:] / self.drum_radius, 0.0)
        jw = self.wire_jacobian(q)
        tau = -np.einsum("...ki,...k->...i", jw, tension)
        tau[..., :2] += u[..., :2]
        return tau

    def actuator_inverse_dynamics(self, q: Array, qd: Array, qdd: Array, t_min: float | None = None) -> Array:
        """The five actuator torques of the nominal model for a motion (the seed's model outputs)."""
        return self.actuator_inputs(q, self.inverse_dynamics(q, qd, qdd), t_min)

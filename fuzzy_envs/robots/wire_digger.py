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
q4, q5. The geometry below gives force closure over the joint ranges (the 2 × 3 matrix
A = −J_w[:, 2:]ᵀ has a strictly positive null vector), so every q4/q5 torque is reachable with
tensions ≥ any pre-tension (:func:`distribute_tensions`; tested over the workspace).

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
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from fuzzy_envs.robots.dynamics import RigidBodyModel, axis_rotation, rpy_matrix
from fuzzy_envs.robots.spec import (
    Friction,
    Inertial,
    JointSpec,
    LinkSpec,
    RobotSpec,
    TorqueActuator,
    box_inertia,
)

Array = NDArray[np.float64]

K_T = 0.0234  # N·m/A
I_MAX = 6.0  # A, amplifier peak current
ROTOR_INERTIA = 1.08e-6  # kg·m²
JOINT_GEAR = 134.0 * 4.0
JOINT_EFFICIENCY = 0.54
JOINT_TORQUE_LIMIT = JOINT_GEAR * JOINT_EFFICIENCY * K_T * I_MAX  # 40.64 N·m
REFLECTED = ROTOR_INERTIA * JOINT_GEAR**2  # 0.31 kg·m²
BASE_HEIGHT = 0.35  # m above the soil surface
SCOOP_CAPACITY_M3 = 5e-4
TOOL_OFFSET = (0.16, 0.0, -0.02)
ACTUATOR_NAMES = ("joint1", "joint2", "wire1", "wire2", "wire3")
JOINT_NAMES = ("q1", "q2", "q4", "q5")


@dataclass(frozen=True)
class WireSpec:
    """A pull-only wire: a polyline of ``points`` (link index in the chain 0..3, point [m] in that
    link's frame) from the winch anchor to the end point, driven by a geared winch.

    ``gear_ratio`` N [-], ``efficiency`` η [-], ``drum_radius`` r [m], drum ``viscous``
    [N·m·s/rad] and ``coulomb`` [N·m] friction, ``smoothing`` ε [rad/s] of the Coulomb sign.
    """

    name: str
    points: tuple[tuple[int, tuple[float, float, float]], ...]
    gear_ratio: float
    efficiency: float
    drum_radius: float = 0.01
    viscous: float = 5e-4
    coulomb: float = 5e-3
    smoothing: float = 0.5

    @property
    def torque_limit(self) -> float:
        """Peak drum torque N η K_T i_max [N·m]."""
        return self.gear_ratio * self.efficiency * K_T * I_MAX

    @property
    def tension_limit(self) -> float:
        """Peak tension [N] (drum torque / radius)."""
        return self.torque_limit / self.drum_radius


#: Wire routing in the arm plane (y offsets only separate parallel wires). Chain index 1 = link 2
#: (upper arm), 2 = link 4 (forearm), 3 = link 5 (scoop). The first point is the last guide eyelet
#: on the upper arm (the winches sit further back on link 2; the wire run inside one link has
#: constant length). Elbow: the inner (lower) wires 10 cm from the joint at 6 cm offset, the
#: outer (upper) wire 5 cm from it at 8 cm offset; wrist: 4–5 cm at 5 cm — pulley-horn proportions chosen so the
#: moment arms keep their sign over the joint ranges. Torque signs on (q4, q5) for a pull:
#: wire 1 (+, +) under elbow and wrist; wire 2 (+, −) under the elbow, over the wrist;
#: wire 3 (−, 0) over the elbow (the antagonist, T3 ≈ T1 + T2 at zero torque).
WIRES = (
    WireSpec(
        "wire1",
        (
            (1, (0.45, 0.02, -0.06)),
            (2, (0.10, 0.02, -0.06)),
            (2, (0.35, 0.02, -0.05)),
            (3, (0.04, 0.02, -0.05)),
        ),
        12.5,
        0.85,
    ),
    WireSpec(
        "wire2",
        (
            (1, (0.45, -0.02, -0.06)),
            (2, (0.10, -0.02, -0.06)),
            (2, (0.35, -0.02, 0.05)),
            (3, (0.04, -0.02, 0.05)),
        ),
        12.5,
        0.85,
    ),
    WireSpec("wire3", ((1, (0.50, 0.0, 0.08)), (2, (0.05, 0.0, 0.08))), 45.5, 0.75),
)


def wire_digger_spec(payload_kg: float = 0.0) -> RobotSpec:
    """The equivalent serial chain (q1, q2, q4, q5), optionally with ``payload_kg`` [kg] of soil
    in the scoop (point mass at the scoop's centre, 0.08 m along it)."""
    pitch = (0.0, 1.0, 0.0)
    geared = Friction(viscous=1.0, coulomb=0.8, smoothing_velocity=0.02)
    passive = Friction(viscous=0.02, coulomb=0.05, smoothing_velocity=0.05)
    drive = TorqueActuator(JOINT_TORQUE_LIMIT)
    # Passive joints have no motor; their entry only bounds what the wires can deliver (documented).
    wired = TorqueActuator(20.0)
    joints = (
        JointSpec(
            "q1",
            (0.0, 0.0, BASE_HEIGHT),
            (0.0, 0.0, 0.0),
            (0.0, 0.0, 1.0),
            -math.pi / 2,
            math.pi / 2,
            1.5,
            geared,
            drive,
        ),
        JointSpec("q2", (0.06, 0.0, 0.10), (0.0, 0.0, 0.0), pitch, -0.8, 1.4, 1.5, geared, drive),
        JointSpec("q4", (0.55, 0.0, 0.0), (0.0, 0.0, 0.0), pitch, -0.3, 1.7, 4.0, passive, wired),
        JointSpec("q5", (0.40, 0.0, 0.0), (0.0, 0.0, 0.0), pitch, -1.3, 1.3, 6.0, passive, wired),
    )
    turret = box_inertia(2.0, 0.14, 0.14, 0.12)
    arm = box_inertia(1.6, 0.55, 0.06, 0.06)
    links = (
        LinkSpec(
            "turret",
            Inertial(
                2.0,
                (0.0, 0.0, 0.05),
                (turret[0] + REFLECTED / 2, turret[1] + REFLECTED / 2, turret[2] + REFLECTED, 0, 0, 0),
            ),
            visual_length=0.12,
            visual_width=0.14,
            visual_start=-0.06,
            rgba=(0.3, 0.3, 0.3, 1.0),
        ),
        LinkSpec(
            "upper_arm",
            Inertial(
                1.6,
                (0.22, 0.0, 0.0),
                (arm[0] + REFLECTED / 2, arm[1] + REFLECTED, arm[2] + REFLECTED / 2, 0, 0, 0),
            ),
            visual_length=0.55,
            visual_width=0.05,
            rgba=(0.8, 0.5, 0.1, 1.0),
        ),
        LinkSpec(
            "forearm",
            Inertial(0.7, (0.18, 0.0, 0.0), box_inertia(0.7, 0.40, 0.05, 0.05)),
            visual_length=0.40,
            visual_width=0.04,
            rgba=(0.2, 0.5, 0.8, 1.0),
        ),
        LinkSpec(
            "scoop",
            Inertial(0.6, (0.08, 0.0, -0.01), box_inertia(0.6, 0.16, 0.08, 0.08)),
            visual_length=0.16,
            visual_width=0.08,
            rgba=(0.6, 0.6, 0.6, 1.0),
        ),
    )
    spec = RobotSpec(
        name="wire_digger",
        joints=joints,
        links=links,
        tool_offset=TOOL_OFFSET,
        description="seed 001: 4-DOF wire-actuated digging arm (q1, q2 geared motors; q4, q5 by 3 wires)",
    )
    return spec.with_payload(payload_kg, offset=(0.08, 0.0, -0.01)) if payload_kg else spec


@dataclass
class WireDiggerKinematics:
    """Vectorised forward kinematics, point Jacobians, wire lengths and wire Jacobians.

    Every method takes q of shape ``(4,)`` or ``(..., 4)`` [rad].
    """

    spec: RobotSpec
    wires: tuple[WireSpec, ...] = WIRES
    _p: Array = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self._p = np.array([j.origin_xyz for j in self.spec.joints], float)
        self._r = np.array([rpy_matrix(j.origin_rpy) for j in self.spec.joints])
        self._axis = np.array([j.axis for j in self.spec.joints], float)
        self.tool = np.asarray(self.spec.tool_offset, float)
        self._check_structure()
        self._wire_points = [
            [(la, *map(float, pa), lb, *map(float, pb)) for (la, pa), (lb, pb) in zip(w.points[:-1], w.points[1:])]
            for w in self.wires
        ]

    def frames(self, q: Array) -> tuple[Array, Array]:
        """World rotations ``(..., 4, 3, 3)`` and origins ``(..., 4, 3)`` [m] of the link frames."""
        q = np.asarray(q, float)
        lead = q.shape[:-1]
        qb = q.reshape(-1, 4)
        rot = np.empty((qb.shape[0], 4, 3, 3))
        pos = np.empty((qb.shape[0], 4, 3))
        r_prev = np.broadcast_to(np.eye(3), (qb.shape[0], 3, 3))
        p_prev = np.zeros((qb.shape[0], 3))
        for i in range(4):
            pos[:, i] = p_prev + r_prev @ self._p[i]
            rot[:, i] = r_prev @ self._r[i] @ axis_rotation(self._axis[i], qb[:, i])
            r_prev, p_prev = rot[:, i], pos[:, i]
        return rot.reshape((*lead, 4, 3, 3)), pos.reshape((*lead, 4, 3))

    @staticmethod
    def _point(rot: Array, pos: Array, link: int, local: Array) -> Array:
        return pos[..., link, :] + np.einsum("...ij,j->...i", rot[..., link, :, :], local)

    def _point_jacobian(self, rot: Array, pos: Array, link: int, point: Array) -> Array:
        """∂p/∂q ``(..., 3, 4)`` of a world point rigidly attached to chain link ``link``."""
        jac = np.zeros((*point.shape[:-1], 3, 4))
        for i in range(link + 1):
            axis_w = np.einsum("...ij,j->...i", rot[..., i, :, :], self._axis[i])
            jac[..., :, i] = np.cross(axis_w, point - pos[..., i, :])
        return jac

    def point(self, q: Array, link: int, local: tuple[float, float, float]) -> Array:
        """World position [m] of a point given in link ``link``'s frame (general chain)."""
        rot, pos = self.frames(q)
        return self._point(rot, pos, link, np.asarray(local, float))

    def point_jacobian(self, q: Array, link: int, local: tuple[float, float, float]) -> Array:
        """∂p/∂q ``(..., 3, 4)`` of a point fixed in link ``link`` (general chain, reference)."""
        rot, pos = self.frames(q)
        return self._point_jacobian(rot, pos, link, self._point(rot, pos, link, np.asarray(local, float)))

    # --- fast paths: the chain is yaw (z) then three parallel pitch joints (y) -------------------
    # In link 2's frame a point of link 4 is E + R(q4) p, one of link 5 W + R(q4 + q5) p, with the
    # planar rotation R(θ)(x, z) = (x cos θ + z sin θ, −x sin θ + z cos θ) of a pitch about +y, and
    # ∂/∂θ of a point rotating about a pivot o is (p_z − o_z, −(p_x − o_x)). Wire lengths depend
    # on q4, q5 only. Checked against the general chain and PyBullet in the tests.
    def _check_structure(self) -> None:
        j = self.spec.joints
        ok = j[0].axis == (0.0, 0.0, 1.0) and all(x.axis == (0.0, 1.0, 0.0) for x in j[1:])
        ok &= all(x.origin_rpy == (0.0, 0.0, 0.0) for x in j) and all(x.origin_xyz[1:] == (0.0, 0.0) for x in j[2:])
        if not ok:
            raise ValueError("WireDiggerKinematics needs a yaw joint followed by three pitch joints in line")

    @staticmethod
    def _rot(theta: Array, x: float | Array, z: float | Array) -> tuple[Array, Array]:
        c, s = np.cos(theta), np.sin(theta)
        return x * c + z * s, -x * s + z * c

    def tip_jacobian(self, q: Array) -> tuple[Array, Array]:
        """(tip position ``(..., 3)`` [m], linear Jacobian ``(..., 3, 4)`` [m/rad])."""
        q = np.asarray(q, float)
        q1, q2, q4, q5 = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
        sx, sz = self._p[1, 0], self._p[0, 2] + self._p[1, 2]
        ex, ez = self._rot(q2, self._p[2, 0], 0.0)
        wx, wz = self._rot(q2 + q4, self._p[3, 0], 0.0)
        tx, tz = self._rot(q2 + q4 + q5, self.tool[0], self.tool[2])
        px, pz = sx + ex + wx + tx, sz + ez + wz + tz  # tip in the turret's vertical plane
        y = self.tool[1]
        c1, s1 = np.cos(q1), np.sin(q1)
        tip = np.stack([px * c1 - y * s1, px * s1 + y * c1, self._p[0, 0] * 0 + pz], axis=-1)
        jac = np.zeros((*q.shape[:-1], 3, 4))
        jac[..., 0, 0], jac[..., 1, 0] = -tip[..., 1], tip[..., 0]
        for col, (ox, oz) in ((1, (sx, sz)), (2, (sx + ex, sz + ez)), (3, (sx + ex + wx, sz + ez + wz))):
            dx, dz = pz - oz, -(px - ox)
            jac[..., 0, col], jac[..., 1, col], jac[..., 2, col] = dx * c1, dx * s1, dz
        return tip, jac

    def tip_position(self, q: Array) -> Array:
        """Scoop-tip position [m] in the world frame ``(..., 3)``."""
        return self.tip_jacobian(q)[0]

    def wire_state(self, q: Array) -> tuple[Array, Array]:
        """Wire lengths l ``(..., 3)`` [m] and wire Jacobian J_w = ∂l/∂q ``(..., 3, 4)`` [m/rad]."""
        q = np.asarray(q, float)
        if q.ndim == 1:
            return self._wire_state_1(float(q[2]), float(q[3]))
        q4, q5 = q[..., 2], q[..., 3]
        ex, wx_local = self._p[2, 0], self._p[3, 0]
        wx, wz = self._rot(q4, wx_local, 0.0)
        wx = wx + ex
        lengths = np.zeros((*q.shape[:-1], len(self.wires)))
        jac = np.zeros((*q.shape[:-1], len(self.wires), 4))

        def place(link: int, local: tuple[float, float, float]) -> tuple[Array, Array, Array, Array]:
            """(x, z, ∂(x, z)/∂q4, ∂(x, z)/∂q5) of a wire point in link 2's frame."""
            x, _, z = local
            if link == 1:
                zero = np.zeros_like(q4)
                return zero + x, zero + z, (zero, zero), (zero, zero)
            if link == 2:
                px, pz = self._rot(q4, x, z)
                px = px + ex
                return px, pz, (pz, -(px - ex)), (0 * pz, 0 * pz)
            px, pz = self._rot(q4 + q5, x, z)
            px, pz = px + wx, pz + wz
            return px, pz, (pz, -(px - ex)), (pz - wz, -(px - wx))

        for k, wire in enumerate(self.wires):
            for (la, pa), (lb, pb) in zip(wire.points[:-1], wire.points[1:], strict=False):
                if la == lb:  # a run inside one link has constant length
                    lengths[..., k] += float(np.linalg.norm(np.subtract(pb, pa)))
                    continue
                ax, az, da4, da5 = place(la, pa)
                bx, bz, db4, db5 = place(lb, pb)
                dx, dy, dz = bx - ax, pb[1] - pa[1], bz - az
                seg = np.sqrt(dx * dx + dy * dy + dz * dz)
                lengths[..., k] += seg
                jac[..., k, 2] += (dx * (db4[0] - da4[0]) + dz * (db4[1] - da4[1])) / seg
                jac[..., k, 3] += (dx * (db5[0] - da5[0]) + dz * (db5[1] - da5[1])) / seg
        return lengths, jac

    def _wire_state_1(self, q4: float, q5: float) -> tuple[Array, Array]:
        """:meth:`wire_state` for one configuration in plain floats (the per-step hot path)."""
        ex, wl = float(self._p[2, 0]), float(self._p[3, 0])
        c4, s4, c45, s45 = math.cos(q4), math.sin(q4), math.cos(q4 + q5), math.sin(q4 + q5)
        wx, wz = ex + wl * c4, -wl * s4
        lengths, jac = np.zeros(len(self.wires)), np.zeros((len(self.wires), 4))
        for k, pts in enumerate(self._wire_points):
            for link_a, xa, ya, za, link_b, xb, yb, zb in pts:
                if link_a == link_b:
                    lengths[k] += math.sqrt((xb - xa) ** 2 + (yb - ya) ** 2 + (zb - za) ** 2)
                    continue
                ends = []
                for link, x, z in ((link_a, xa, za), (link_b, xb, zb)):
                    if link == 1:
                        ends.append((x, z, 0.0, 0.0, 0.0, 0.0))
                    elif link == 2:
                        px, pz = ex + x * c4 + z * s4, -x * s4 + z * c4
                        ends.append((px, pz, pz, ex - px, 0.0, 0.0))
                    else:
                        px, pz = wx + x * c45 + z * s45, wz - x * s45 + z * c45
                        ends.append((px, pz, pz, ex - px, pz - wz, wx - px))
                (ax, az, a4x, a4z, a5x, a5z), (bx, bz, b4x, b4z, b5x, b5z) = ends
                dx, dy, dz = bx - ax, yb - ya, bz - az
                seg = math.sqrt(dx * dx + dy * dy + dz * dz)
                lengths[k] += seg
                jac[k, 2] += (dx * (b4x - a4x) + dz * (b4z - a4z)) / seg
                jac[k, 3] += (dx * (b5x - a5x) + dz * (b5z - a5z)) / seg
        return lengths, jac

    def full_state(self, q: Array) -> tuple[Array, Array, Array, Array]:
        """(wire lengths, wire Jacobian, tip position, tip Jacobian)."""
        return (*self.wire_state(q), *self.tip_jacobian(q))


def wire_torque_map(wire_jacobian: Array) -> Array:
    """A = −J_wᵀ restricted to (q4, q5): joint torques per unit tension ``(..., 2, 3)`` [N·m/N]."""
    return -np.swapaxes(wire_jacobian[..., :, 2:], -1, -2)


def distribute_tensions(
    torque_map: Array, tau45: Array, t_min: float | Array = 5.0, t_max: Array | None = None
) -> tuple[Array, Array]:
    """Wire tensions T ≥ t_min [N] with A T = τ₄₅ (minimum-norm solution shifted along the null space).

    T = A⁺ τ₄₅ + λ n, with n the unit null vector of A (2 × 3, rank 2) chosen positive and λ the
    smallest shift that lifts every tension to ``t_min`` — the least-squares tensions shifted
    along the null space (no torque change). Batched over leading axes.

    Args:
        torque_map: A ``(..., 2, 3)`` from :func:`wire_torque_map`.
        tau45: desired torques of q4, q5 ``(..., 2)`` [N·m].
        t_min: pre-tension [N], ≥ 0.
        t_max: optional tension limits ``(3,)`` [N]; the result is clipped to them.

    Returns:
        (tensions ``(..., 3)`` [N], feasible ``(...)`` bool — False where force closure is lost
        (n not strictly positive) or a limit clipped the result).
    """
    a = np.asarray(torque_map, float)
    tau = np.asarray(tau45, float)
    if a.shape == (2, 3) and tau.shape == (2,) and np.ndim(t_min) == 0 and t_min >= 0:
        return _distribute_1(a, tau, float(t_min), t_max)
    if a.shape[-2:] != (2, 3) or tau.shape[-1] != 2:
        raise ValueError(f"need torque_map (..., 2, 3) and tau45 (..., 2); got {a.shape} and {tau.shape}")
    t_lo = np.asarray(t_min, float)
    if np.any(t_lo < 0) or not np.all(np.isfinite(t_lo)):
        raise ValueError(f"t_min must be finite and >= 0 [N], got {t_min!r}")
    # null vector of a 2×3 matrix: the cross product of its rows
    n = np.cross(a[..., 0, :], a[..., 1, :])
    n = n / np.linalg.norm(n, axis=-1, keepdims=True)
    n = np.where(np.sum(n, axis=-1, keepdims=True) < 0, -n, n)
    gram = a @ np.swapaxes(a, -1, -2)
    t0 = np.einsum("...ji,...j->...i", a, np.linalg.solve(gram, tau[..., None])[..., 0])
    closure = np.all(n > 1e-9, axis=-1)
    n_safe = np.where(closure[..., None], n, 1.0)
    lam = np.max((t_lo - t0) / n_safe, axis=-1)
    t = t0 + lam[..., None] * n_safe
    t = np.where(closure[..., None], t, np.fmax(t0, t_lo))
    feasible = closure.copy()
    if t_max is not None:
        hi = np.asarray(t_max, float)
        feasible &= np.all(t <= hi + 1e-9, axis=-1)
        t = np.fmin(t, hi)
    return t, feasible


def _distribute_1(a: Array, tau: Array, t_min: float, t_max: Array | None) -> tuple[Array, Array]:
    """:func:`distribute_tensions` for one configuration in plain floats (the per-step hot path)."""
    (a0, a1, a2), (b0, b1, b2) = a.tolist()
    n = [a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0]
    norm = math.sqrt(sum(v * v for v in n))
    if sum(n) < 0:
        norm = -norm
    n = [v / norm for v in n]
    g00, g01, g11 = a0 * a0 + a1 * a1 + a2 * a2, a0 * b0 + a1 * b1 + a2 * b2, b0 * b0 + b1 * b1 + b2 * b2
    det = g00 * g11 - g01 * g01
    t4, t5 = float(tau[0]), float(tau[1])
    y0, y1 = (g11 * t4 - g01 * t5) / det, (g00 * t5 - g01 * t4) / det
    t0 = [a0 * y0 + b0 * y1, a1 * y0 + b1 * y1, a2 * y0 + b2 * y1]
    closure = min(n) > 1e-9
    if closure:
        lam = max((t_min - t0[i]) / n[i] for i in range(3))
        t = np.array([t0[i] + lam * n[i] for i in range(3)])
    else:
        t = np.fmax(np.array(t0), t_min)
    feasible = np.bool_(closure)
    if t_max is not None:
        hi = np.asarray(t_max, float)
        feasible = np.bool_(closure and bool(np.all(t <= hi + 1e-9)))
        t = np.fmin(t, hi)
    return t, np.asarray(feasible)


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


SHOULDER = (0.06, BASE_HEIGHT + 0.10)  # (radial, z) of joint 2 in the arm plane [m]
UPPER_ARM, FOREARM = 0.55, 0.40


def arm_plane_ik(radial: Array, z: Array, pitch: Array, azimuth: float = 0.0) -> Array:
    """Closed-form inverse kinematics: joint angles ``(..., 4)`` [rad] placing the scoop tip at
    distance ``radial`` [m] from the azimuth axis and height ``z`` [m] with scoop pitch
    φ = q2 + q4 + q5 [rad] (positive: tip turned down), elbow above the shoulder–wrist line (q4 > 0).

    Raises ``ValueError`` for unreachable targets (naming them).
    """
    r, zz, phi = (np.asarray(a, float) for a in np.broadcast_arrays(radial, z, pitch))
    tr, tz = TOOL_OFFSET[0], TOOL_OFFSET[2]
    # tool offset (x along the scoop, z across) rotated by the pitch, in (radial, z)
    wr = r - (tr * np.cos(phi) + tz * np.sin(phi))
    wz = zz - (-tr * np.sin(phi) + tz * np.cos(phi))
    dr, dy = wr - SHOULDER[0], SHOULDER[1] - wz  # dy: downward
    c4 = (dr**2 + dy**2 - UPPER_ARM**2 - FOREARM**2) / (2 * UPPER_ARM * FOREARM)
    if np.any(np.abs(c4) > 1.0):
        bad = np.argwhere(np.abs(np.atleast_1d(c4)) > 1.0).ravel()[:3]
        raise ValueError(f"tip target(s) at index {bad.tolist()} out of reach (|cos q4| > 1)")
    q4 = np.arccos(c4)
    q2 = np.arctan2(dy, dr) - np.arctan2(FOREARM * np.sin(q4), UPPER_ARM + FOREARM * np.cos(q4))
    q5 = phi - q2 - q4
    return np.stack([np.full_like(q2, azimuth), q2, q4, q5], axis=-1)

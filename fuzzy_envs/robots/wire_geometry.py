"""Specification and geometry of the wire digger (documented in :mod:`fuzzy_envs.robots.wire_digger`):
drive constants, the pull-only wires and their routing :data:`WIRES`, the equivalent serial chain
:func:`wire_digger_spec` and the closed-form arm-plane inverse kinematics :func:`arm_plane_ik`."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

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

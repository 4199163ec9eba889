"""A :class:`~fuzzy_envs.robots.spec.RobotSpec` from a standard DH table, so the seed-000 arms
(``planar2r_kin``, ``planar4r_kin``, ``arm7`` of :mod:`fuzzy_envs.robots.dh`) also exist as a PyBullet
plant and an analytic rigid-body model (SPEC.md §1: "give all three plausible link masses so they also
simulate dynamically").

**Frames.**  With the standard DH transform ``T_i = Rz(θ_i) Tz(d_i) Tx(a_i) Rx(α_i)`` joint ``i`` rotates
about ``z_{i−1}``.  URDF link ``i`` is given the frame ``L_i = F_{i−1} · Rz(q_i + θ_off,i)`` (DH frame
``i−1`` turned by the joint), so every joint axis is the local ``z`` and

    origin of joint i in L_{i−1}:  xyz = (a_{i−1}, 0, d_{i−1}),   R = Rx(α_{i−1}) · Rz(θ_off,i)
    (joint 1: xyz = 0, R = Rz(θ_off,1));   tool point in L_n: (a_n, 0, d_n).

``R`` is written as URDF roll–pitch–yaw (``R = Rz(y) Ry(p) Rx(r)``), gimbal lock handled.  The PyBullet
link frame of link ``i`` is therefore ``L_i``, and the tool point equals :meth:`DHTable.forward_kinematics`
(checked in ``tests/test_dh_spec.py``).

**Inertia (a design choice; the seed gives none).**  Link ``i`` is the segment from ``L_i``'s origin to
``(a_i, 0, d_i)`` — a thin-walled-equivalent solid aluminium-tube rod of ``linear_density`` [kg/m]
(default 4.0 kg/m) and radius ``link_radius`` (0.04 m) — plus a drive (motor + gear + housing) of
``joint_mass`` (1.0 kg), a solid sphere of radius 0.05 m at the joint.  For the 0.75 m links of the 2R
arm that is 4.0 kg per link; arm7 totals 12.8 kg, the class of a 7-DOF arm of 1 m reach.  Both bodies are
physical solids, so the combined tensor is positive definite and satisfies the triangle inequality
(PyBullet keeps it).  Friction is zero; actuators are torque drives with a generous ``torque_limit``
(2000 N·m), because the environments drive them through a stiff joint-position servo and the task is
kinematic.  Gravity defaults to −9.81 m/s² along the base z axis; the kinematic envs switch it off.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from fuzzy_envs.robots.dh import DHTable
from fuzzy_envs.robots.dynamics import rpy_matrix
from fuzzy_envs.robots.spec import Friction, Inertial, JointSpec, LinkSpec, RobotSpec, TorqueActuator

Array = NDArray[np.float64]

__all__ = ["DRIVE_RADIUS", "dh_link_origins", "dh_to_spec", "matrix_to_rpy"]

#: radius of the solid sphere modelling a joint drive [m]
DRIVE_RADIUS = 0.05


def _rx(angle: float) -> Array:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _rz(angle: float) -> Array:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _clean(x: float, tol: float = 1e-12) -> float:
    """Round away floating dust (cos 90° = 6e-17) so generated URDFs are stable and readable."""
    return 0.0 if abs(x) < tol else float(x)


def matrix_to_rpy(rot: Array) -> tuple[float, float, float]:
    """URDF roll, pitch, yaw [rad] of a rotation matrix, ``R = Rz(yaw) Ry(pitch) Rx(roll)``.

    At gimbal lock (pitch = ±90°) roll is set to 0 and the remaining rotation goes into yaw.
    """
    rot = np.asarray(rot, dtype=float)
    if rot.shape != (3, 3) or not np.allclose(rot @ rot.T, np.eye(3), atol=1e-9):
        raise ValueError(f"rot must be a 3×3 rotation matrix, got {rot.tolist()}")
    s = -rot[2, 0]
    if abs(s) > 1.0 - 1e-12:
        pitch = math.copysign(math.pi / 2, s)
        roll = 0.0
        yaw = math.atan2(-rot[0, 1], rot[1, 1])
    else:
        pitch = math.asin(s)
        roll = math.atan2(rot[2, 1], rot[2, 2])
        yaw = math.atan2(rot[1, 0], rot[0, 0])
    return (_clean(roll), _clean(pitch), _clean(yaw))


def dh_link_origins(table: DHTable) -> tuple[list[tuple[Array, Array]], Array]:
    """URDF joint origins ``[(xyz, R), …]`` (one per joint, in the parent link frame) and the tool
    point [m] in the last link frame, from the DH table (module docstring)."""
    n = table.n_joints
    origins: list[tuple[Array, Array]] = []
    for i in range(n):
        if i == 0:
            xyz, rot = np.zeros(3), _rz(table.theta_offset[0])
        else:
            xyz = np.array([table.a[i - 1], 0.0, table.d[i - 1]])
            rot = _rx(table.alpha[i - 1]) @ _rz(table.theta_offset[i])
        origins.append((xyz, rot))
    tool = np.array([table.a[n - 1], 0.0, table.d[n - 1]])
    return origins, tool


def _link_inertial(a: float, d: float, linear_density: float, link_radius: float, joint_mass: float) -> Inertial:
    """Rod from (0, 0, 0) to (a, 0, d) [m] plus a drive sphere at the origin (module docstring)."""
    drive_moment = 0.4 * joint_mass * DRIVE_RADIUS**2
    drive = Inertial(mass=joint_mass, com=(0.0, 0.0, 0.0), inertia=(drive_moment,) * 3 + (0.0, 0.0, 0.0))
    length = math.hypot(a, d)
    if length < 1e-9:
        return drive
    m_rod = linear_density * length
    u = np.array([a, 0.0, d]) / length
    axial = 0.5 * m_rod * link_radius**2
    transverse = m_rod * (3.0 * link_radius**2 + length**2) / 12.0
    tensor = axial * np.outer(u, u) + transverse * (np.eye(3) - np.outer(u, u))
    return drive.combined_with(m_rod, (0.5 * a, 0.0, 0.5 * d), tensor)


def dh_to_spec(
    table: DHTable,
    *,
    linear_density: float = 4.0,
    link_radius: float = 0.04,
    joint_mass: float = 1.0,
    torque_limit: float = 2000.0,
    velocity_limit: float = 10.0,
    gravity: tuple[float, float, float] = (0.0, 0.0, -9.81),
) -> RobotSpec:
    """The :class:`RobotSpec` of a DH arm.

    Args:
        table: the DH table (revolute joints; limits taken from ``q_min``/``q_max``).
        linear_density: mass per length of a link tube [kg/m] (> 0).
        link_radius: tube radius used for the inertia [m] (> 0).
        joint_mass: mass of each joint drive [kg] (> 0).
        torque_limit: joint torque saturation [N·m] (> 0).
        velocity_limit: joint speed limit written to the URDF [rad/s] (> 0).
        gravity: world gravity [m/s²] (the base frame is the world frame).
    """
    if not isinstance(table, DHTable):
        raise TypeError(f"table must be a DHTable, got {type(table).__name__}")
    for name, value in (
        ("linear_density", linear_density),
        ("link_radius", link_radius),
        ("joint_mass", joint_mass),
        ("torque_limit", torque_limit),
        ("velocity_limit", velocity_limit),
    ):
        if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    origins, tool = dh_link_origins(table)
    joints, links = [], []
    for i, (xyz, rot) in enumerate(origins):
        rpy = matrix_to_rpy(rot)
        if not np.allclose(rpy_matrix(rpy), rot, atol=1e-9):  # guards the rpy conversion itself
            raise AssertionError(f"rpy conversion failed for joint {i + 1}: {rpy}")
        joints.append(
            JointSpec(
                name=f"joint{i + 1}",
                origin_xyz=tuple(_clean(v) for v in xyz),  # type: ignore[arg-type]
                origin_rpy=rpy,
                axis=(0.0, 0.0, 1.0),
                lower=float(table.q_min[i]),
                upper=float(table.q_max[i]),
                velocity_limit=float(velocity_limit),
                friction=Friction(),
                actuator=TorqueActuator(float(torque_limit)),
            )
        )
        a, d = table.a[i], table.d[i]
        links.append(
            LinkSpec(
                name=f"link{i + 1}",
                inertial=_link_inertial(a, d, linear_density, link_radius, joint_mass),
                visual_length=max(abs(a), 0.05),
                visual_width=2 * link_radius,
                visual_start=min(a, 0.0),
                rgba=(0.8, 0.45, 0.1, 1.0) if i % 2 else (0.6, 0.6, 0.7, 1.0),
            )
        )
    spec = RobotSpec(
        name=table.name,
        joints=tuple(joints),
        links=tuple(links),
        tool_offset=tuple(_clean(v) for v in tool),  # type: ignore[arg-type]
        gravity=gravity,
        description=f"DH arm {table.name} (seed 000), masses from fuzzy_envs.robots.dh_spec",
    )
    return spec

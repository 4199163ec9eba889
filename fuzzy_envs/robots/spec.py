"""Robot specifications: frozen dataclasses from which both the PyBullet plant and the analytic model are built.

A :class:`RobotSpec` is a serial chain of revolute joints. Joint ``i`` connects link ``i-1``
(link 0 is the fixed base) to link ``i``; its ``origin_xyz``/``origin_rpy`` place the joint frame
in the parent link frame (the URDF convention), the child link frame *is* the joint frame after
the rotation ``q_i`` about ``axis``. Inertial data are expressed in the link frame about the
link's centre of mass.

Everything is in SI units: m, kg, kg·m², rad, s, N·m, V, A, Ω.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import NDArray

from fuzzy_envs import validation as check

Vec3 = tuple[float, float, float]


def _finite(name: str, value: float, *, positive: bool = False, nonneg: bool = False) -> None:
    """:func:`fuzzy_envs.validation.real_number` with the spec's two kinds of bound."""
    lo = 0.0 if positive or nonneg else None
    check.real_number(name, value, lo, lo_open=positive)


@dataclass(frozen=True)
class Inertial:
    """Mass [kg], centre of mass ``com`` [m] in the link frame and the inertia tensor about the COM
    [kg·m²] in the link frame, as ``(ixx, iyy, izz, ixy, ixz, iyz)``.

    The tensor must be positive definite and satisfy the triangle inequalities
    (ixx + iyy ≥ izz, …): PyBullet silently zeroes a tensor that breaks them, which would make
    the plant disagree with the analytic model.
    """

    mass: float
    com: Vec3 = (0.0, 0.0, 0.0)
    inertia: tuple[float, float, float, float, float, float] = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        _finite("mass", self.mass, positive=True)
        tensor = self.tensor
        if not np.all(np.isfinite(tensor)):
            raise ValueError(f"inertia must be finite, got {self.inertia}")
        eig = np.linalg.eigvalsh(tensor)
        tol = 1e-12 * max(1.0, float(np.max(np.abs(eig))))
        if eig.min() < -tol:
            raise ValueError(f"inertia tensor {self.inertia} is not positive semi-definite")
        a, b, c = np.sort(eig)
        if a + b < c - tol:
            raise ValueError(
                f"inertia tensor {self.inertia} breaks the triangle inequality (principal moments {eig}); "
                "PyBullet would silently zero it"
            )

    @property
    def tensor(self) -> NDArray[np.float64]:
        """The 3×3 inertia tensor about the COM [kg·m²]."""
        ixx, iyy, izz, ixy, ixz, iyz = self.inertia
        return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]], dtype=float)

    def combined_with(self, mass: float, position: Vec3, inertia: NDArray[np.float64] | None = None) -> Inertial:
        """This body rigidly joined with another of ``mass`` [kg] whose COM is at ``position`` [m]
        (link frame) and whose inertia about its own COM is ``inertia`` (default: a point mass).

        Parallel-axis theorem; the result is again about the combined COM.
        """
        _finite("payload mass", mass, nonneg=True)
        if mass == 0.0:
            return self
        m1, m2 = self.mass, mass
        c1, c2 = np.asarray(self.com, float), np.asarray(position, float)
        m = m1 + m2
        c = (m1 * c1 + m2 * c2) / m
        i2 = np.zeros((3, 3)) if inertia is None else np.asarray(inertia, float)

        def shift(mass_: float, d: NDArray[np.float64]) -> NDArray[np.float64]:
            return mass_ * (float(d @ d) * np.eye(3) - np.outer(d, d))

        tensor = self.tensor + shift(m1, c1 - c) + i2 + shift(m2, c2 - c)
        return Inertial(
            mass=m,
            com=(float(c[0]), float(c[1]), float(c[2])),
            inertia=(
                float(tensor[0, 0]),
                float(tensor[1, 1]),
                float(tensor[2, 2]),
                float(tensor[0, 1]),
                float(tensor[0, 2]),
                float(tensor[1, 2]),
            ),
        )

    def scaled(self, factor: float) -> Inertial:
        """Mass and inertia scaled by ``factor`` (a uniform density change; COM unchanged)."""
        _finite("scale factor", factor, positive=True)
        return Inertial(self.mass * factor, self.com, tuple(factor * v for v in self.inertia))  # type: ignore[arg-type]


@dataclass(frozen=True)
class Friction:
    """Joint friction torque  f(q̇) = b q̇ + [f_c + (f_s − f_c) exp(−(q̇/v_s)²)] · sgn_ε(q̇)  [N·m].

    ``viscous`` b [N·m·s/rad], ``coulomb`` f_c [N·m], ``static`` f_s [N·m] (Stribeck peak; equal to
    f_c by default, i.e. no Stribeck effect), ``stribeck_velocity`` v_s [rad/s].
    ``sgn_ε(v) = tanh(v/ε)`` with ``smoothing_velocity`` ε [rad/s]: a regularised sign, because the
    plant is integrated explicitly and a discontinuous sign chatters; ε is chosen per robot so that
    ε ≫ f_c·dt/M_ii keeps the explicit step stable. The analytic model uses the same function, so
    plant and model agree exactly; a controller's *nominal* friction may differ.
    """

    viscous: float = 0.0
    coulomb: float = 0.0
    static: float | None = None
    stribeck_velocity: float = 0.1
    smoothing_velocity: float = 1e-2

    def __post_init__(self) -> None:
        for name in ("viscous", "coulomb"):
            _finite(name, getattr(self, name), nonneg=True)
        if self.static is not None:
            _finite("static", self.static, nonneg=True)
        _finite("stribeck_velocity", self.stribeck_velocity, positive=True)
        _finite("smoothing_velocity", self.smoothing_velocity, positive=True)

    @property
    def static_level(self) -> float:
        return self.coulomb if self.static is None else self.static


@dataclass(frozen=True)
class TorqueActuator:
    """A direct-drive (or current-controlled) joint: the action is the joint torque [N·m],
    saturated at ±``limit``."""

    limit: float
    kind: str = field(default="torque", init=False)

    def __post_init__(self) -> None:
        _finite("torque limit", self.limit, positive=True)

    @property
    def input_limit(self) -> float:
        """Saturation of the actuator input (N·m)."""
        return self.limit

    @property
    def input_gain(self) -> float:
        """Joint torque per unit input at rest [N·m per N·m]."""
        return 1.0

    @property
    def velocity_damping(self) -> float:
        """Torque lost per joint velocity at constant input [N·m·s/rad]."""
        return 0.0

    @property
    def unit(self) -> str:
        return "N·m"


@dataclass(frozen=True)
class DCMotorActuator:
    """A geared permanent-magnet DC motor driven by a voltage amplifier; the action is the
    armature voltage [V], saturated at ±``voltage_limit``.

    Quasi-static armature (inductance neglected: L/R ≪ control period)::

        i = (V − k_e N q̇) / R,     τ_joint = η N k_t i

    so τ = (η N k_t / R)·V − (η N² k_t k_e / R)·q̇ — back-EMF acts as viscous damping.
    ``gear_ratio`` N [-], ``efficiency`` η [-], ``torque_constant`` k_t [N·m/A],
    ``back_emf_constant`` k_e [V·s/rad], ``resistance`` R [Ω]. Rotor inertia is lumped into the
    link inertia of the spec (documented per robot).
    """

    gear_ratio: float
    torque_constant: float
    back_emf_constant: float
    resistance: float
    voltage_limit: float
    efficiency: float = 1.0
    kind: str = field(default="dc_motor", init=False)

    def __post_init__(self) -> None:
        for name in ("gear_ratio", "torque_constant", "back_emf_constant", "resistance", "voltage_limit"):
            _finite(name, getattr(self, name), positive=True)
        if not 0.0 < self.efficiency <= 1.0:
            raise ValueError(f"efficiency must be in (0, 1], got {self.efficiency!r}")

    @property
    def input_limit(self) -> float:
        return self.voltage_limit

    @property
    def input_gain(self) -> float:
        """Joint torque per volt at rest [N·m/V]."""
        return self.efficiency * self.gear_ratio * self.torque_constant / self.resistance

    @property
    def velocity_damping(self) -> float:
        """Back-EMF damping at the joint [N·m·s/rad]."""
        return self.input_gain * self.gear_ratio * self.back_emf_constant

    @property
    def unit(self) -> str:
        return "V"


Actuator = TorqueActuator | DCMotorActuator


@dataclass(frozen=True)
class JointSpec:
    """A revolute joint: placement in the parent link frame, axis (unit, child frame), position
    limits [rad], velocity limit [rad/s], friction and actuator."""

    name: str
    origin_xyz: Vec3
    origin_rpy: Vec3
    axis: Vec3
    lower: float
    upper: float
    velocity_limit: float
    friction: Friction
    actuator: Actuator

    def __post_init__(self) -> None:
        if not self.lower < self.upper:
            raise ValueError(f"joint {self.name}: lower limit {self.lower} must be < upper {self.upper}")
        n = float(np.linalg.norm(self.axis))
        if not abs(n - 1.0) < 1e-9:
            raise ValueError(f"joint {self.name}: axis {self.axis} must be a unit vector")


@dataclass(frozen=True)
class LinkSpec:
    """A rigid link: inertial data and a visual shape (a box of ``visual_length`` [m] along the
    link's x axis with square section ``visual_width`` [m], from ``visual_start`` [m])."""

    name: str
    inertial: Inertial
    visual_length: float = 0.1
    visual_width: float = 0.03
    visual_start: float = 0.0
    rgba: tuple[float, float, float, float] = (0.6, 0.6, 0.7, 1.0)


@dataclass(frozen=True)
class RobotSpec:
    """A fixed-base serial robot with revolute joints.

    ``tool_offset`` [m]: the tool point (end effector, payload attachment) in the last link frame.
    ``gravity`` [m/s²]: the world gravity vector (the base frame is the world frame).
    """

    name: str
    joints: tuple[JointSpec, ...]
    links: tuple[LinkSpec, ...]
    tool_offset: Vec3
    gravity: Vec3 = (0.0, 0.0, -9.81)
    description: str = ""
    payload_kg: float = 0.0

    def __post_init__(self) -> None:
        if len(self.joints) != len(self.links) or not self.joints:
            raise ValueError("a RobotSpec needs one link per joint (and at least one joint)")

    @property
    def n_dof(self) -> int:
        return len(self.joints)

    @property
    def input_limits(self) -> NDArray[np.float64]:
        """Actuator input saturation per joint (N·m or V)."""
        return np.array([j.actuator.input_limit for j in self.joints], dtype=float)

    def with_payload(self, mass_kg: float, offset: Vec3 | None = None) -> RobotSpec:
        """This robot carrying a point mass ``mass_kg`` [kg] at the tool point (or at ``offset`` [m]
        in the last link frame), merged into the last link's inertial (parallel-axis theorem)."""
        if not isinstance(mass_kg, int | float) or not math.isfinite(mass_kg) or mass_kg < 0:
            raise ValueError(f"payload_kg must be a finite number >= 0 [kg], got {mass_kg!r}")
        if mass_kg == 0:
            return self
        last = self.links[-1]
        where = self.tool_offset if offset is None else offset
        merged = replace(last, inertial=last.inertial.combined_with(float(mass_kg), where))
        return replace(self, links=(*self.links[:-1], merged), payload_kg=self.payload_kg + float(mass_kg))

    def with_link_scaling(self, factors: NDArray[np.float64] | list[float]) -> RobotSpec:
        """Masses and inertias of link i scaled by ``factors[i]`` (parameter perturbation)."""
        f = np.asarray(factors, float)
        if f.shape != (self.n_dof,):
            raise ValueError(f"need {self.n_dof} scale factors, got shape {f.shape}")
        links = tuple(replace(lk, inertial=lk.inertial.scaled(float(s))) for lk, s in zip(self.links, f))
        return replace(self, links=links)

    def with_friction(self, frictions: tuple[Friction, ...]) -> RobotSpec:
        """The same robot with other joint friction (e.g. an unmodelled Stribeck effect)."""
        if len(frictions) != self.n_dof:
            raise ValueError(f"need {self.n_dof} Friction entries, got {len(frictions)}")
        return replace(self, joints=tuple(replace(j, friction=f) for j, f in zip(self.joints, frictions)))


def box_inertia(mass: float, lx: float, ly: float, lz: float) -> tuple[float, float, float, float, float, float]:
    """Inertia about the COM of a solid box of side lengths l* [m] (always physically consistent)."""
    k = mass / 12.0
    return (k * (ly**2 + lz**2), k * (lx**2 + lz**2), k * (lx**2 + ly**2), 0.0, 0.0, 0.0)


def planar_inertia(izz: float, thickness_ratio: float = 0.6) -> tuple[float, float, float, float, float, float]:
    """A diagonal tensor with a given moment ``izz`` about the joint-parallel axis [kg·m²] and
    in-plane moments that satisfy the triangle inequality (a slender link: ixx small, iyy ≈ izz).

    Only ``izz`` matters for a planar arm whose joint axes are all parallel to z; the other two
    moments are chosen physically consistent so PyBullet keeps the tensor.
    """
    ixx = thickness_ratio * izz * 0.1
    iyy = izz - 0.5 * ixx
    return (ixx, iyy, izz, 0.0, 0.0, 0.0)

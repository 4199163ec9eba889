"""Analytic rigid-body dynamics of a :class:`~fuzzy_envs.robots.spec.RobotSpec`.

:class:`RigidBodyModel` implements the :class:`~fuzzy_envs.policy.DynamicsModel` protocol with the
recursive Newton–Euler algorithm (Luh, Walker & Paul 1980), vectorised over a batch of states:

    τ = M(q) q̈ + C(q, q̇) q̇ + g(q) + f(q̇)

The mass matrix is obtained column by column from RNEA with q̇ = 0, g = 0 (one batched call).
:class:`TwoLinkPlanarModel` is the closed form of the same equations for 2R arms with parallel
axes; it is exact for those robots and ~20× cheaper per call, so controllers that run every
control period use it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from fuzzy_envs.robots.spec import Friction, RobotSpec

Array = NDArray[np.float64]


def rpy_matrix(rpy: tuple[float, float, float]) -> Array:
    """Rotation matrix of URDF roll-pitch-yaw angles [rad]: R = Rz(y) Ry(p) Rx(r)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def axis_rotation(axis: Array, angle: Array) -> Array:
    """Batched Rodrigues rotation about unit ``axis`` (3,) by ``angle`` (B,) [rad] → (B, 3, 3)."""
    k = np.asarray(axis, float)
    kx = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    s = np.sin(angle)[:, None, None]
    c = np.cos(angle)[:, None, None]
    return np.eye(3) + s * kx + (1.0 - c) * (kx @ kx)


class FrictionModel:
    """Friction of a chain precomputed into arrays, for the per-step hot path."""

    def __init__(self, frictions: tuple[Friction, ...]) -> None:
        self.b = np.array([f.viscous for f in frictions])
        self.fc = np.array([f.coulomb for f in frictions])
        self.dfs = np.array([f.static_level - f.coulomb for f in frictions])
        self.inv_vs2 = np.array([1.0 / f.stribeck_velocity**2 for f in frictions])
        self.inv_eps = np.array([1.0 / f.smoothing_velocity for f in frictions])
        self.has_stribeck = bool(np.any(self.dfs != 0.0))

    def __call__(self, qd: Array) -> Array:
        return self.b * qd + self.dry(qd)

    def dry(self, qd: Array) -> Array:
        """The Coulomb (+ Stribeck) part only [N·m]; the viscous part is b·q̇."""
        level = self.fc + self.dfs * np.exp(-(qd * qd) * self.inv_vs2) if self.has_stribeck else self.fc
        return level * np.tanh(qd * self.inv_eps)


class RigidBodyModel:
    """RNEA model of a serial revolute chain built from a :class:`RobotSpec`.

    All methods accept ``(n,)`` or batched ``(..., n)`` arrays [rad, rad/s, rad/s²] and return
    torques [N·m] of the same leading shape (mass matrix: ``(..., n, n)`` [kg·m²]).
    """

    def __init__(self, spec: RobotSpec, include_friction: bool = True) -> None:
        self.spec = spec
        self.n_dof = spec.n_dof
        self.include_friction = include_friction
        self._friction = FrictionModel(tuple(j.friction for j in spec.joints))
        self._origin_p = np.array([j.origin_xyz for j in spec.joints], float)  # (n, 3)
        self._origin_r = np.array([rpy_matrix(j.origin_rpy) for j in spec.joints])  # (n, 3, 3)
        self._axis = np.array([j.axis for j in spec.joints], float)
        self._mass = np.array([lk.inertial.mass for lk in spec.links])
        self._com = np.array([lk.inertial.com for lk in spec.links], float)
        self._inertia = np.array([lk.inertial.tensor for lk in spec.links])
        self._gravity = np.asarray(spec.gravity, float)

    # --- the protocol -------------------------------------------------------------------------
    def inverse_dynamics(self, q: Array, qd: Array, qdd: Array) -> Array:
        """τ = M q̈ + C q̇ + g + f [N·m] (friction only if ``include_friction``)."""
        q, qd, qdd = (np.asarray(a, float) for a in (q, qd, qdd))
        tau = self.rnea(q, qd, qdd, gravity=True)
        if self.include_friction:
            tau = tau + self._friction(np.broadcast_to(qd, tau.shape))
        return tau

    def mass_matrix(self, q: Array) -> Array:
        q = np.asarray(q, float)
        lead = q.shape[:-1]
        n = self.n_dof
        qb = np.repeat(q.reshape(-1, 1, n), n, axis=1).reshape(-1, n)
        eye = np.tile(np.eye(n), (qb.shape[0] // n, 1))
        cols = self.rnea(qb, np.zeros_like(qb), eye, gravity=False)  # row k = column k of M
        m = cols.reshape(-1, n, n).transpose(0, 2, 1)
        return m.reshape((*lead, n, n))

    def coriolis(self, q: Array, qd: Array) -> Array:
        q, qd = np.asarray(q, float), np.asarray(qd, float)
        return self.rnea(q, qd, np.zeros(np.broadcast_shapes(q.shape, qd.shape)), gravity=False)

    def gravity(self, q: Array) -> Array:
        q = np.asarray(q, float)
        return self.rnea(q, np.zeros_like(q), np.zeros_like(q), gravity=True)

    def friction(self, qd: Array) -> Array:
        qd = np.asarray(qd, float)
        return self._friction(qd) if self.include_friction else np.zeros_like(qd)

    def forward_dynamics(self, q: Array, qd: Array, tau: Array) -> Array:
        """q̈ = M⁻¹ (τ − C q̇ − g − f) [rad/s²]."""
        q, qd, tau = (np.asarray(a, float) for a in (q, qd, tau))
        bias = self.inverse_dynamics(q, qd, np.zeros(np.broadcast_shapes(q.shape, qd.shape)))
        return np.linalg.solve(self.mass_matrix(q), (tau - bias)[..., None])[..., 0]

    # --- RNEA ---------------------------------------------------------------------------------
    def rnea(self, q: Array, qd: Array, qdd: Array, gravity: bool = True) -> Array:
        """Rigid-body inverse dynamics without friction, batched over leading dimensions."""
        shape = np.broadcast_shapes(q.shape, qd.shape, qdd.shape)
        n = self.n_dof
        if shape[-1] != n:
            raise ValueError(f"expected joint arrays of length {n}, got shape {shape}")
        q, qd, qdd = (np.broadcast_to(a, shape).reshape(-1, n) for a in (q, qd, qdd))
        batch = q.shape[0]
        # rotation from link i frame to parent frame: R_i = R_origin · Rot(axis, q_i)
        rot = [self._origin_r[i] @ axis_rotation(self._axis[i], q[:, i]) for i in range(n)]
        w = np.zeros((batch, 3))
        dw = np.zeros((batch, 3))
        dv = np.broadcast_to(-self._gravity if gravity else np.zeros(3), (batch, 3)).copy()
        forces, torques = [], []
        for i in range(n):
            rt = rot[i].transpose(0, 2, 1)
            p = self._origin_p[i]
            # origin acceleration of frame i, expressed in the parent frame, then rotated
            dv_parent = dv + np.cross(dw, p) + np.cross(w, np.cross(w, p))
            a = self._axis[i]
            w_in = np.einsum("bij,bj->bi", rt, w)
            w = w_in + qd[:, i, None] * a
            dw = np.einsum("bij,bj->bi", rt, dw) + qdd[:, i, None] * a + np.cross(w_in, qd[:, i, None] * a)
            dv = np.einsum("bij,bj->bi", rt, dv_parent)
            c = self._com[i]
            dvc = dv + np.cross(dw, c) + np.cross(w, np.cross(w, c))
            inertia = self._inertia[i]
            iw = w @ inertia.T
            forces.append(self._mass[i] * dvc)
            torques.append(dw @ inertia.T + np.cross(w, iw))
        tau = np.empty((batch, n))
        f_next = np.zeros((batch, 3))
        n_next = np.zeros((batch, 3))
        for i in range(n - 1, -1, -1):
            if i < n - 1:
                r_next = rot[i + 1]
                f_child = np.einsum("bij,bj->bi", r_next, f_next)
                n_child = np.einsum("bij,bj->bi", r_next, n_next)
                p_next = self._origin_p[i + 1]
                moment = n_child + np.cross(p_next, f_child)
            else:
                f_child = np.zeros((batch, 3))
                moment = np.zeros((batch, 3))
            f_i = forces[i] + f_child
            n_i = torques[i] + moment + np.cross(self._com[i], forces[i])
            tau[:, i] = n_i @ self._axis[i]
            f_next, n_next = f_i, n_i
        return tau.reshape(shape)


@dataclass(frozen=True)
class TwoLinkParameters:
    """Lumped parameters of a 2R arm with parallel joint axes (Spong/Kelly notation).

    M = [[a + 2b c2, d + b c2], [d + b c2, d]] ,  C q̇ = b s2 [−q̇2(2q̇1 + q̇2), q̇1²],
    g = g0 [e1 s1 + e2 s12, e2 s12] for angles measured from the downward vertical (sin form) —
    or zero for a horizontal arm.  a, b, d [kg·m²], e1, e2 [kg·m], g0 [m/s²].
    """

    a: float
    b: float
    d: float
    e1: float = 0.0
    e2: float = 0.0
    g0: float = 0.0


class TwoLinkPlanarModel:
    """Closed-form dynamics of a 2R arm (the seed-004 model form), with optional friction.

    Equal to :class:`RigidBodyModel` for the 2-DOF robots of this project (tested); cheaper, so
    it is what ``nominal_model()`` returns for them.
    """

    n_dof = 2

    def __init__(self, params: TwoLinkParameters, frictions: tuple[Friction, ...] | None = None) -> None:
        self.params = params
        self.frictions = frictions
        self._friction = FrictionModel(frictions) if frictions is not None else None

    def mass_matrix(self, q: Array) -> Array:
        p = self.params
        c2 = np.cos(np.asarray(q, float)[..., 1])
        m = np.empty((*c2.shape, 2, 2))
        m[..., 0, 0] = p.a + 2.0 * p.b * c2
        m[..., 0, 1] = m[..., 1, 0] = p.d + p.b * c2
        m[..., 1, 1] = p.d
        return m

    def coriolis(self, q: Array, qd: Array) -> Array:
        q, qd = np.asarray(q, float), np.asarray(qd, float)
        hs2 = self.params.b * np.sin(q[..., 1])
        out = np.empty(np.broadcast_shapes(q.shape, qd.shape))
        out[..., 0] = -hs2 * qd[..., 1] * (2.0 * qd[..., 0] + qd[..., 1])
        out[..., 1] = hs2 * qd[..., 0] ** 2
        return out

    def gravity(self, q: Array) -> Array:
        p = self.params
        q = np.asarray(q, float)
        s12 = np.sin(q[..., 0] + q[..., 1])
        out = np.empty(q.shape)
        out[..., 0] = p.g0 * (p.e1 * np.sin(q[..., 0]) + p.e2 * s12)
        out[..., 1] = p.g0 * p.e2 * s12
        return out

    def friction(self, qd: Array) -> Array:
        qd = np.asarray(qd, float)
        return self._friction(qd) if self._friction is not None else np.zeros_like(qd)

    def inverse_dynamics(self, q: Array, qd: Array, qdd: Array) -> Array:
        q, qd, qdd = (np.asarray(a, float) for a in (q, qd, qdd))
        m = self.mass_matrix(q)
        return (
            np.einsum("...ij,...j->...i", m, qdd) + self.coriolis(q, qd) + self.gravity(q) + self.friction(qd)
        )

    def forward_dynamics(self, q: Array, qd: Array, tau: Array) -> Array:
        q, qd, tau = (np.asarray(a, float) for a in (q, qd, tau))
        bias = self.coriolis(q, qd) + self.gravity(q) + self.friction(qd)
        return np.linalg.solve(self.mass_matrix(q), (tau - bias)[..., None])[..., 0]


def two_link_parameters(spec: RobotSpec) -> TwoLinkParameters:
    """Lumped parameters of a 2R spec whose joints both rotate about z with link 2 attached at
    (l1, 0, 0) of link 1 and COMs on the links' x axes (all 2-DOF robots of this project).

    Gravity: nonzero only if gravity lies in the plane of motion; angles are then measured from
    the direction of gravity (link hanging down at q = 0), which the builders arrange.
    """
    if spec.n_dof != 2:
        raise ValueError(f"two_link_parameters needs a 2-DOF spec, {spec.name} has {spec.n_dof}")
    j1, j2 = spec.joints
    l1 = float(np.linalg.norm(j2.origin_xyz))
    (m1, m2) = (lk.inertial.mass for lk in spec.links)
    lc1 = spec.links[0].inertial.com[0]
    lc2 = spec.links[1].inertial.com[0]
    i1 = spec.links[0].inertial.tensor @ np.asarray(j1.axis) @ np.asarray(j1.axis)
    i2 = spec.links[1].inertial.tensor @ np.asarray(j2.axis) @ np.asarray(j2.axis)
    a, b, d, e1, e2 = lumped_two_link(m1, m2, lc1, lc2, i1, i2, l1)
    return TwoLinkParameters(a=a, b=b, d=d, e1=e1, e2=e2, g0=in_plane_gravity(spec))


def lumped_two_link(m1: Any, m2: Any, lc1: Any, lc2: Any, i1: Any, i2: Any, l1: float) -> tuple[Any, ...]:
    """(a, b, d, e1, e2) of :class:`TwoLinkParameters` from link masses [kg], COM distances [m], inertias
    about the joint axis at the COM [kg·m²] and l1 [m]; scalars or arrays (one value per arm)."""
    a = i1 + i2 + m1 * lc1**2 + m2 * (l1**2 + lc2**2)
    b = m2 * l1 * lc2
    d = i2 + m2 * lc2**2
    return a, b, d, m1 * lc1 + m2 * l1, m2 * lc2


def in_plane_gravity(spec: RobotSpec) -> float:
    """|g| in the plane of motion of a 2R spec [m/s²]: the part orthogonal to joint 1's axis (in world)."""
    j1 = spec.joints[0]
    axis_world = rpy_matrix(j1.origin_rpy) @ np.asarray(j1.axis)
    g = np.asarray(spec.gravity, float)
    return float(np.linalg.norm(g - (g @ axis_world) * axis_world))

"""Batched kinematics and dynamics of one serial revolute :class:`~fuzzy_envs.robots.spec.RobotSpec` for N arms.

The general path of :mod:`fuzzy_envs.vector` (the 2R arms use the closed form of
:mod:`fuzzy_envs.vector.dynamics`): forward kinematics of the link frames (the URDF frames PyBullet simulates),
the mass matrix in its Jacobian form M(q) = Σ_i m_i J_v,iᵀ J_v,i + J_ω,iᵀ (R_i I_i R_iᵀ) J_ω,i (one pass over the
links instead of n RNEA passes), the bias C(q, q̇) q̇ + g(q) by RNEA
(:meth:`fuzzy_envs.robots.dynamics.RigidBodyModel.rnea`), and the tool point. Arrays are arm-major: q (N, n),
positions (N, 3), M (N, n, n). Agreement with PyBullet's ``calculateMassMatrix``/``calculateInverseDynamics``
and with its Featherstone integration is at round-off (``tests/test_vector_kinematic.py``).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from fuzzy_envs.robots.dynamics import RigidBodyModel, axis_rotation, rpy_matrix
from fuzzy_envs.robots.spec import RobotSpec

Array = NDArray[np.float64]


class SerialChainBatch:
    """Batched model of ``spec`` (revolute joints, any axes; friction is not part of it)."""

    def __init__(self, spec: RobotSpec) -> None:
        self.spec = spec
        self.n_dof = n = spec.n_dof
        self._rnea = RigidBodyModel(spec, include_friction=False)
        self._origin_p = np.array([j.origin_xyz for j in spec.joints], float)  # (n, 3) in the parent frame
        self._origin_r = np.array([rpy_matrix(j.origin_rpy) for j in spec.joints])  # (n, 3, 3)
        self._axis = np.array([j.axis for j in spec.joints], float)  # (n, 3) in the joint (child) frame
        self._mass = np.array([lk.inertial.mass for lk in spec.links])
        self._com = np.array([lk.inertial.com for lk in spec.links], float)
        self._inertia = np.array([lk.inertial.tensor for lk in spec.links])
        self._tool = np.asarray(spec.tool_offset, float)
        self._z_axes = bool(np.all(self._axis == (0.0, 0.0, 1.0)))
        self._tri = [np.arange(i + 1) for i in range(n)]

    # --- kinematics ------------------------------------------------------------------------------------------
    def frames(self, q: Array) -> tuple[Array, Array]:
        """World rotations (N, n, 3, 3) and origins (N, n, 3) [m] of the link frames at ``q`` (N, n) [rad]."""
        q = np.asarray(q, float)
        batch, n = q.shape
        rot = np.empty((batch, n, 3, 3))
        pos = np.empty((batch, n, 3))
        r_parent = np.broadcast_to(np.eye(3), (batch, 3, 3))
        p_parent = np.zeros((batch, 3))
        for i in range(n):
            joint = _rz(q[:, i]) if self._z_axes else axis_rotation(self._axis[i], q[:, i])
            pos[:, i] = p_parent + r_parent @ self._origin_p[i]
            rot[:, i] = (r_parent @ self._origin_r[i]) @ joint
            r_parent, p_parent = rot[:, i], pos[:, i]
        return rot, pos

    def tool_position(self, q: Array, frames: tuple[Array, Array] | None = None) -> Array:
        """World position (N, 3) [m] of the tool point (``spec.tool_offset`` in the last link frame)."""
        rot, pos = self.frames(q) if frames is None else frames
        return pos[:, -1] + rot[:, -1] @ self._tool

    # --- dynamics --------------------------------------------------------------------------------------------
    def mass_matrix(self, q: Array, frames: tuple[Array, Array] | None = None) -> Array:
        """M(q) (N, n, n) [kg·m²] in the Jacobian form (module docstring)."""
        rot, pos = self.frames(q) if frames is None else frames
        batch, n = pos.shape[:2]
        axes = np.einsum("bnij,nj->bni", rot, self._axis)  # joint axes in the world (N, n, 3)
        m = np.zeros((batch, n, n))
        for i in range(n):
            k = i + 1
            com = pos[:, i] + rot[:, i] @ self._com[i]
            jv = np.cross(axes[:, :k], com[:, None, :] - pos[:, :k])  # (N, k, 3): rows = columns of J_v,i
            jw = axes[:, :k]
            inertia = rot[:, i] @ self._inertia[i] @ rot[:, i].transpose(0, 2, 1)
            m[:, :k, :k] += self._mass[i] * (jv @ jv.transpose(0, 2, 1)) + jw @ inertia @ jw.transpose(0, 2, 1)
        return m

    def bias(self, q: Array, qd: Array) -> Array:
        """C(q, q̇) q̇ + g(q) (N, n) [N·m] by RNEA with q̈ = 0 (the spec's gravity)."""
        return self._rnea.rnea(q, qd, np.zeros_like(q), gravity=True)

    def forward_dynamics(self, q: Array, qd: Array, tau: Array) -> Array:
        """q̈ = M⁻¹(τ − C q̇ − g) (N, n) [rad/s²]."""
        return np.linalg.solve(self.mass_matrix(q), (tau - self.bias(q, qd))[..., None])[..., 0]


def _rz(angle: Array) -> Array:
    c, s = np.cos(angle), np.sin(angle)
    out = np.zeros((len(angle), 3, 3))
    out[:, 0, 0], out[:, 0, 1], out[:, 1, 0], out[:, 1, 1], out[:, 2, 2] = c, -s, s, c, 1.0
    return out

"""Kinematics of the wire digger: vectorised forward kinematics, point and tip Jacobians, wire
lengths and the wire Jacobian J_w = ∂l/∂q (geometry in :mod:`fuzzy_envs.robots.wire_geometry`)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from fuzzy_envs.robots.dynamics import axis_rotation, rpy_matrix
from fuzzy_envs.robots.spec import RobotSpec
from fuzzy_envs.robots.wire_geometry import WIRES, WireSpec

Array = NDArray[np.float64]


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

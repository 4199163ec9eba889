"""Batched kinematics and dynamics of one serial revolute :class:`~fuzzy_envs.robots.spec.RobotSpec` for N arms.

The general path of :mod:`fuzzy_envs.vector` (the 2R tracking arms use the closed form of
:mod:`fuzzy_envs.vector.dynamics`): forward kinematics of the link frames (the URDF frames PyBullet simulates)
and, from those frames in world coordinates, with every link handled by the same array operation —

* the mass matrix by the composite-rigid-body algorithm: link spatial inertias about the world origin, their
  suffix sums along the chain I^c_j, and M_ij = S_iᵀ I^c_max(i,j) S_j with the joint twist S_j = (z_j, o_j × z_j);
* the bias C(q, q̇) q̇ + g(q) by Newton–Euler: angular rates ω_j = Σ_{k≤j} z_k q̇_k and the velocity-product
  accelerations as prefix sums, link wrenches about the origin, joint torques from their suffix sums;
* the tool point.

Inputs and outputs are arm-major (q (N, n), M (N, n, n)); inside, arrays keep the arms on the last axis
(vectors (3, n, N), matrices (3, 3, n, N)) so that every numpy call loops over N contiguous numbers — numpy's
stacked 3×3 products on arm-major arrays are ~10× slower. Agreement with PyBullet's ``calculateMassMatrix``,
``calculateInverseDynamics`` and its integration is at round-off (``tests/test_vector_kinematic.py``).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from fuzzy_envs.robots.dynamics import rpy_matrix
from fuzzy_envs.robots.spec import RobotSpec

Array = NDArray[np.float64]


class SerialChainBatch:
    """Batched model of ``spec`` (revolute joints about their local z axes, as every spec of this project;
    friction is not part of it)."""

    def __init__(self, spec: RobotSpec) -> None:
        if any(j.axis != (0.0, 0.0, 1.0) for j in spec.joints):
            raise ValueError(f"SerialChainBatch needs joints about their local z axes, {spec.name} has others")
        self.spec = spec
        self.n_dof = spec.n_dof
        self._origin_p = np.array([j.origin_xyz for j in spec.joints], float)  # (n, 3) in the parent frame
        self._origin_r = np.array([rpy_matrix(j.origin_rpy) for j in spec.joints])  # (n, 3, 3)
        self._mass = np.array([lk.inertial.mass for lk in spec.links])
        self._com = np.array([lk.inertial.com for lk in spec.links], float)  # (n, 3) in the link frame
        self._inertia = np.array([lk.inertial.tensor for lk in spec.links])  # (n, 3, 3) about the COM
        self._tool = np.asarray(spec.tool_offset, float)
        self._gravity = np.asarray(spec.gravity, float).reshape(3, 1, 1)
        self._m_col = self._mass[:, None]  # (n, 1)
        self._m_suffix = np.cumsum(self._mass[::-1])[::-1][:, None]  # Σ_{i ≥ j} m_i
        self._upper = np.triu(np.ones((self.n_dof, self.n_dof), dtype=bool))[:, :, None]

    def link_parameters(self) -> tuple[Array, Array, Array, Array, Array, Array]:
        """Joint origins (n, 3) [m] and rotations (n, 3, 3) in the parent frames, link masses (n,) [kg], COMs (n, 3)
        [m] in the link frames, inertias about the COMs (n, 3, 3) [kg·m²] and gravity (3,) [m/s²]: what a per-arm
        implementation of these formulas needs (:mod:`fuzzy_envs.vector.servo_jit`)."""
        return (self._origin_p, self._origin_r, self._mass, self._com, self._inertia, self._gravity.reshape(3))

    # --- kinematics ------------------------------------------------------------------------------------------
    def frames(self, q: Array) -> tuple[Array, Array]:
        """World rotations (3, 3, n, N) and origins (3, n, N) [m] of the link frames at ``q`` (N, n) [rad]."""
        qt = np.asarray(q, float).T
        n, batch = qt.shape
        rot = np.empty((3, 3, n, batch))
        pos = np.empty((3, n, batch))
        cos, sin = np.cos(qt), np.sin(qt)
        for i in range(n):
            if i == 0:  # the base frame is the world frame
                pos[:, 0] = self._origin_p[0][:, None]
                a = np.broadcast_to(self._origin_r[0][:, :, None], (3, 3, batch))
            else:
                parent = rot[:, :, i - 1]
                pos[:, i] = pos[:, i - 1] + np.einsum("ijb,j->ib", parent, self._origin_p[i])
                a = np.einsum("ikb,kj->ijb", parent, self._origin_r[i])
            c, s = cos[i], sin[i]  # A·Rz(q_i)
            rot[:, 0, i] = a[:, 0] * c + a[:, 1] * s
            rot[:, 1, i] = a[:, 1] * c - a[:, 0] * s
            rot[:, 2, i] = a[:, 2]
        return rot, pos

    def tool_position(self, q: Array, frames: tuple[Array, Array] | None = None) -> Array:
        """World position (N, 3) [m] of the tool point (``spec.tool_offset`` in the last link frame)."""
        rot, pos = self.frames(q) if frames is None else frames
        return (pos[:, -1] + np.einsum("ijb,j->ib", rot[:, :, -1], self._tool)).T

    # --- dynamics --------------------------------------------------------------------------------------------
    def _world(self, frames: tuple[Array, Array]) -> tuple[Array, Array, Array, Array]:
        """Joint axes z, joint origins o, COMs c (each (3, n, N)) [m] and the inertias about the COMs in the world
        frame (3, 3, n, N) [kg·m²]."""
        rot, pos = frames
        com = pos + np.einsum("ijnb,nj->inb", rot, self._com)
        half = np.einsum("ijnb,njk->iknb", rot, self._inertia)
        inertia = np.einsum("iknb,lknb->ilnb", half, rot)
        return rot[:, 2], pos, com, inertia

    def dynamics(self, q: Array, qd: Array) -> tuple[Array, Array]:
        """(M(q) (N, n, n) [kg·m²], C(q, q̇) q̇ + g(q) (N, n) [N·m]) from one pass of kinematics."""
        world = self._world(self.frames(q))
        return self._mass_matrix(world), self._bias(world, qd)

    def mass_matrix(self, q: Array) -> Array:
        """M(q) (N, n, n) [kg·m²] by the composite-rigid-body algorithm (module docstring)."""
        return self._mass_matrix(self._world(self.frames(q)))

    def bias(self, q: Array, qd: Array) -> Array:
        """C(q, q̇) q̇ + g(q) (N, n) [N·m] by Newton–Euler with q̈ = 0 (the spec's gravity)."""
        return self._bias(self._world(self.frames(q)), qd)

    def forward_dynamics(self, q: Array, qd: Array, tau: Array) -> Array:
        """q̈ = M⁻¹(τ − C q̇ − g) (N, n) [rad/s²]."""
        mass, bias = self.dynamics(q, qd)
        return np.asarray(np.linalg.solve(mass, (np.asarray(tau, float) - bias)[..., None])[..., 0], float)

    def _mass_matrix(self, world: tuple[Array, Array, Array, Array]) -> Array:
        z, o, c, inertia = world
        m = self._m_col
        # spatial inertia about the world origin, twist (ω, v_O): [[I + m [c]×[c]×ᵀ, m[c]×], [m[c]×ᵀ, m E]],
        # [c]×[c]×ᵀ = |c|² E − c cᵀ; only the composite (suffix-summed) blocks are needed
        mc = m * c
        cc = np.einsum("inb,inb->nb", mc, c)
        rot_block = np.empty_like(inertia)
        for i in range(3):
            for j in range(i, 3):
                rot_block[i, j] = inertia[i, j] - mc[i] * c[j]
                if i == j:
                    rot_block[i, i] += cc
                else:
                    rot_block[j, i] = rot_block[i, j]
        a_c = _suffix(rot_block, axis=2)
        h_c = _suffix(mc, axis=1)  # Σ m_i c_i
        u = _cross(o, z)
        top = np.einsum("ijnb,jnb->inb", a_c, z) + _cross(h_c, u)  # I^c_j S_j, angular rows
        bottom = _cross(z, h_c) + self._m_suffix * u  # linear rows
        g = np.einsum("kib,kjb->ijb", z, top) + np.einsum("kib,kjb->ijb", u, bottom)  # S_i · I^c_j S_j
        full = np.where(self._upper, g, g.transpose(1, 0, 2))  # M_ij = S_i · I^c_max(i,j) S_j
        return np.ascontiguousarray(full.transpose(2, 0, 1))

    def _bias(self, world: tuple[Array, Array, Array, Array], qd: Array) -> Array:
        z, o, c, inertia = world
        rate = z * np.asarray(qd, float).T  # z_k q̇_k
        w = _prefix(rate, axis=1)  # ω_j
        w_in = np.concatenate((np.zeros_like(w[:, :1]), w[:, :-1]), axis=1)  # ω_{j−1}
        wd = _prefix(_cross(w_in, rate), axis=1)  # ω̇_j with q̈ = 0
        step = o[:, 1:] - o[:, :-1]  # origin j+1 relative to j, fixed in link j
        acc = _cross(wd[:, :-1], step) + _cross(w[:, :-1], _cross(w[:, :-1], step))
        a_o = np.concatenate((np.zeros_like(o[:, :1]), _prefix(acc, axis=1)), axis=1) - self._gravity
        r = c - o
        force = self._m_col * (a_o + _cross(wd, r) + _cross(w, _cross(w, r)))
        iw = np.einsum("ijnb,jnb->inb", inertia, w)
        moment = np.einsum("ijnb,jnb->inb", inertia, wd) + _cross(w, iw) + _cross(c, force)  # about the origin
        torque = _suffix(moment, axis=1) - _cross(o, _suffix(force, axis=1))
        return np.einsum("knb,knb->bn", z, torque)


def _cross(a: Array, b: Array) -> Array:
    """a × b of component-first (3, ...) arrays (np.cross is ~4× slower on small last axes)."""
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    for k, (i, j) in enumerate(((1, 2), (2, 0), (0, 1))):
        np.multiply(a[i], b[j], out=out[k])
        out[k] -= a[j] * b[i]
    return out


def _suffix(x: Array, axis: int) -> Array:
    """Σ_{i ≥ j} x_i along ``axis`` (a loop over the ≤ 7 links: numpy's cumsum along a middle axis is slower)."""
    out = np.array(x, copy=True)
    view = np.moveaxis(out, axis, 0)
    for j in range(view.shape[0] - 2, -1, -1):
        view[j] += view[j + 1]
    return out


def _prefix(x: Array, axis: int) -> Array:
    """Σ_{i ≤ j} x_i along ``axis`` (see :func:`_suffix`)."""
    out = np.array(x, copy=True)
    view = np.moveaxis(out, axis, 0)
    for j in range(1, view.shape[0]):
        view[j] += view[j - 1]
    return out


class TwoLinkChain:
    """The closed form (:class:`~fuzzy_envs.vector.dynamics.TwoLinkBatch`) behind :class:`SerialChainBatch`'s
    interface, for a 2R spec it describes exactly (checked against the general model at construction:
    :func:`batched_chain` picks it only then); the tool point comes from the general model."""

    def __init__(self, spec: RobotSpec) -> None:
        from fuzzy_envs.vector.dynamics import TwoLinkBatch

        self.spec = spec
        self.n_dof = 2
        self.general = SerialChainBatch(spec)
        self.params = TwoLinkBatch.from_spec(spec, np.ones((1, 2)), np.zeros(1))

    def mass_matrix(self, q: Array) -> Array:
        p, c2 = self.params, np.cos(np.asarray(q, float)[:, 1])
        m = np.empty((len(c2), 2, 2))
        bc2 = p.b * c2
        m[:, 0, 0] = p.a + 2.0 * bc2
        m[:, 0, 1] = m[:, 1, 0] = p.d + bc2
        m[:, 1, 1] = p.d
        return m

    def bias(self, q: Array, qd: Array) -> Array:
        p = self.params
        q, qd = np.asarray(q, float), np.asarray(qd, float)
        h = p.b * np.sin(q[:, 1])
        out = np.empty_like(qd)
        out[:, 0] = -h * qd[:, 1] * (2.0 * qd[:, 0] + qd[:, 1])
        out[:, 1] = h * qd[:, 0] * qd[:, 0]
        if p.g0 != 0.0:
            g2 = p.g0 * (p.e2 * np.sin(q[:, 0] + q[:, 1]))
            out[:, 0] += p.g0 * (p.e1 * np.sin(q[:, 0])) + g2
            out[:, 1] += g2
        return out

    def dynamics(self, q: Array, qd: Array) -> tuple[Array, Array]:
        return self.mass_matrix(q), self.bias(q, qd)

    def tool_position(self, q: Array) -> Array:
        return self.general.tool_position(q)


def batched_chain(spec: RobotSpec) -> SerialChainBatch | TwoLinkChain:
    """The batched model of ``spec``: the 2R closed form where it equals the general model (to 1e-12 relative at
    random states), else :class:`SerialChainBatch`."""
    general = SerialChainBatch(spec)
    if spec.n_dof != 2 or spec.payload_kg != 0.0:
        return general
    closed = TwoLinkChain(spec)
    rng = np.random.default_rng(0)
    q, qd = rng.uniform(-3.0, 3.0, (16, 2)), rng.uniform(-5.0, 5.0, (16, 2))
    m_ref, b_ref = general.dynamics(q, qd)
    m, b = closed.dynamics(q, qd)
    scale_m, scale_b = np.abs(m_ref).max(), max(np.abs(b_ref).max(), 1e-300)
    if np.abs(m - m_ref).max() <= 1e-12 * scale_m and np.abs(b - b_ref).max() <= 1e-12 * scale_b:
        return closed
    return general

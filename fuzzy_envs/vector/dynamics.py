"""Batched rigid-body dynamics and PyBullet's integrator for N arms at once (numpy arrays, no loop over arms).

What the PyBullet plant of :mod:`fuzzy_envs.sim` does in one ``stepSimulation`` of a fixed-base multibody in
torque mode (Bullet 3.25, ``btMultiBodyDynamicsWorld``; checked against the env to round-off, see
``tests/test_vector_tracking.py``), and what :func:`semi_implicit_euler_step` reproduces:

1. ``q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇ − g(q))`` by Featherstone's articulated-body algorithm (here: the closed form
   of the 2R arms, :class:`TwoLinkBatch`, or the batched chain of :mod:`fuzzy_envs.vector.chain`); τ already holds the
   actuator torque minus the spec's friction, computed by the env from the velocity at the start of the step;
2. ``q̇* = clip(q̇ + h q̈, ±100 rad/s)`` (``btMultiBody::m_maxCoordinateVelocity``);
3. joint limits: for every joint at or beyond a URDF limit (penetration ``p ≤ 0``), one unilateral
   constraint row, solved by projected Gauss–Seidel (:func:`joint_limit_impulses`);
4. ``q ← q + h q̇`` with the constrained velocity.

Step 3 is PyBullet's ``btMultiBodyJointLimitConstraint`` with the solver settings PyBullet's physics server
uses: a row exists only while the joint is at or past its limit (no speculative rows), its target is the
Baumgarte velocity ``erp·(−p)/h`` with ``erp = 0.2`` for shallow penetration (``p > −0.04 rad``) and no position
term for deeper penetration (split impulse is not implemented for multibody rows), impulses are clamped to
[0, 100] N·m·s, no warm start, at most 50 iterations that alternate the row order (reverse on even
iterations) and stop once the largest squared velocity change of an iteration is ≤ 1e-7 (rad/s)².
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from fuzzy_envs.robots.dynamics import in_plane_gravity, lumped_two_link
from fuzzy_envs.robots.spec import RobotSpec

Array = NDArray[np.float64]

#: ``btMultiBody::m_maxCoordinateVelocity``: every joint velocity is clamped to this after each update [rad/s]
MAX_COORDINATE_VELOCITY = 100.0
#: PyBullet's non-contact ERP (``m_erp``) used by joint-limit rows with shallow penetration
LIMIT_ERP = 0.2
#: penetration below which Bullet switches the row to split impulse, i.e. no position correction [rad]
SPLIT_PENETRATION = -0.04
#: ``btMultiBodyConstraint::m_maxAppliedImpulse`` of a joint-limit row [N·m·s]
LIMIT_MAX_IMPULSE = 100.0
#: PyBullet's solver iterations and least-squares residual threshold [(rad/s)²]
SOLVER_ITERATIONS = 50
SOLVER_RESIDUAL = 1e-7


# --- plant parameters per arm ------------------------------------------------------------------------------
@dataclass(frozen=True)
class TwoLinkBatch:
    """Lumped parameters of N 2R arms (see :class:`~fuzzy_envs.robots.dynamics.TwoLinkParameters`), each an
    ``(N,)`` array: ``a``, ``b``, ``d`` [kg·m²], ``e1``, ``e2`` [kg·m]; ``g0`` [m/s²] is shared.

    M = [[a + 2b c2, d + b c2], [d + b c2, d]],  C q̇ = b s2 [−q̇2(2q̇1 + q̇2), q̇1²],  g = g0 [e1 s1 + e2 s12, e2 s12].
    """

    a: Array
    b: Array
    d: Array
    e1: Array
    e2: Array
    g0: float

    @classmethod
    def from_spec(cls, spec: RobotSpec, link_scale: Array, payload_kg: Array) -> TwoLinkBatch:
        """Parameters of ``spec.with_link_scaling(link_scale[i]).with_payload(payload_kg[i])`` for every i, in
        the operation order of :meth:`RobotSpec.with_link_scaling`, :meth:`Inertial.combined_with` and
        :func:`~fuzzy_envs.robots.dynamics.two_link_parameters` (so they agree to round-off).

        Args:
            spec: a 2R spec with both joint axes z, link 2 attached on link 1's x axis, COMs on the x axes and
                the tool on link 2's x axis (all 2-DOF robots of this project); without payload.
            link_scale: ``(N, 2)`` mass/inertia factors of links 1 and 2 [-].
            payload_kg: ``(N,)`` point masses at the tool point [kg].
        """
        if spec.n_dof != 2 or any(j.axis != (0.0, 0.0, 1.0) for j in spec.joints) or spec.payload_kg != 0.0:
            raise ValueError(f"TwoLinkBatch needs a payload-free 2R spec with z axes, got {spec.name}")
        scale = np.asarray(link_scale, float)
        mp = np.asarray(payload_kg, float)
        j2 = spec.joints[1]
        lk1, lk2 = (lk.inertial for lk in spec.links)
        l1 = float(np.linalg.norm(j2.origin_xyz))
        m1 = lk1.mass * scale[:, 0]
        i1 = lk1.inertia[2] * scale[:, 0]
        lc1 = lk1.com[0]
        m2s = lk2.mass * scale[:, 1]
        i2s = lk2.inertia[2] * scale[:, 1]
        # Inertial.combined_with: COM of link 2 + point payload at the tool (on the x axis), parallel axes
        tool = spec.tool_offset[0]
        m2 = m2s + mp
        loaded = mp != 0.0
        lc2 = np.where(loaded, (m2s * lk2.com[0] + mp * tool) / np.where(loaded, m2, 1.0), lk2.com[0])
        d1, d2 = lk2.com[0] - lc2, tool - lc2
        i2 = np.where(loaded, (i2s + m2s * (d1 * d1)) + mp * (d2 * d2), i2s)
        a, b, d, e1, e2 = lumped_two_link(m1, m2, lc1, lc2, i1, i2, l1)
        return cls(a=a, b=b, d=d, e1=e1, e2=e2, g0=in_plane_gravity(spec))

    def take(self, idx: NDArray[np.intp] | slice) -> TwoLinkBatch:
        return TwoLinkBatch(self.a[idx], self.b[idx], self.d[idx], self.e1[idx], self.e2[idx], self.g0)


# --- forward dynamics --------------------------------------------------------------------------------------
def two_link_forward_dynamics(
    p: TwoLinkBatch, q: Array, qd: Array, tau: Array
) -> tuple[Array, tuple[Array, Array, Array]]:
    """q̈ [rad/s²] of N 2R arms and the inverse mass matrices: joint-major arrays ``q``, ``qd``, ``tau`` of
    shape (2, N) [rad, rad/s, N·m] → (q̈ (2, N), (M⁻¹₁₁, M⁻¹₁₂, M⁻¹₂₂) each (N,) [1/(kg·m²)])."""
    c2 = np.cos(q[1])
    h = p.b * np.sin(q[1])
    m11 = p.a + 2.0 * p.b * c2
    m12 = p.d + p.b * c2
    r1 = tau[0] + h * qd[1] * (2.0 * qd[0] + qd[1])  # τ − C q̇
    r2 = tau[1] - h * qd[0] * qd[0]
    if p.g0 != 0.0:
        g2 = p.g0 * (p.e2 * np.sin(q[0] + q[1]))
        r1 = r1 - (p.g0 * (p.e1 * np.sin(q[0])) + g2)
        r2 = r2 - g2
    inv_det = 1.0 / (m11 * p.d - m12 * m12)
    qdd = np.empty_like(q)
    qdd[0] = (p.d * r1 - m12 * r2) * inv_det
    qdd[1] = (m11 * r2 - m12 * r1) * inv_det
    return qdd, (p.d * inv_det, -m12 * inv_det, m11 * inv_det)


# --- joint limits ------------------------------------------------------------------------------------------
def joint_limit_impulses(
    q: Array, qd: Array, m_inv: Array, lower: Array, upper: Array, dt: float
) -> Array:
    """The velocity change [rad/s] PyBullet's joint-limit rows give k arms (projected Gauss–Seidel as in
    ``btMultiBodyConstraintSolver``; see the module docstring).

    Args:
        q: (k, n) joint positions at the start of the step [rad] (at least one joint at/over a limit per arm).
        qd: (k, n) velocities after the unconstrained update [rad/s].
        m_inv: (k, n, n) inverse mass matrices at ``q`` [1/(kg·m²)].
        lower, upper: (n,) URDF limits [rad].
        dt: physics step [s].

    Returns:
        Δq̇ (k, n) [rad/s] to add to ``qd`` (then clamp to ±100 rad/s).
    """
    k, n = q.shape
    at_lower = q <= lower
    at_upper = q >= upper
    sign = np.where(at_lower, 1.0, np.where(at_upper, -1.0, 0.0))  # row Jacobian J = sign·e_j
    active = sign != 0.0
    pen = np.where(at_lower, q - lower, upper - q)  # ≤ 0 on active rows
    diag = np.diagonal(m_inv, axis1=1, axis2=2)  # J M⁻¹ Jᵀ = M⁻¹_jj
    jdi = np.where(active, 1.0 / np.where(active, diag, 1.0), 0.0)
    rel_vel = sign * qd
    shallow = pen > SPLIT_PENETRATION
    positional = np.where(shallow, -pen * LIMIT_ERP / dt, 0.0)
    rhs = np.where(active, positional * jdi + (-rel_vel) * jdi, 0.0)
    applied = np.zeros((k, n))
    dv = np.zeros((k, n))
    response = m_inv.transpose(0, 2, 1) * sign[:, :, None]  # row j: Δq̇ per unit impulse, M⁻¹ Jⱼᵀ
    running = np.ones(k, dtype=bool)
    for iteration in range(SOLVER_ITERATIONS):
        residual = np.zeros(k)
        order = range(n - 1, -1, -1) if iteration % 2 == 0 else range(n)
        for j in order:
            row = active[:, j] & running
            if not row.any():
                continue
            delta = rhs[:, j] - (sign[:, j] * dv[:, j]) * jdi[:, j]
            total = applied[:, j] + delta
            clamped = np.clip(total, 0.0, LIMIT_MAX_IMPULSE)
            delta = np.where(row, clamped - applied[:, j], 0.0)
            applied[:, j] = np.where(row, clamped, applied[:, j])
            dv += response[:, j, :] * delta[:, None]
            residual = np.maximum(residual, np.where(row, (delta / np.where(row, jdi[:, j], 1.0)) ** 2, 0.0))
        running &= ~(residual <= SOLVER_RESIDUAL)
        if not running.any():
            break
    return dv


def clamp_velocity(qd: Array) -> Array:
    """PyBullet's clamp of every joint velocity to ±100 rad/s, in place (NaN stays NaN)."""
    np.minimum(qd, MAX_COORDINATE_VELOCITY, out=qd)
    return np.maximum(qd, -MAX_COORDINATE_VELOCITY, out=qd)


# --- the plant: actuator drive → friction → integration ---------------------------------------------------
@dataclass(frozen=True)
class JointFriction:
    """Per-joint damping and dry friction of the plant as ``(n, 1)`` columns (broadcast over arms):
    ``damping`` = back-EMF + viscous [N·m·s/rad], ``coulomb`` f_c [N·m], ``stribeck`` f_s − f_c [N·m],
    ``inv_vs2`` 1/v_s² [s²/rad²], ``inv_eps`` 1/ε [s/rad] of the tanh sign (see
    :class:`~fuzzy_envs.robots.spec.Friction`)."""

    damping: Array
    coulomb: Array
    stribeck: Array
    inv_vs2: Array
    inv_eps: Array

    @classmethod
    def from_spec(cls, spec: RobotSpec) -> JointFriction:
        col = lambda v: np.asarray(v, float).reshape(-1, 1)  # noqa: E731
        fr = [j.friction for j in spec.joints]
        return cls(
            damping=col([j.actuator.velocity_damping + f.viscous for j, f in zip(spec.joints, fr)]),
            coulomb=col([f.coulomb for f in fr]),
            stribeck=col([f.static_level - f.coulomb for f in fr]),
            inv_vs2=col([1.0 / f.stribeck_velocity**2 for f in fr]),
            inv_eps=col([1.0 / f.smoothing_velocity for f in fr]),
        )

    has_stribeck: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "has_stribeck", bool(np.any(self.stribeck != 0.0)))

    def joint_torque(self, drive: Array, qd: Array) -> Array:
        """τ = drive − D q̇ − [f_c + (f_s − f_c) e^{−(q̇/v_s)²}] tanh(q̇/ε) [N·m], joint-major (n, N); the
        operation order of ``RobotTaskEnv._plant_torque``."""
        level = self.coulomb + self.stribeck * np.exp(-(qd * qd) * self.inv_vs2) if self.has_stribeck else self.coulomb
        return drive - self.damping * qd - level * np.tanh(qd * self.inv_eps)


class TwoLinkPlant:
    """N 2R arms integrated exactly as PyBullet integrates the env's plant (module docstring).

    Args:
        params: the arms' lumped parameters (:class:`TwoLinkBatch`).
        friction: the plant's joint friction (shared by all arms).
        lower, upper: (2,) joint limits [rad] (the URDF's).
        dt: physics step [s].
    """

    def __init__(self, params: TwoLinkBatch, friction: JointFriction, lower: Array, upper: Array, dt: float) -> None:
        self.params = params
        self.friction = friction
        self.lower = np.asarray(lower, float)
        self.upper = np.asarray(upper, float)
        self._lo_col = self.lower.reshape(2, 1)
        self._hi_col = self.upper.reshape(2, 1)
        self._uniform = bool(np.all(self.lower == self.lower[0]) and np.all(self.upper == self.upper[0]))
        self.dt = float(dt)

    def advance(self, q: Array, qd: Array, drive: Array, n_steps: int) -> None:
        """``n_steps`` physics steps of every arm under a constant drive, in place (see :meth:`step`).

        The joint-limit test is skipped where it cannot fire: with every velocity clamped to ±100 rad/s, no joint
        moves more than n_steps·h·100 rad, so if all joints start farther than that from their limits, no limit
        row can appear during these steps (the same result as testing every step)."""
        travel = n_steps * self.dt * MAX_COORDINATE_VELOCITY + 1e-9
        far = bool(q.max() + travel < self.upper.min() and q.min() - travel > self.lower.max())
        for _ in range(n_steps):
            self.step(q, qd, drive, limits=not far)

    def step(self, q: Array, qd: Array, drive: Array, limits: bool = True) -> None:
        """One physics step of every arm, in place: joint-major ``q``, ``qd`` (2, N) [rad, rad/s] and the
        actuator drive (2, N) [N·m] (gain·input + disturbance, before damping and friction).

        The operations of :func:`two_link_forward_dynamics`, inlined (this is the hot path; M⁻¹ is formed only
        when a joint is at a limit)."""
        p, dt = self.params, self.dt
        tau = self.friction.joint_torque(drive, qd)
        c2 = np.cos(q[1])
        h = p.b * np.sin(q[1])
        bc2 = p.b * c2
        m11 = p.a + 2.0 * bc2
        m12 = p.d + bc2
        qd0, qd1 = qd[0], qd[1]
        r1 = tau[0] + h * qd1 * (2.0 * qd0 + qd1)
        r2 = tau[1] - h * qd0 * qd0
        if p.g0 != 0.0:
            g2 = p.g0 * (p.e2 * np.sin(q[0] + q[1]))
            r1 -= p.g0 * (p.e1 * np.sin(q[0])) + g2
            r2 -= g2
        dt_det = dt / (m11 * p.d - m12 * m12)  # h/det M: q̇ += h·q̈ with q̈ = adj(M) r / det M
        qd0 += (p.d * r1 - m12 * r2) * dt_det
        qd1 += (m11 * r2 - m12 * r1) * dt_det
        clamp_velocity(qd)
        if not limits:
            hit_any = False
        elif self._uniform:  # one limit pair for both joints: two reductions instead of a (2, N) test
            hit_any = q.max() >= self.upper[0] or q.min() <= self.lower[0]
        else:
            hit_any = bool(((q <= self._lo_col) | (q >= self._hi_col)).any())
        if hit_any:
            idx = np.flatnonzero(((q <= self._lo_col) | (q >= self._hi_col)).any(axis=0))
            inv = dt_det[idx] / dt
            self._limit(q, qd, (p.d[idx] * inv, -m12[idx] * inv, m11[idx] * inv), idx)
        q += dt * qd

    def _limit(self, q: Array, qd: Array, m_inv: tuple[Array, Array, Array], idx: NDArray[np.intp]) -> None:
        i11, i12, i22 = m_inv
        mat = np.stack((np.stack((i11, i12), -1), np.stack((i12, i22), -1)), 1)
        dv = joint_limit_impulses(q[:, idx].T, qd[:, idx].T, mat, self.lower, self.upper, self.dt)
        sub = qd[:, idx] + dv.T
        qd[:, idx] = clamp_velocity(sub)

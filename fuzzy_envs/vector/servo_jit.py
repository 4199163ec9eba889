"""The seed-000 joint servo of N serial arms over one control step, compiled (numba), arm by arm.

:meth:`fuzzy_envs.vector.kinematic.KinematicVectorEnv._drive` on the numpy model
(:class:`~fuzzy_envs.vector.chain.SerialChainBatch`) spends its time in numpy's per-call overhead: every physics
step of a 4R or 7-DOF arm is some 300 numpy calls on arrays of a few thousand numbers, 20 physics steps per
control step. Here the same physics runs as one compiled loop over the arms — for each arm and physics step:

* link frames, the mass matrix M(q) by the composite-rigid-body algorithm and the bias C(q, q̇) q̇ + g(q) by
  Newton–Euler, the formulas of :class:`~fuzzy_envs.vector.chain.SerialChainBatch` written per arm;
* the servo τ = M(q_k)[K_p(q_d − q) + K_d(q̇_d − q̇)] + c(q, q̇) with the commanded acceleration scaled as a whole
  where a joint's torque room |τ_max| − |c| is exceeded;
* PyBullet's semi-implicit Euler (q̇ += h M⁻¹(τ − c), ±100 rad/s clamp, its joint-limit rows by projected
  Gauss–Seidel as :func:`~fuzzy_envs.vector.dynamics.joint_limit_impulses`, q += h q̇).

M⁻¹ comes from a Cholesky factor (M is symmetric positive definite) where numpy uses LU, and sums run in a fixed
order where numpy's einsum picks its own: the two agree to round-off (~1e-15 relative per step), not bit for
bit; ``tests/test_vector_kinematic.py`` holds both to PyBullet at 1e-9 rad and to each other. A run is
deterministic: the same inputs give the same floats in every process. The module compiles on first use
(``cache=True`` keeps the machine code next to this file for later processes).
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

from fuzzy_envs.vector.chain import SerialChainBatch
from fuzzy_envs.vector.dynamics import (
    LIMIT_ERP,
    LIMIT_MAX_IMPULSE,
    MAX_COORDINATE_VELOCITY,
    SOLVER_ITERATIONS,
    SOLVER_RESIDUAL,
    SPLIT_PENETRATION,
)

Array = NDArray[np.float64]
#: PyBullet's constants of :mod:`fuzzy_envs.vector.dynamics`, passed to the compiled code as an argument: numba's
#: cache would keep module globals of another file at the values they had when it compiled
_SOLVER = np.array([MAX_COORDINATE_VELOCITY, LIMIT_ERP, SPLIT_PENETRATION, LIMIT_MAX_IMPULSE, SOLVER_ITERATIONS,
                    SOLVER_RESIDUAL])  # fmt: skip


class CompiledServo:
    """The servo of :class:`~fuzzy_envs.vector.kinematic.KinematicVectorEnv` on ``chain``'s spec, compiled.

    Args:
        chain: the numpy model whose link parameters are used.
        kp, kd: servo gains [1/s², 1/s] (acceleration per rad and per rad/s).
        tau_max: (n,) torque limits [N·m].
        lower, upper: (n,) URDF joint limits [rad].
    """

    def __init__(
        self, chain: SerialChainBatch, kp: float, kd: float, tau_max: Array, lower: Array, upper: Array
    ) -> None:  # fmt: skip
        self.n_dof = chain.n_dof
        self._params = tuple(np.ascontiguousarray(x, dtype=float) for x in chain.link_parameters())
        self._gains = np.array([kp, kd], float)
        self._tau_max = np.ascontiguousarray(tau_max, dtype=float)
        self._lower, self._upper = np.ascontiguousarray(lower, dtype=float), np.ascontiguousarray(upper, dtype=float)

    def drive(
        self, q: Array, qd: Array, applied: Array, control_dt: float, physics_dt: float, n_substeps: int
    ) -> Array:  # fmt: skip
        """Advance ``q``, ``qd`` (N, n) [rad, rad/s] in place by the increments ``applied`` (N, n) [rad] over one
        control step of ``n_substeps`` physics steps of ``physics_dt`` [s]; returns the peak |τ| (N, n) [N·m].

        ``q`` and ``qd`` must be C-contiguous float64 arrays of one shape (N, n_dof): the compiled loop writes them
        in place and checks no bounds."""
        for name, x in (("q", q), ("qd", qd)):
            if not (isinstance(x, np.ndarray) and x.dtype == np.float64 and x.flags.c_contiguous):
                raise ValueError(f"CompiledServo.drive: {name} must be a C-contiguous float64 array, got "
                                 f"{getattr(x, 'dtype', type(x))}")  # fmt: skip
        if q.ndim != 2 or q.shape[1] != self.n_dof or qd.shape != q.shape or np.shape(applied) != q.shape:
            raise ValueError(f"CompiledServo.drive: q, qd and applied must be (N, {self.n_dof}); got {q.shape}, "
                             f"{qd.shape}, {np.shape(applied)}")  # fmt: skip
        peak = np.zeros_like(q)
        limits = (self._gains, self._tau_max, self._lower, self._upper, _SOLVER)
        steps = (float(control_dt), float(physics_dt), int(n_substeps))
        _drive_all(q, qd, np.ascontiguousarray(applied, dtype=float), peak, *self._params, *limits, *steps)
        return peak

    def dynamics(self, q: Array, qd: Array) -> tuple[Array, Array]:
        """(M(q) (N, n, n) [kg·m²], C(q, q̇) q̇ + g(q) (N, n) [N·m]) by the compiled per-arm formulas."""
        q, qd = np.ascontiguousarray(q, dtype=float), np.ascontiguousarray(qd, dtype=float)
        mass = np.empty((len(q), self.n_dof, self.n_dof))
        bias = np.empty_like(q)
        _dynamics_all(q, qd, *self._params, mass, bias)
        return mass, bias


@njit(cache=True, error_model="numpy", inline="always")
def _cross(a: Array, b: Array, out: Array) -> None:
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]


@njit(cache=True, error_model="numpy")
def _arm_dynamics(
    q: Array, qd: Array, origin_p: Array, origin_r: Array, mass_l: Array, com_l: Array, inertia_l: Array,
    gravity: Array, ws: tuple[Array, Array, Array, Array], m_out: Array, bias_out: Array, with_bias: bool,
) -> None:  # fmt: skip
    """M(q) into ``m_out`` (n, n) and, if ``with_bias``, C q̇ + g into ``bias_out`` (n,) of one arm
    (SerialChainBatch's formulas); ``ws`` is a :func:`_workspace` (no allocation here: this runs once per arm and
    physics step)."""
    n = q.shape[0]
    link_vec, link_mat, small, mat3 = ws
    pos, z, com, u, top, bottom, force, moment = (link_vec[0], link_vec[1], link_vec[2], link_vec[3],
                                                  link_vec[4], link_vec[5], link_vec[6], link_vec[7])  # fmt: skip
    rot, inertia = link_mat[0], link_mat[1]
    a, half, a_c = mat3[0], mat3[1], mat3[2]
    h_c, tmp, tmp2, mc, w, wd, a_o = small[0], small[1], small[2], small[3], small[4], small[5], small[6]
    rvec, rate, iw, iwd, f_sum, m_sum = small[7], small[8], small[9], small[10], small[11], small[12]
    for i in range(n):
        if i == 0:
            for r in range(3):
                pos[0, r] = origin_p[0, r]
                for c in range(3):
                    a[r, c] = origin_r[0, r, c]
        else:
            for r in range(3):
                s = 0.0
                for k in range(3):
                    s += rot[i - 1, r, k] * origin_p[i, k]
                pos[i, r] = pos[i - 1, r] + s
                for c in range(3):
                    s = 0.0
                    for k in range(3):
                        s += rot[i - 1, r, k] * origin_r[i, k, c]
                    a[r, c] = s
        cq, sq = np.cos(q[i]), np.sin(q[i])
        for r in range(3):  # A·Rz(q_i)
            rot[i, r, 0] = a[r, 0] * cq + a[r, 1] * sq
            rot[i, r, 1] = a[r, 1] * cq - a[r, 0] * sq
            rot[i, r, 2] = a[r, 2]
    # world axes z, origins o, COMs c, inertias about the COMs
    for i in range(n):
        for r in range(3):
            z[i, r] = rot[i, r, 2]
            s = 0.0
            for k in range(3):
                s += rot[i, r, k] * com_l[i, k]
            com[i, r] = pos[i, r] + s
            for c in range(3):
                s = 0.0
                for k in range(3):
                    s += rot[i, r, k] * inertia_l[i, k, c]
                half[r, c] = s
        for r in range(3):
            for c in range(3):
                s = 0.0
                for k in range(3):
                    s += half[r, k] * rot[i, c, k]
                inertia[i, r, c] = s
    # mass matrix: composite rotational blocks about the origin, suffix sums of m c and m
    a_c[:] = 0.0
    h_c[:] = 0.0
    m_c = 0.0
    for i in range(n - 1, -1, -1):
        m = mass_l[i]
        for r in range(3):
            mc[r] = m * com[i, r]
        cc = mc[0] * com[i, 0] + mc[1] * com[i, 1] + mc[2] * com[i, 2]
        for r in range(3):
            for c in range(3):
                blk = inertia[i, r, c] - mc[r] * com[i, c]
                if r == c:
                    blk += cc
                a_c[r, c] += blk
            h_c[r] += mc[r]
        m_c += m
        _cross(pos[i], z[i], tmp)
        for r in range(3):
            u[i, r] = tmp[r]
        _cross(h_c, u[i], tmp)
        _cross(z[i], h_c, tmp2)
        for r in range(3):
            s = 0.0
            for k in range(3):
                s += a_c[r, k] * z[i, k]
            top[i, r] = s + tmp[r]
            bottom[i, r] = tmp2[r] + m_c * u[i, r]
    for i in range(n):
        for j in range(i, n):
            g = 0.0
            for k in range(3):
                g += z[i, k] * top[j, k]
            g2 = 0.0
            for k in range(3):
                g2 += u[i, k] * bottom[j, k]
            m_out[i, j] = g + g2
            m_out[j, i] = g + g2
    if not with_bias:
        return
    # bias by Newton–Euler with q̈ = 0: ω, ω̇ and the origin's acceleration link by link
    w[:] = 0.0
    wd[:] = 0.0
    a_o[:] = 0.0
    for i in range(n):
        if i > 0:  # origin i moves with link i − 1 (w, wd still hold ω_{i−1}, ω̇_{i−1})
            for r in range(3):
                rvec[r] = pos[i, r] - pos[i - 1, r]
            _cross(wd, rvec, tmp)
            _cross(w, rvec, tmp2)
            _cross(w, tmp2, rate)
            for r in range(3):
                a_o[r] += tmp[r] + rate[r]
        for r in range(3):
            rate[r] = z[i, r] * qd[i]
        _cross(w, rate, tmp)  # ω_{i−1} × z_i q̇_i
        for r in range(3):
            wd[r] += tmp[r]
            w[r] += rate[r]
        for r in range(3):
            rvec[r] = com[i, r] - pos[i, r]
        _cross(wd, rvec, tmp)
        _cross(w, rvec, rate)
        _cross(w, rate, tmp2)
        for r in range(3):
            force[i, r] = mass_l[i] * ((a_o[r] - gravity[r]) + tmp[r] + tmp2[r])
        for r in range(3):
            s = 0.0
            s2 = 0.0
            for k in range(3):
                s += inertia[i, r, k] * w[k]
                s2 += inertia[i, r, k] * wd[k]
            iw[r] = s
            iwd[r] = s2
        _cross(w, iw, tmp)
        _cross(com[i], force[i], tmp2)
        for r in range(3):
            moment[i, r] = iwd[r] + tmp[r] + tmp2[r]
    f_sum[:] = 0.0
    m_sum[:] = 0.0
    for i in range(n - 1, -1, -1):
        for r in range(3):
            f_sum[r] += force[i, r]
            m_sum[r] += moment[i, r]
        _cross(pos[i], f_sum, tmp)
        s = 0.0
        for r in range(3):
            s += z[i, r] * (m_sum[r] - tmp[r])
        bias_out[i] = s


@njit(cache=True, error_model="numpy")
def _workspace(n: int) -> tuple[Array, Array, Array, Array]:
    """Scratch arrays of :func:`_arm_dynamics` for an n-link arm."""
    return np.empty((8, n, 3)), np.empty((2, n, 3, 3)), np.empty((13, 3)), np.empty((3, 3, 3))


@njit(cache=True, error_model="numpy")
def _cholesky(mat: Array, low: Array) -> None:
    n = mat.shape[0]
    for j in range(n):
        s = mat[j, j]
        for k in range(j):
            s -= low[j, k] * low[j, k]
        d = np.sqrt(s)
        low[j, j] = d
        for i in range(j + 1, n):
            s = mat[i, j]
            for k in range(j):
                s -= low[i, k] * low[j, k]
            low[i, j] = s / d
        for i in range(j):
            low[i, j] = 0.0


@njit(cache=True, error_model="numpy")
def _chol_solve(low: Array, rhs: Array, out: Array) -> None:
    n = low.shape[0]
    for i in range(n):
        s = rhs[i]
        for k in range(i):
            s -= low[i, k] * out[k]
        out[i] = s / low[i, i]
    for i in range(n - 1, -1, -1):
        s = out[i]
        for k in range(i + 1, n):
            s -= low[k, i] * out[k]
        out[i] = s / low[i, i]


@njit(cache=True, error_model="numpy")
def _clamp(x: float, bound: float) -> float:
    if x > bound:
        return bound
    if x < -bound:
        return -bound
    return x  # NaN stays NaN


@njit(cache=True, error_model="numpy")
def _limit_impulses(
    q: Array, qd: Array, m_inv: Array, lower: Array, upper: Array, dt: float, solver: Array, dv: Array
) -> None:  # fmt: skip
    """joint_limit_impulses for one arm: Δq̇ into ``dv`` (n,); ``solver`` holds its constants (see ``_SOLVER``)."""
    erp, split, max_impulse, iterations, tolerance = solver[1], solver[2], solver[3], int(solver[4]), solver[5]
    n = q.shape[0]
    sign = np.zeros(n)
    jdi = np.zeros(n)
    rhs = np.zeros(n)
    applied = np.zeros(n)
    for j in range(n):
        dv[j] = 0.0
        if q[j] <= lower[j]:
            sign[j], pen = 1.0, q[j] - lower[j]
        elif q[j] >= upper[j]:
            sign[j], pen = -1.0, upper[j] - q[j]
        else:
            continue
        jdi[j] = 1.0 / m_inv[j, j]
        positional = -pen * erp / dt if pen > split else 0.0
        rhs[j] = positional * jdi[j] + (-(sign[j] * qd[j])) * jdi[j]
    for iteration in range(iterations):
        residual = 0.0
        for step in range(n):
            j = n - 1 - step if iteration % 2 == 0 else step
            if sign[j] == 0.0:
                continue
            delta = rhs[j] - (sign[j] * dv[j]) * jdi[j]
            total = applied[j] + delta
            clamped = min(max(total, 0.0), max_impulse)
            delta = clamped - applied[j]
            applied[j] = clamped
            for k in range(n):
                dv[k] += (m_inv[k, j] * sign[j]) * delta
            r = (delta / jdi[j]) ** 2
            if residual == residual and not r <= residual:  # as np.maximum: a NaN stays, the solver iterates on
                residual = r
        if residual <= tolerance:
            break


@njit(cache=True, error_model="numpy")
def _drive_all(
    q: Array, qd: Array, applied: Array, peak: Array, origin_p: Array, origin_r: Array, mass_l: Array, com_l: Array,
    inertia_l: Array, gravity: Array, gains: Array, tau_max: Array, lower: Array, upper: Array, solver: Array,
    control_dt: float, h: float, n_substeps: int,
) -> None:  # fmt: skip
    """The servo of every arm over one control step (module docstring), ``q``, ``qd`` and ``peak`` in place."""
    n_arms, n = q.shape
    kp, kd = gains[0], gains[1]
    ws = _workspace(n)
    mass0 = np.empty((n, n))
    mass = np.empty((n, n))
    bias = np.empty(n)
    low = np.empty((n, n))
    acc = np.empty(n)
    tau_acc = np.empty(n)
    qdd = np.empty(n)
    m_inv = np.empty((n, n))
    unit = np.empty(n)
    col = np.empty(n)
    dv = np.empty(n)
    q0 = np.empty(n)
    vel = np.empty(n)
    for b in range(n_arms):
        for j in range(n):
            q0[j] = q[b, j]
            vel[j] = applied[b, j] / control_dt
        _arm_dynamics(q0, qd[b], origin_p, origin_r, mass_l, com_l, inertia_l, gravity, ws, mass0, bias, False)
        for step in range(n_substeps):
            _arm_dynamics(q[b], qd[b], origin_p, origin_r, mass_l, com_l, inertia_l, gravity, ws, mass, bias, True)
            tt = (step + 1) * h
            for j in range(n):
                acc[j] = kp * ((q0[j] + vel[j] * tt) - q[b, j]) + kd * (vel[j] - qd[b, j])
            ratio = np.inf
            for i in range(n):
                s = 0.0
                for j in range(n):
                    s += mass0[i, j] * acc[j]
                tau_acc[i] = s
                room = max(tau_max[i] - abs(bias[i]), 0.0)
                if abs(s) > room:
                    ratio = min(ratio, room / abs(s))
            if ratio != np.inf:  # scale the commanded acceleration as a whole
                for i in range(n):
                    tau_acc[i] *= ratio
            for i in range(n):
                tau = tau_acc[i] + bias[i]
                old = peak[b, i]
                if old == old and not abs(tau) <= old:  # as np.maximum: a NaN, once there, stays
                    peak[b, i] = abs(tau)
                acc[i] = tau - bias[i]
            _cholesky(mass, low)
            _chol_solve(low, acc, qdd)
            hit = False
            for j in range(n):
                qd[b, j] = _clamp(qd[b, j] + h * qdd[j], solver[0])
                hit = hit or q[b, j] <= lower[j] or q[b, j] >= upper[j]
            if hit:
                for c in range(n):
                    for j in range(n):
                        unit[j] = 1.0 if j == c else 0.0
                    _chol_solve(low, unit, col)
                    for j in range(n):
                        m_inv[j, c] = col[j]
                _limit_impulses(q[b], qd[b], m_inv, lower, upper, h, solver, dv)
                for j in range(n):
                    qd[b, j] = _clamp(qd[b, j] + dv[j], solver[0])
            for j in range(n):
                q[b, j] += h * qd[b, j]


@njit(cache=True, error_model="numpy")
def _dynamics_all(
    q: Array, qd: Array, origin_p: Array, origin_r: Array, mass_l: Array, com_l: Array, inertia_l: Array,
    gravity: Array, mass: Array, bias: Array,
) -> None:  # fmt: skip
    ws = _workspace(q.shape[1])
    for b in range(q.shape[0]):
        _arm_dynamics(q[b], qd[b], origin_p, origin_r, mass_l, com_l, inertia_l, gravity, ws, mass[b], bias[b], True)

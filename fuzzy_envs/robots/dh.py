"""Standard Denavit–Hartenberg kinematics of serial revolute arms (no PyBullet).

The fuzzy inverse-kinematic mapping of seed 000 ("Fuzzy Inverse Kinematic Mapping", FIKM) is generated
from the DH parameters alone (seed Fig. 2), so this module is the single source of the kinematics of the
three inverse-kinematics arms of SPEC.md §1 (``planar2r_kin``, ``planar4r_kin``, ``arm7``).  URDFs and
``RobotSpec`` objects are built from these tables elsewhere.

Convention (standard/distal DH, Craig's "classic" form used by the seed's ref. [2]): the transform from
frame ``i−1`` to frame ``i`` is

    T_i = Rot_z(θ_i) · Trans_z(d_i) · Trans_x(a_i) · Rot_x(α_i),   θ_i = q_i + θ_offset,i,

so joint ``i`` rotates about ``z_{i−1}``; frame 0 is the base, frame ``n`` the end effector (a tool offset
is part of the last row).  All joints are revolute.  Lengths in metres, angles in radians.

The position Jacobian is the geometric one, ``J_v,j = z_{j−1} × (p_n − p_{j−1})`` (seed eq. 1,
``dr = J(Θ) dΘ``).  An arm whose twists are all zero moves in the base x–y plane; for it the task space is
2-D and :meth:`DHTable.jacobian` returns the ``2 × n`` x–y rows.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]

__all__ = ["DHTable", "arm7", "planar2r_kin", "planar4r_kin"]


def _as_tuple(name: str, values: ArrayLike, n: int | None = None) -> tuple[float, ...]:
    arr = np.asarray(values, dtype=float).reshape(-1)
    if n is not None and arr.size != n:
        raise ValueError(f"{name} has {arr.size} entries; expected {n} (one per joint)")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} = {arr.tolist()} contains NaN/inf; all DH entries must be finite")
    return tuple(float(v) for v in arr)


@dataclass(frozen=True)
class DHTable:
    """Standard DH table of an ``n``-joint revolute arm.

    Attributes:
        a: link lengths a_i [m], one per joint.
        alpha: link twists α_i [rad].
        d: link offsets d_i [m].
        theta_offset: constant joint-angle offsets [rad] (θ_i = q_i + offset); zero by default.
        q_min, q_max: joint limits [rad]; ±π by default.
        name: a label used in reports.
    """

    a: tuple[float, ...]
    alpha: tuple[float, ...]
    d: tuple[float, ...]
    theta_offset: tuple[float, ...] = ()
    q_min: tuple[float, ...] = ()
    q_max: tuple[float, ...] = ()
    name: str = "arm"
    _cache: dict = field(default_factory=dict, init=False, repr=False, compare=False, hash=False)
    _lists: tuple = field(default=(), init=False, repr=False, compare=False, hash=False)

    def __post_init__(self) -> None:
        a = _as_tuple("a", self.a)
        n = len(a)
        if n < 1:
            raise ValueError("a DH table needs at least one joint; got an empty 'a'")
        set_ = object.__setattr__
        set_(self, "a", a)
        set_(self, "alpha", _as_tuple("alpha", self.alpha, n))
        set_(self, "d", _as_tuple("d", self.d, n))
        set_(self, "theta_offset", _as_tuple("theta_offset", self.theta_offset or (0.0,) * n, n))
        set_(self, "q_min", _as_tuple("q_min", self.q_min or (-np.pi,) * n, n))
        set_(self, "q_max", _as_tuple("q_max", self.q_max or (np.pi,) * n, n))
        bad = [i for i in range(n) if not self.q_min[i] < self.q_max[i]]
        if bad:
            raise ValueError(f"joint limits of joints {bad} have q_min >= q_max; need q_min < q_max [rad]")
        c = self._cache
        c["a"], c["d"] = np.array(self.a), np.array(self.d)
        c["ca"], c["sa"] = np.cos(self.alpha), np.sin(self.alpha)
        c["off"] = np.array(self.theta_offset)
        kinds = [0 if abs(al) < 1e-12 else 1 if abs(al - np.pi / 2) < 1e-12 else -1 if abs(al + np.pi / 2) < 1e-12
                 else 2 for al in self.alpha]  # fmt: skip
        set_(self, "_lists", tuple(zip(self.theta_offset, self.a, self.d, c["ca"].tolist(), c["sa"].tolist(),
                                       kinds, strict=True)))  # fmt: skip

    # ------------------------------------------------------------------ properties
    @property
    def n_joints(self) -> int:
        """Number of (revolute) joints n."""
        return len(self.a)

    @property
    def is_planar(self) -> bool:
        """True when every twist is 0 (mod π rad ≠ ±π/2): the arm moves in the base x–y plane."""
        return bool(np.all(np.abs(np.sin(self.alpha)) < 1e-12))

    @property
    def task_dim(self) -> int:
        """Dimension of the position task space: 2 for planar arms, else 3."""
        return 2 if self.is_planar else 3

    @property
    def reach(self) -> float:
        """Upper bound of the distance from the base origin to the end effector [m]: Σ(|a_i| + |d_i|)."""
        return float(np.sum(np.abs(self.a)) + np.sum(np.abs(self.d)))

    def twists_are_right_angles(self, tol: float = 1e-9) -> bool:
        """True when every α_i ∈ {0, ±π/2} (within ``tol`` rad), the class the seed's eq. 8 assumes."""
        dist = np.abs(np.asarray(self.alpha)[:, None] - np.array([0.0, np.pi / 2, -np.pi / 2]))
        return bool(np.all(dist.min(axis=1) < tol))

    # ------------------------------------------------------------------ kinematics
    def _check_q(self, q: ArrayLike) -> Array:
        q = np.asarray(q, dtype=float)
        if q.ndim == 0 or q.shape[-1] != self.n_joints:
            raise ValueError(f"q has shape {q.shape}; expected (..., {self.n_joints}) joint angles [rad]")
        if not np.all(np.isfinite(q)):
            raise ValueError(f"q = {q.tolist()} contains NaN/inf; joint angles must be finite [rad]")
        return q

    def link_transforms(self, q: ArrayLike) -> Array:
        """Homogeneous transforms of frames 0…n in the base frame, shape ``(..., n + 1, 4, 4)``."""
        q = self._check_q(q)
        c = self._cache
        th = q + c["off"]
        ct, st = np.cos(th), np.sin(th)
        ca, sa = c["ca"], c["sa"]
        n = self.n_joints
        local = np.zeros((*q.shape[:-1], n, 4, 4))
        local[..., 0, 0], local[..., 0, 1], local[..., 0, 2] = ct, -st * ca, st * sa
        local[..., 1, 0], local[..., 1, 1], local[..., 1, 2] = st, ct * ca, -ct * sa
        local[..., 0, 3], local[..., 1, 3] = c["a"] * ct, c["a"] * st
        local[..., 2, 1], local[..., 2, 2], local[..., 2, 3] = sa, ca, c["d"]
        local[..., 3, 3] = 1.0
        frames = np.empty((*q.shape[:-1], n + 1, 4, 4))
        frames[..., 0, :, :] = np.eye(4)
        for i in range(n):  # the chain is inherently sequential; n ≤ 7 products of 4×4
            frames[..., i + 1, :, :] = frames[..., i, :, :] @ local[..., i, :, :]
        return frames

    def forward_kinematics(self, q: ArrayLike, full_pose: bool = False) -> Array:
        """End-effector position [m] (``(..., task_dim)``) or, with ``full_pose``, its 4×4 transform."""
        frames = self.link_transforms(q)
        if full_pose:
            return frames[..., -1, :, :]
        return frames[..., -1, : self.task_dim, 3]

    def geometric_jacobian(self, q: ArrayLike) -> Array:
        """Full geometric Jacobian ``(..., 6, n)``: rows v_x, v_y, v_z [m/rad], ω_x, ω_y, ω_z [1]."""
        frames = self.link_transforms(q)
        z = frames[..., :-1, :3, 2]  # (..., n, 3) joint axes z_{j−1}
        r = frames[..., -1:, :3, 3] - frames[..., :-1, :3, 3]  # p_n − p_{j−1}
        jv = np.stack(
            (
                z[..., 1] * r[..., 2] - z[..., 2] * r[..., 1],
                z[..., 2] * r[..., 0] - z[..., 0] * r[..., 2],
                z[..., 0] * r[..., 1] - z[..., 1] * r[..., 0],
            ),
            axis=-2,
        )
        return np.concatenate((jv, np.swapaxes(z, -1, -2)), axis=-2)

    def jacobian(self, q: ArrayLike) -> Array:
        """Position Jacobian ``(..., task_dim, n)`` [m/rad] (seed eq. 1): 2×n for planar arms, else 3×n."""
        return self.geometric_jacobian(q)[..., : self.task_dim, :]

    def position_and_jacobian_lists(self, q: Sequence[float]) -> tuple[list[float], list[list[float]]]:
        """Position [m] and position Jacobian [m/rad] of one configuration as Python lists.

        The real-time path of the resolved-rate controllers (seed §V-B counts its operations): for a
        single 3–7 joint configuration, scalar arithmetic beats numpy's per-call overhead several times.
        Columns use x_i = c x + s y, z_i = −sα(−s x + c y) + cα z, p_i = p + d z + a x_i (frames i−1 → i).
        ``q`` is not validated here; callers check finiteness.
        """
        cos, sin = math.cos, math.sin
        xx, xy, xz, yx, yy, yz, zx, zy, zz = 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0
        px = py = pz = 0.0
        axes, origins = [], []
        for qi, (off, a, d, ca, sa, kind) in zip(q, self._lists, strict=True):
            axes.append((zx, zy, zz))
            origins.append((px, py, pz))
            c, s = cos(qi + off), sin(qi + off)
            if d:
                px, py, pz = px + d * zx, py + d * zy, pz + d * zz
            ux, uy, uz = c * yx - s * xx, c * yy - s * xy, c * yz - s * xz  # y rotated by θ, before Rx(α)
            xx, xy, xz = c * xx + s * yx, c * xy + s * yy, c * xz + s * yz
            if kind == 0:  # α = 0: y = u, z unchanged (the common cases are specialised: seed §V-B)
                yx, yy, yz = ux, uy, uz
            elif kind == 1:  # α = +90°: y = z, z = −u
                yx, yy, yz, zx, zy, zz = zx, zy, zz, -ux, -uy, -uz
            elif kind == -1:  # α = −90°: y = −z, z = u
                yx, yy, yz, zx, zy, zz = -zx, -zy, -zz, ux, uy, uz
            else:
                yx, yy, yz, zx, zy, zz = (
                    ca * ux + sa * zx, ca * uy + sa * zy, ca * uz + sa * zz,
                    ca * zx - sa * ux, ca * zy - sa * uy, ca * zz - sa * uz,
                )  # fmt: skip
            if a:
                px, py, pz = px + a * xx, py + a * xy, pz + a * xz
        jx, jy, jz = [], [], []
        for (ax, ay, az), (ox, oy, oz) in zip(axes, origins, strict=True):
            rx, ry, rz = px - ox, py - oy, pz - oz
            jx.append(ay * rz - az * ry)
            jy.append(az * rx - ax * rz)
            jz.append(ax * ry - ay * rx)
        if self.task_dim == 2:
            return [px, py], [jx, jy]
        return [px, py, pz], [jx, jy, jz]

    def position_and_jacobian(self, q: ArrayLike) -> tuple[Array, Array]:
        """End-effector position ``(..., task_dim)`` [m] and position Jacobian ``(..., task_dim, n)``."""
        q = self._check_q(q)
        if q.ndim == 1:
            p, jac = self.position_and_jacobian_lists(q.tolist())
            return np.array(p), np.array(jac)
        frames = self.link_transforms(q)
        z = frames[..., :-1, :3, 2]
        p = frames[..., -1, :3, 3]
        r = p[..., None, :] - frames[..., :-1, :3, 3]
        jv = np.stack(
            (
                z[..., 1] * r[..., 2] - z[..., 2] * r[..., 1],
                z[..., 2] * r[..., 0] - z[..., 0] * r[..., 2],
                z[..., 0] * r[..., 1] - z[..., 1] * r[..., 0],
            ),
            axis=-2,
        )
        m = self.task_dim
        return p[..., :m], jv[..., :m, :]


def planar2r_kin() -> DHTable:
    """Seed 000's planar 2R arm (SPEC §1): l1 = l2 = 0.75 m, reach 1.5 m; stretched along +x at q = 0."""
    return DHTable(a=(0.75, 0.75), alpha=(0.0, 0.0), d=(0.0, 0.0), name="planar2r_kin")


def planar4r_kin() -> DHTable:
    """Seed 000's planar 4R arm (SPEC §1): four links of 0.375 m (reach 1.5 m), two redundant DOF."""
    return DHTable(a=(0.375,) * 4, alpha=(0.0,) * 4, d=(0.0,) * 4, name="planar4r_kin")


def arm7() -> DHTable:
    """A 7-DOF offset anthropomorphic arm for seed 000's 3-D tasks (SPEC §1).

    The seed gives only two facts: the end effector is at (0.2, −0.6, 0.6) m at zero joint angles and the
    workspace contains (0.7, −0.35, −0.15) m; twists are restricted to {0, ±90°} (seed §II-B).  This
    design is an S–R–S arm (shoulder yaw/pitch, upper-arm roll, elbow, forearm roll, wrist pitch, tool
    roll) in the style of a KUKA-iiwa-class arm, with three offsets so that no joint axis passes through
    the end effector at zero angles and every joint moves the tool point (a_7 ≠ 0):

    ==  ======  ======  ======  =======  ======================================================
    i   a [m]   α       d [m]   θ_off    role
    ==  ======  ======  ======  =======  ======================================================
    1   0.10    −90°    0.30    −90°     shoulder yaw about the vertical base axis, 0.3 m column,
                                         0.1 m shoulder offset
    2   0       +90°    0        0       shoulder pitch
    3   0       −90°    0.40     0       upper-arm roll; upper arm 0.40 m (vertical at q = 0)
    4   0       +90°    0.20    +90°     elbow (bent 90° at q = 0), 0.2 m elbow offset
    5   0       −90°    0.40     0       forearm roll; forearm 0.40 m
    6   0       +90°    0        0       wrist pitch
    7   0.10    0       0.10     0       tool roll; 0.1 m flange + 0.1 m tool offset
    ==  ======  ======  ======  =======  ======================================================

    The offsets were chosen (multiples of 90° only) so that FK(0) = (0.2, −0.6, 0.6) m exactly; the
    position Jacobian there has smallest singular value ≈ 0.29 m (well conditioned start), and the target
    (0.7, −0.35, −0.15) m is reached inside the joint limits (checked in ``tests/test_dh.py``).  Joint
    limits: ±170° for the rolls/yaw, ±120° for the pitches (2, 4, 6), measured from this zero pose.
    """
    deg = np.pi / 180.0
    return DHTable(
        a=(0.10, 0.0, 0.0, 0.0, 0.0, 0.0, 0.10),
        alpha=(-90 * deg, 90 * deg, -90 * deg, 90 * deg, -90 * deg, 90 * deg, 0.0),
        d=(0.30, 0.0, 0.40, 0.20, 0.40, 0.0, 0.10),
        theta_offset=(-90 * deg, 0.0, 0.0, 90 * deg, 0.0, 0.0, 0.0),
        q_min=tuple(np.array([-170, -120, -170, -120, -170, -120, -170]) * deg),
        q_max=tuple(np.array([170, 120, 170, 120, 170, 120, 170]) * deg),
        name="arm7",
    )

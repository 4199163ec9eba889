"""Cartesian references of seed 000 (FIKM): the large-step targets and the tracked paths, as pure
functions of time with analytic velocity, plus a position IK used to place the arm on a path's start.

Every path is a frozen dataclass ``path(t) -> (x_d, ẋ_d)`` with ``t`` [s] a scalar (arrays ``(m,)``) or
``(T,)`` (arrays ``(T, m)``), m = 2 (planar arms, base x–y plane) or 3; metres and m/s.  The end effector
moves along the path at the **constant speed** ``length / duration`` (the seed reports only the average
speed ``v = l_path / t_f``; a constant speed makes the two equal) and holds the end point for
``t > duration``; every run lasts ``t_f + 0.4 s`` (seed §IV-B).

**Reconstructed paths.**  The seed prints only the length, duration and average speed of each path
(eqs. 32, 34, 36, 38, 40) and plots whose coordinates the text does not give.  Shapes chosen here match
those numbers exactly (lengths checked in ``tests/test_kinematic_env.py``) and lie inside the arms'
workspaces:

=====================  =======================================================  ==========  ========
path                   shape (this project's reconstruction)                    length      t_f
=====================  =======================================================  ==========  ========
2R curved (eq. 32)     circle, centre (0.8, 0.2) m, r = 3.99/2π = 0.6350 m,    3.99 m      6 s
                       counter-clockwise from centre + (r, 0)
4R curved (eq. 34)     circle, centre (0.75, 0.3) m, r = 3.63/2π = 0.5777 m,   3.63 m      3 s
                       counter-clockwise from centre + (r, 0)
7-DOF complex (36)     closed polyline with 9 sharp corners from (0.2, −0.6,    5.28 m      12.6 s
                       0.6) m through (0.7, −0.35, −0.15) m (``ARM7_COMPLEX``),
                       scaled about its start to the exact length
7-DOF curved (38)      circle in the vertical x–z plane through (0.2, −0.6,     31.55 cm    4 s
                       0.6) m, centre 5.02 cm below it, r = 0.3155/2π
7-DOF line (40)        (0.2, −0.6, 0.6) → (0.7, −0.35, −0.15) m                 93.54 cm    10 s
Table III              the line at 9.35, 18.71, 46.77 cm/s (t_f = 10, 5, 2 s)
=====================  =======================================================  ==========  ========

The planar circles start at regular (non-singular) configurations found by :func:`position_ik`; the
7-DOF paths start at q = 0, where the seed puts the end effector at (0.2, −0.6, 0.6) m.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzy_envs import validation as check
from fuzzy_envs.robots.dh import DHTable

Array = NDArray[np.float64]

__all__ = [
    "ARM7_COMPLEX",
    "PATHS",
    "CartesianPath",
    "CirclePath",
    "PolylinePath",
    "is_reachable",
    "line_path",
    "paper000_path",
    "position_ik",
    "seed000_path",
]

#: time the arm is given to settle after a path stops [s] (seed §IV-B)
HOLD_TIME = 0.4


def _point(name: str, value: ArrayLike, dim: int | None = None) -> Array:
    arr = np.asarray(value, dtype=float).reshape(-1)
    if dim is not None and arr.size != dim:
        raise ValueError(f"{name} = {np.asarray(value).tolist()} has {arr.size} coordinates; expected {dim} [m]")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} = {arr.tolist()} contains NaN/inf; coordinates must be finite [m]")
    return arr


class CartesianPath:
    """Base of the paths: ``length`` [m], ``duration`` t_f [s], ``start``/``end`` [m], ``dim``."""

    length: float
    duration: float
    dim: int

    @property
    def speed(self) -> float:
        """Average (= constant) speed along the path [m/s]."""
        return self.length / self.duration

    def arc_length(self, t: Array) -> Array:
        """Travelled arc length s(t) = v·clip(t, 0, t_f) [m]."""
        return self.speed * np.clip(t, 0.0, self.duration)

    def moving(self, t: Array) -> Array:
        """1 while the reference moves (0 ≤ t < t_f), else 0."""
        return ((t >= 0.0) & (t < self.duration)).astype(float)

    def __call__(self, t: float | ArrayLike) -> tuple[Array, Array]:
        arr = np.asarray(t, dtype=float)
        x, xd = self._evaluate(arr.reshape(-1))
        if arr.ndim == 0:
            return x[0], xd[0]
        return x, xd

    def _evaluate(self, t: Array) -> tuple[Array, Array]:  # pragma: no cover - abstract
        raise NotImplementedError

    @property
    def start(self) -> Array:
        return self(0.0)[0]

    @property
    def end(self) -> Array:
        return self(self.duration)[0]


@dataclass(frozen=True)
class PolylinePath(CartesianPath):
    """Straight segments through ``points`` [m] (``(k, m)``, k ≥ 2) at constant speed in ``duration`` [s]."""

    points: tuple[tuple[float, ...], ...]
    duration: float
    _cum: Array = field(init=False, repr=False, compare=False)
    _pts: Array = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        pts = np.asarray(self.points, dtype=float)
        if pts.ndim != 2 or pts.shape[0] < 2 or pts.shape[1] not in (2, 3) or not np.all(np.isfinite(pts)):
            raise ValueError(f"points must be ≥ 2 finite 2-D or 3-D points [m], got {np.asarray(self.points).tolist()}")
        seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        if np.any(seg <= 0):
            raise ValueError(
                f"consecutive points must differ; zero-length segments at {np.flatnonzero(seg <= 0).tolist()}"
            )
        check.positive("duration", self.duration)
        object.__setattr__(self, "_pts", pts)
        object.__setattr__(self, "_cum", np.concatenate(([0.0], np.cumsum(seg))))

    @property
    def dim(self) -> int:  # type: ignore[override]
        return int(self._pts.shape[1])

    @property
    def length(self) -> float:  # type: ignore[override]
        return float(self._cum[-1])

    def _evaluate(self, t: Array) -> tuple[Array, Array]:
        s = self.arc_length(t)
        k = np.clip(np.searchsorted(self._cum, s, side="right") - 1, 0, len(self._cum) - 2)
        p0, p1 = self._pts[k], self._pts[k + 1]
        seg = (self._cum[k + 1] - self._cum[k])[:, None]
        u = (p1 - p0) / seg
        x = p0 + u * (s - self._cum[k])[:, None]
        return x, u * (self.speed * self.moving(t))[:, None]


@dataclass(frozen=True)
class CirclePath(CartesianPath):
    """One counter-clockwise turn (about ``normal``) of the circle through ``start`` around ``center`` [m].

    Planar (2-D) circles turn about +z; 3-D ones about the unit ``normal``, which must be ⟂ (start − center).
    """

    center: tuple[float, ...]
    start_point: tuple[float, ...]
    duration: float
    normal: tuple[float, float, float] = (0.0, 0.0, 1.0)
    _frame: tuple[Array, Array, Array, float] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        c = _point("center", self.center)
        p = _point("start_point", self.start_point, c.size)
        if c.size not in (2, 3):
            raise ValueError(f"center must have 2 or 3 coordinates [m], got {c.tolist()}")
        check.positive("duration", self.duration)
        r_vec = np.zeros(3)
        r_vec[: c.size] = p - c
        radius = float(np.linalg.norm(r_vec))
        if radius <= 0:
            raise ValueError(f"start_point {p.tolist()} equals center; the radius must be > 0 [m]")
        n = _point("normal", self.normal, 3)
        n = n / np.linalg.norm(n)
        if abs(float(n @ r_vec)) > 1e-9 * radius:
            raise ValueError(f"normal {n.tolist()} must be perpendicular to start_point − center {r_vec.tolist()}")
        e1 = r_vec / radius
        e2 = np.cross(n, e1)
        c3 = np.zeros(3)
        c3[: c.size] = c
        object.__setattr__(self, "_frame", (c3, e1, e2, radius))

    @property
    def dim(self) -> int:  # type: ignore[override]
        return len(self.center)

    @property
    def radius(self) -> float:
        return self._frame[3]

    @property
    def length(self) -> float:  # type: ignore[override]
        return 2.0 * math.pi * self.radius

    def _evaluate(self, t: Array) -> tuple[Array, Array]:
        c, e1, e2, r = self._frame
        phi = self.arc_length(t) / r
        cp, sp = np.cos(phi)[:, None], np.sin(phi)[:, None]
        x = c + r * (cp * e1 + sp * e2)
        xd = (self.speed * self.moving(t))[:, None] * (-sp * e1 + cp * e2)
        return x[:, : self.dim], xd[:, : self.dim]


def line_path(start: ArrayLike, end: ArrayLike, duration: float) -> PolylinePath:
    """The straight line ``start`` → ``end`` [m] in ``duration`` [s]."""
    a, b = _point("start", start), _point("end", end)
    return PolylinePath(points=(tuple(a), tuple(_point("end", b, a.size))), duration=duration)


# ---------------------------------------------------------------------------------------- IK
def position_ik(
    table: DHTable, x: ArrayLike, q_init: ArrayLike, iterations: int = 300, damping: float = 1e-3
) -> tuple[Array, float]:
    """Damped-least-squares position IK (Wampler 1986), batched over ``q_init`` rows ``(B, n)``.

    Iterates q ← clip(q + Jᵀ(JJᵀ + λ²I)⁻¹(x − FK(q)), q_min, q_max) with steps limited to 0.3 rad; returns
    the best joint vector [rad] over the batch and its position residual [m].  Used only to place the arm
    on a path's start and to test reachability, never as a policy.
    """
    target = _point("x", x, table.task_dim)
    q = np.atleast_2d(np.asarray(q_init, dtype=float)).copy()
    lo, hi = np.asarray(table.q_min), np.asarray(table.q_max)
    eye = np.eye(table.task_dim)
    for _ in range(iterations):
        p, jac = table.position_and_jacobian(q)
        err = target - p
        jjt = jac @ np.swapaxes(jac, -1, -2) + damping**2 * eye
        dq = (np.swapaxes(jac, -1, -2) @ np.linalg.solve(jjt, err[..., None]))[..., 0]
        scale = np.minimum(1.0, 0.3 / np.maximum(np.abs(dq).max(axis=-1, keepdims=True), 1e-12))
        q = np.clip(q + scale * dq, lo, hi)
    res = np.linalg.norm(target - table.forward_kinematics(q), axis=-1)
    best = int(np.argmin(res))
    return q[best], float(res[best])


def _ik_seeds(table: DHTable, count: int = 16) -> Array:
    """Deterministic IK start configurations: zero plus a fixed pseudo-random set inside the limits."""
    rng = np.random.default_rng(12345)
    lo, hi = np.asarray(table.q_min), np.asarray(table.q_max)
    return np.vstack((np.zeros(table.n_joints), rng.uniform(0.8 * lo, 0.8 * hi, (count - 1, table.n_joints))))


def is_reachable(table: DHTable, x: ArrayLike, tol: float = 1e-4) -> bool:
    """Whether position ``x`` [m] is in the workspace (inside joint limits), to ``tol`` [m].

    Planar arms: the annulus r_min ≤ |x| ≤ Σ|a_i| (joint limits of ±π leave it whole), r_min =
    max(0, max a − (Σa − max a)).  3-D arms: :func:`position_ik` from 16 fixed seeds converges within ``tol``.
    """
    p = _point("target", x, table.task_dim)
    if table.is_planar:
        a = np.abs(np.asarray(table.a))
        r_min = max(0.0, float(a.max() - (a.sum() - a.max())))
        r = float(np.linalg.norm(p))
        return r_min - 1e-9 <= r <= float(a.sum()) + 1e-9
    if np.linalg.norm(p) > table.reach + 1e-9:
        return False
    return position_ik(table, p, _ik_seeds(table))[1] < tol


# ---------------------------------------------------------------------------- the seed's paths
_P0 = (0.2, -0.6, 0.6)
#: corners of the 7-DOF "complex path with sharp turns" before scaling to 5.28 m (a reconstruction)
ARM7_COMPLEX: tuple[tuple[float, float, float], ...] = (
    _P0,
    (0.7, -0.6, 0.6),
    (0.7, -0.1, 0.6),
    (0.7, -0.1, 0.0),
    (0.4, -0.1, -0.2),
    (0.3, -0.5, 0.0),
    (0.7, -0.35, -0.15),
    (0.3, -0.8, 0.3),
    (0.3, -0.3, 0.5),
    (0.0, -0.5, 0.7),
    _P0,
)


def _scaled_polyline(points: tuple[tuple[float, ...], ...], length: float, duration: float) -> PolylinePath:
    pts = np.asarray(points, dtype=float)
    raw = PolylinePath(points=points, duration=duration).length
    scaled = pts[0] + (pts - pts[0]) * (length / raw)
    return PolylinePath(points=tuple(map(tuple, scaled)), duration=duration)


def _circle(
    center: ArrayLike,
    length: float,
    duration: float,
    normal: tuple[float, float, float] = (0.0, 0.0, 1.0),
    start_dir: ArrayLike | None = None,
) -> CirclePath:
    """Circle of circumference ``length`` [m] around ``center``, starting at center + r·start_dir."""
    r = length / (2.0 * math.pi)
    c = np.asarray(center, float)
    d = np.asarray(start_dir if start_dir is not None else np.eye(c.size)[0], float)
    return CirclePath(center=tuple(c), start_point=tuple(c + r * d), duration=duration, normal=normal)


#: (robot, path name) → (builder(duration) → path, default t_f [s], seed equation)
PATHS = {
    ("planar2r_kin", "curved"): (lambda tf: _circle((0.8, 0.2), 3.99, tf), 6.0, "eq. 32"),
    ("planar4r_kin", "curved"): (lambda tf: _circle((0.75, 0.3), 3.63, tf), 3.0, "eq. 34"),
    ("arm7", "complex"): (lambda tf: _scaled_polyline(ARM7_COMPLEX, 5.28, tf), 12.6, "eq. 36"),
    (
        "arm7",
        "curved",
    ): (
        lambda tf: _circle(
            np.asarray(_P0) - (0.0, 0.0, 0.3155 / (2 * math.pi)), 0.3155, tf, (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)
        ),
        4.0,
        "eq. 38",
    ),
    ("arm7", "line"): (lambda tf: line_path(_P0, (0.7, -0.35, -0.15), tf), 10.0, "eq. 40"),
}


def paper000_path(robot: str, name: str, duration: float | None = None, speed: float | None = None) -> CartesianPath:
    """The seed's path ``name`` for ``robot`` (table above); ``duration`` [s] or ``speed`` [m/s] override
    t_f (Table III: the 7-DOF line at 0.0935, 0.1871, 0.4677 m/s → t_f = 10, 5, 2 s)."""
    if (robot, name) not in PATHS:
        allowed = sorted(f"{r}/{p}" for r, p in PATHS)
        raise ValueError(f"no path {name!r} for robot {robot!r}; allowed robot/path pairs: {allowed}")
    if duration is not None and speed is not None:
        raise ValueError("give either duration [s] or speed [m/s], not both")
    build, tf, _ = PATHS[(robot, name)]
    if duration is not None:
        tf = check.positive("duration", duration)
    path = build(tf)
    if speed is not None:
        path = build(path.length / check.positive("speed", speed, unit="m/s"))
    return path


def seed000_path(*args: Any, **kwargs: Any) -> Any:
    """Deprecated name of :func:`paper000_path` ("seed" means an RNG seed in this project; the papers are "paper")."""
    warnings.warn("seed000_path is deprecated; use paper000_path", DeprecationWarning, stacklevel=2)
    return paper000_path(*args, **kwargs)

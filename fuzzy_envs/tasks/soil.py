"""Resistive tool–soil force and collected soil mass for the digging task (seed 001, SPEC §1 soil model).

Force law. While the tool tip is below the soil surface (depth d = surface_z − z_tip > 0) the soil
resists the tool's motion with

    |F| = w · [ ρ g d² N_γ + c d N_c + q_s d N_q ]   (static part: simplified Fundamental
                                                     Earthmoving Equation, McKyes 1985; Reece 1964)
        + w · d · ρ v² N_a                            (inertial part of the FEE: soil accelerated to v)
        + w · d · k_v v                               (visco-plastic rate term: Bingham-like excess
                                                     resistance growing linearly with speed)

with tool width w [m], bulk density ρ [kg/m³], gravity g [m/s²], cohesion c [Pa], surcharge
q_s [Pa] and speed v = |ṗ_tip| [m/s]. The N factors are those of a vertical, smooth blade in
Rankine passive failure (the FEE's closed-form special case): K_p = tan²(45° + φ/2),
N_γ = K_p/2, N_c = 2√K_p, N_q = K_p, with internal friction angle φ; N_a = 1 is the momentum flux
of the soil in front of the blade. The force acts against the tool velocity,
F = −|F| · v̂ with v̂ = v / √(|v|² + v_ε²): the regularised direction (v_ε = ``speed_eps``) makes the
force continuous and zero at rest instead of an undefined static friction — a pure-resistance
model, adequate for a torque-controlled simulation (it never drives the tool).

Presets. ``loose_regolith``: lunar/Martian-analogue loose regolith (ρ = 1500 kg/m³, c = 0.2 kPa,
φ = 32°; Carrier et al., Lunar Sourcebook); ``compacted``: dense, cohesive soil (ρ = 1900 kg/m³,
c = 4 kPa, φ = 40°). Gravity defaults to Earth's, as in the seed's test-bed; set ``gravity`` for
other bodies. ``SoilParams.sample`` perturbs every parameter for robustness studies, deterministic
for a given numpy Generator.

Collected mass. A bucket/scoop of width w sweeps the soil above its tip: the swept volume is
V = w ∫ d ds over the horizontal path length s (trapezoidal rule over the sampled path), the mass
ρ V, capped at the bucket capacity if one is given.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from typing import ClassVar

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


@dataclass(frozen=True)
class SoilParams:
    """Parameters of the tool–soil interaction (SI units).

    Attributes:
        bulk_density: ρ [kg/m³].
        cohesion: c [Pa].
        friction_angle: internal friction angle φ [rad], in (0, π/2).
        surcharge: q_s, pressure on the surface ahead of the tool [Pa].
        viscous_coeff: k_v of the visco-plastic rate term [N·s/m³].
        inertial_factor: N_a of the inertial FEE term [-].
        gravity: g [m/s²].
        speed_eps: v_ε, speed below which the force direction is smoothed [m/s].
        name: label of the soil.
    """

    bulk_density: float = 1500.0
    cohesion: float = 200.0
    friction_angle: float = float(np.deg2rad(32.0))
    surcharge: float = 0.0
    viscous_coeff: float = 2.0e4
    inertial_factor: float = 1.0
    gravity: float = 9.81
    speed_eps: float = 1e-3
    name: str = "loose_regolith"

    PRESETS: ClassVar[tuple[str, ...]] = ("loose_regolith", "compacted")
    _VARIED: ClassVar[tuple[str, ...]] = (
        "bulk_density",
        "cohesion",
        "friction_angle",
        "surcharge",
        "viscous_coeff",
        "inertial_factor",
    )

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if f.name == "name":
                continue
            if not np.isfinite(v) or v < 0.0:
                raise ValueError(f"SoilParams.{f.name}={v!r}: must be a finite number ≥ 0")
        if not 0.0 < self.friction_angle < np.pi / 2:
            raise ValueError(f"SoilParams.friction_angle={self.friction_angle!r} rad: must lie in (0, π/2)")
        if self.speed_eps <= 0.0:
            raise ValueError(f"SoilParams.speed_eps={self.speed_eps!r} m/s: must be > 0")

    @classmethod
    def preset(cls, name: str) -> SoilParams:
        """One of :attr:`PRESETS`: ``"loose_regolith"`` or ``"compacted"``."""
        if name == "loose_regolith":
            return cls()
        if name == "compacted":
            return cls(
                bulk_density=1900.0,
                cohesion=4000.0,
                friction_angle=float(np.deg2rad(40.0)),
                viscous_coeff=8.0e4,
                name="compacted",
            )
        raise ValueError(f"soil preset {name!r}: allowed are {list(cls.PRESETS)}")

    def sample(self, rng: np.random.Generator, spread: float = 0.2) -> SoilParams:
        """A perturbed copy: every physical parameter × U(1 − spread, 1 + spread).

        Args:
            rng: the caller's numpy Generator (e.g. the env's ``np_random``); same state → same soil.
            spread: relative half-width in [0, 1); φ is kept below 89°.
        """
        if not isinstance(rng, np.random.Generator):
            raise ValueError(f"rng={rng!r}: pass a numpy.random.Generator")
        if not 0.0 <= spread < 1.0:
            raise ValueError(f"spread={spread!r}: must lie in [0, 1)")
        factors = rng.uniform(1.0 - spread, 1.0 + spread, len(self._VARIED))
        values = {k: float(getattr(self, k) * f) for k, f in zip(self._VARIED, factors, strict=True)}
        values["friction_angle"] = min(values["friction_angle"], float(np.deg2rad(89.0)))
        return replace(self, **values)

    @property
    def passive_coefficient(self) -> float:
        """Rankine passive earth-pressure coefficient K_p = tan²(π/4 + φ/2) [-]."""
        return float(np.tan(np.pi / 4 + self.friction_angle / 2) ** 2)


def _depth(tip_pos: Array, surface_z: float) -> Array:
    return np.fmax(surface_z - tip_pos[..., -1], 0.0)


def _check_vec(name: str, a: Array) -> Array:
    arr = np.asarray(a, dtype=np.float64)
    if arr.ndim == 0 or arr.shape[-1] not in (2, 3):
        raise ValueError(f"{name} of shape {arr.shape}: last axis must be 2 (x, z) or 3 (x, y, z) [m]")
    return arr


def soil_force_magnitude(depth: Array, speed: Array, params: SoilParams, tool_width: float = 0.05) -> Array:
    """|F| [N] for depth d ≥ 0 [m] and speed v ≥ 0 [m/s] (module docstring formula)."""
    d = np.fmax(np.asarray(depth, dtype=np.float64), 0.0)
    v = np.abs(np.asarray(speed, dtype=np.float64))
    kp = params.passive_coefficient
    rho = params.bulk_density
    static = (
        rho * params.gravity * d**2 * (kp / 2)
        + params.cohesion * d * 2 * np.sqrt(kp)
        + params.surcharge * d * kp
    )
    dynamic = d * (rho * v**2 * params.inertial_factor + params.viscous_coeff * v)
    return np.asarray(tool_width * (static + dynamic))


def soil_force(
    tip_pos: Array,
    tip_vel: Array,
    params: SoilParams,
    surface_z: float = 0.0,
    *,
    tool_width: float = 0.05,
) -> Array:
    """Resistive soil force on the tool tip [N], opposing the tip velocity, zero above the surface.

    Args:
        tip_pos: tip position ``(..., 2)`` as (x, z) or ``(..., 3)`` as (x, y, z) [m]; z is up.
        tip_vel: tip velocity, same shape [m/s].
        params: soil parameters.
        surface_z: height of the (flat) soil surface [m].
        tool_width: width w of the blade/scoop [m], > 0.

    Returns:
        Force vector(s), same shape as ``tip_pos`` [N].
    """
    p = _check_vec("tip_pos", tip_pos)
    v = _check_vec("tip_vel", tip_vel)
    if p.shape[-1] != v.shape[-1]:
        raise ValueError(f"tip_pos {p.shape} and tip_vel {v.shape}: must have the same last dimension")
    if not np.isfinite(tool_width) or tool_width <= 0.0:
        raise ValueError(f"tool_width={tool_width!r} m: must be a finite number > 0")
    speed = np.linalg.norm(v, axis=-1)
    mag = soil_force_magnitude(_depth(p, surface_z), speed, params, tool_width)
    direction = v / np.sqrt(speed**2 + params.speed_eps**2)[..., None]
    return np.asarray(-mag[..., None] * direction)


def swept_volume(tip_path: Array, tool_width: float = 0.05, surface_z: float = 0.0) -> float:
    """Volume of soil swept by a tool of width w along a sampled tip path [m³].

    V = w Σ_k ½ (d_k + d_{k+1}) |Δx_h,k| with d the depth below ``surface_z`` and Δx_h the
    horizontal displacement (x, or x and y) between consecutive samples.

    Args:
        tip_path: positions ``(T, 2)`` or ``(T, 3)`` [m], z last.
    """
    p = _check_vec("tip_path", tip_path)
    if p.ndim != 2 or p.shape[0] < 2:
        raise ValueError(f"tip_path of shape {p.shape}: need (T ≥ 2, 2 or 3)")
    if not np.isfinite(tool_width) or tool_width <= 0.0:
        raise ValueError(f"tool_width={tool_width!r} m: must be a finite number > 0")
    d = _depth(p, surface_z)
    ds = np.linalg.norm(np.diff(p[:, :-1], axis=0), axis=1)
    return float(tool_width * np.sum(0.5 * (d[1:] + d[:-1]) * ds))


def collected_soil_mass(
    tip_path: Array,
    params: SoilParams,
    tool_width: float = 0.05,
    surface_z: float = 0.0,
    capacity_m3: float | None = None,
) -> float:
    """Collected soil mass ρ · min(V_swept, capacity) [kg] along a sampled tip path (:func:`swept_volume`)."""
    vol = swept_volume(tip_path, tool_width, surface_z)
    if capacity_m3 is not None:
        if not np.isfinite(capacity_m3) or capacity_m3 < 0.0:
            raise ValueError(f"capacity_m3={capacity_m3!r}: must be None or a finite number ≥ 0")
        vol = min(vol, capacity_m3)
    return float(params.bulk_density * vol)

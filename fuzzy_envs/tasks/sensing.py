"""What the controller measures: position encoders, velocity estimation and sensor noise.

Real arms do not hand their controller the true state. Seed 004's arm has incremental encoders
and estimates velocity by backward differencing at the 2.5 ms control period; seed 002's arm reads
potentiometers and also differences. :class:`JointSensor` reproduces that, with all randomness drawn
from the env's generator so an episode is reproducible from its seed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]

VELOCITY_ESTIMATES = ("true", "difference")


@dataclass(frozen=True)
class SensorConfig:
    """``encoder_resolution`` [rad/count] per joint (``None``: exact positions); ``velocity_estimate``
    ``"true"`` (the simulator's velocity, plus noise) or ``"difference"`` (backward difference of
    the measured positions over the control period); ``position_noise`` σ [rad] and
    ``velocity_noise`` σ [rad/s] of additive Gaussian noise (applied before quantisation)."""

    encoder_resolution: tuple[float, ...] | None = None
    velocity_estimate: str = "true"
    position_noise: float = 0.0
    velocity_noise: float = 0.0

    def __post_init__(self) -> None:
        if self.velocity_estimate not in VELOCITY_ESTIMATES:
            raise ValueError(
                f"velocity_estimate must be one of {VELOCITY_ESTIMATES}, got {self.velocity_estimate!r}"
            )
        for name in ("position_noise", "velocity_noise"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v >= 0):
                raise ValueError(f"{name} must be a finite standard deviation >= 0, got {v!r}")
        if self.encoder_resolution is not None and not all(
            np.isfinite(r) and r > 0 for r in self.encoder_resolution
        ):
            raise ValueError(f"encoder_resolution must be positive [rad/count], got {self.encoder_resolution!r}")

    @property
    def ideal(self) -> bool:
        return (
            self.encoder_resolution is None
            and self.velocity_estimate == "true"
            and self.position_noise == 0.0
            and self.velocity_noise == 0.0
        )


class JointSensor:
    """Stateful measurement of (q, q̇) at the control period ``dt`` [s]."""

    def __init__(self, config: SensorConfig, n_dof: int, dt: float) -> None:
        self.config = config
        self.dt = dt
        self._res = None if config.encoder_resolution is None else np.asarray(config.encoder_resolution, float)
        if self._res is not None and self._res.shape != (n_dof,):
            raise ValueError(f"encoder_resolution needs {n_dof} entries, got {config.encoder_resolution!r}")
        self._prev_q: Array | None = None
        self._ideal = config.ideal
        self._fast = (
            self._res is not None
            and config.velocity_estimate == "difference"
            and config.position_noise == 0.0
            and config.velocity_noise == 0.0
        )
        self._res_list = [] if self._res is None else self._res.tolist()
        self._prev_list: list[float] = []

    def reset(self, q: Array, rng: np.random.Generator) -> None:
        """Start a new episode at rest at ``q`` (the difference estimate starts at zero velocity)."""
        self._prev_q = None
        self._prev_q = self._position(q, rng)
        self._prev_list = self._prev_q.tolist()

    def _position(self, q: Array, rng: np.random.Generator) -> Array:
        cfg = self.config
        if cfg.position_noise > 0.0:
            q = q + rng.normal(0.0, cfg.position_noise, q.shape)
        if self._res is not None:
            q = np.round(q / self._res) * self._res
        return q

    def measure(self, q: Array, qd: Array, rng: np.random.Generator) -> tuple[Array, Array]:
        """Measured position [rad] and velocity [rad/s] from the true state."""
        if self._ideal:
            return q, qd
        if self._fast and self._prev_q is not None:
            # quantised encoders + backward difference without noise: on Python floats (hot path)
            res, prev, inv_dt = self._res_list, self._prev_list, 1.0 / self.dt
            q_l = [round(x / r) * r for x, r in zip(q.tolist(), res)]
            qd_l = [(a - b) * inv_dt for a, b in zip(q_l, prev)]
            self._prev_list = q_l
            self._prev_q = q_l  # type: ignore[assignment]
            return np.array(q_l), np.array(qd_l)
        q_m = self._position(q, rng)
        if self.config.velocity_estimate == "difference":
            prev = q_m if self._prev_q is None else self._prev_q
            qd_m = (q_m - prev) / self.dt
        else:
            qd_m = qd
        if self.config.velocity_noise > 0.0:
            qd_m = qd_m + rng.normal(0.0, self.config.velocity_noise, qd.shape)
        self._prev_q = q_m
        return q_m, qd_m

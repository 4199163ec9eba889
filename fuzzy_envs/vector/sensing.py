"""Batched :class:`~fuzzy_envs.tasks.sensing.JointSensor`: what N controllers measure (encoder quantisation,
differenced velocity, sensor noise), with the single sensor's operations and draw order.

Noise comes in as standard normals from :class:`~fuzzy_envs.vector.streams.NormalStreams` (position noise
first, then velocity noise, as the single sensor draws them).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from fuzzy_envs.tasks.sensing import SensorConfig

Array = NDArray[np.float64]


class BatchJointSensor:
    """Measured (q, q̇) of N arms at the control period ``dt`` [s]; arrays are joint-major (n, k), one column
    per arm; noise ``z`` is (normals, k): position-noise rows first, then velocity-noise rows."""

    def __init__(self, config: SensorConfig, n_envs: int, n_dof: int, dt: float) -> None:
        self.config = config
        self.dt = dt
        self.n_dof = n_dof
        self._res = None if config.encoder_resolution is None else np.asarray(config.encoder_resolution, float)
        self.ideal = config.ideal
        self.difference = config.velocity_estimate == "difference"
        # the single sensor's fast path (quantised + differenced, no noise) multiplies by 1/dt; its general
        # path divides by dt: the two round differently, so both are kept
        self._fast = self._res is not None and self.difference and config.position_noise == 0.0 and (
            config.velocity_noise == 0.0
        )
        self._res_col = None if self._res is None else self._res.reshape(-1, 1)
        self._prev = np.zeros((n_dof, n_envs))

    @property
    def normals_per_measure(self) -> int:
        """Standard normals one :meth:`measure` uses per arm (position noise, then velocity noise)."""
        if self.ideal or self._fast:
            return 0
        return self.n_dof * ((self.config.position_noise > 0.0) + (self.config.velocity_noise > 0.0))

    @property
    def normals_per_reset(self) -> int:
        """Standard normals one :meth:`reset` uses per arm."""
        return self.n_dof if (not self.ideal and self.config.position_noise > 0.0) else 0

    def _position(self, q: Array, z: Array | None) -> Array:
        if self.config.position_noise > 0.0 and z is not None:
            q = q + self.config.position_noise * z
        if self._res_col is not None:
            q = np.round(q / self._res_col) * self._res_col
        return q

    def reset(self, idx: NDArray[np.intp], q: Array, z: Array | None) -> None:
        """Start the arms ``idx`` at rest at ``q`` (n, k); ``z`` (n, k) position-noise normals or ``None``."""
        if not self.ideal:
            self._prev[:, idx] = self._position(q, z)

    def measure(self, idx: NDArray[np.intp] | slice, q: Array, qd: Array, z: Array | None) -> tuple[Array, Array]:
        """Measured position [rad] and velocity [rad/s] of the arms ``idx`` from their true (q, q̇) (n, k);
        ``z`` (normals_per_measure, k) or ``None``."""
        if self.ideal:
            return q, qd
        prev = self._prev[:, idx]
        if self._fast:
            assert self._res_col is not None
            q_m = np.round(q / self._res_col) * self._res_col
            qd_m = (q_m - prev) * (1.0 / self.dt)
            self._prev[:, idx] = q_m
            return q_m, qd_m
        n = self.n_dof
        cfg = self.config
        z_pos = z[:n] if (z is not None and cfg.position_noise > 0.0) else None
        q_m = self._position(q, z_pos)
        qd_m = (q_m - prev) / self.dt if self.difference else qd
        if cfg.velocity_noise > 0.0 and z is not None:
            qd_m = qd_m + cfg.velocity_noise * z[-n:]
        self._prev[:, idx] = q_m
        return q_m, qd_m

"""Joint references of the wire-digger tasks (:mod:`fuzzy_envs.envs.digger`): seed 001's harmonic
identification excitation and the periodic digging cycle through the soil."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.interpolate import CubicSpline

from fuzzy_envs.robots.wire_geometry import arm_plane_ik
from fuzzy_envs.tasks.references import SumOfSines

Array = NDArray[np.float64]
#: Centre configuration of the excitation references [rad] and the per-joint amplitude budget.
EXCITATION_CENTER = (0.0, 0.1, 0.6, 0.0)
EXCITATION_AMPLITUDE = (0.6, 0.25, 0.4, 0.7)


def harmonic_excitation(
    center: tuple[float, ...] = EXCITATION_CENTER, amplitude: tuple[float, ...] = EXCITATION_AMPLITUDE
) -> SumOfSines:
    """Seed 001's harmonic identification trajectory: per joint, three sines (weights 0.5, 0.3,
    0.2 of the amplitude budget [rad]) at fixed frequencies 0.2–1.4 Hz around ``center`` [rad],
    q_d(0) = centre. Amplitudes and frequencies keep the torques inside the actuator limits; the
    wires keep positive tension because the tension distribution lifts every wire to the pre-tension."""
    freq = ((0.20, 0.25, 0.30, 0.35), (0.45, 0.55, 0.65, 0.75), (0.9, 1.1, 1.25, 1.4))
    w = np.array([0.5, 0.3, 0.2])[:, None] * np.asarray(amplitude, float)
    return SumOfSines(tuple(center), tuple(tuple(float(v) for v in row) for row in w), freq, ((0.0,) * 4,) * 3)


#: Digging-cycle waypoints in the arm plane: (radial distance [m], height [m] — depth d is
#: substituted for ``None`` — scoop pitch [rad]) and the duration [s] of the move *to* each.
DIG_WAYPOINTS: tuple[tuple[str, float, float | None, float, float], ...] = (
    ("approach", 1.00, 0.05, 1.2, 2.0),
    ("penetrate", 0.97, None, 1.1, 2.0),
    ("drag", 0.75, None, 0.8, 4.0),
    ("lift", 0.88, 0.20, 0.1, 2.0),
    ("dump", 0.85, 0.33, 1.2, 1.0),
    ("return", 0.92, 0.28, 0.6, 1.0),
)
DIG_HOME = (0.92, 0.28, 0.6)


class DigCycle:
    """A periodic digging cycle (approach, penetrate, drag, lift, dump, return) of 12 s.

    The tip path is linear in the arm plane between the waypoints of :data:`DIG_WAYPOINTS`
    (smoothstep timing, rest at each waypoint), sampled every ``knot_dt`` [s], mapped to joints
    by closed-form IK and interpolated by a periodic cubic spline (C², analytic derivatives).
    ``depth`` [m] below the surface z = 0; ``azimuth`` q1 [rad].
    """

    n_dof = 4

    def __init__(self, depth: float = 0.05, azimuth: float = 0.0, knot_dt: float = 0.25) -> None:
        if not (isinstance(depth, int | float) and 0.0 <= depth <= 0.12):
            raise ValueError(f"depth must be a number in [0, 0.12] m, got {depth!r}")
        self.depth, self.azimuth = float(depth), float(azimuth)
        pts, times, self.phases = [DIG_HOME], [0.0], []
        t = 0.0
        for name, r, z, phi, dur in DIG_WAYPOINTS:
            start = np.asarray(pts[-1], float)
            goal = np.array([r, -self.depth if z is None else z, phi])
            n = round(dur / knot_dt)
            s = np.linspace(0.0, 1.0, n + 1)[1:]
            for sk in 3 * s**2 - 2 * s**3:
                pts.append(tuple(start + sk * (goal - start)))
            times.extend(t + dur * s)
            self.phases.append((name, t, t + dur))
            t += dur
        self.period = t
        knots = np.asarray(pts)
        q = arm_plane_ik(knots[:, 0], knots[:, 1], knots[:, 2], self.azimuth)
        q[-1] = q[0]
        self._spline = CubicSpline(np.asarray(times), q, bc_type="periodic", axis=0)
        self._d1, self._d2 = self._spline.derivative(1), self._spline.derivative(2)

    def __call__(self, t: float | Array) -> tuple[Array, Array, Array]:
        tm = np.mod(np.asarray(t, float), self.period)
        return self._spline(tm), self._d1(tm), self._d2(tm)

    def phase(self, t: float) -> str:
        """Name of the phase at time ``t`` [s]."""
        tm = float(np.mod(t, self.period))
        return next((name for name, a, b in self.phases if a <= tm < b), self.phases[-1][0])

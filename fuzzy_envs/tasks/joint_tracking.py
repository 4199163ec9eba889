"""Joint trajectory tracking (seeds 002, 003, 004): the papers' reference sets and default settings.

A :class:`TrackingSetting` holds what a paper fixes for one robot: control and physics periods,
the named references with their durations, the initial error and the metric start time.
``TRACKING_SETTINGS[robot]`` is the paper default that ``<Robot>Track-v0`` starts from.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from fuzzy_envs.tasks.references import (
    Cubic,
    ExpSinusoid,
    JointReference,
    ParabolicBlend,
    Ramp,
    Sinusoid,
    Step,
    StepsAndSines,
    SumOfSines,
)

#: A reference factory: given the env's generator (for random families), the reference.
ReferenceFactory = Callable[[np.random.Generator], JointReference]


@dataclass(frozen=True)
class TrajectoryChoice:
    factory: ReferenceFactory
    duration: float  # s
    random: bool = False  # drawn anew at every reset


@dataclass(frozen=True)
class TrackingSetting:
    """A paper's tracking setting for one robot (SI units: s, rad)."""

    robot: str
    paper: str  # the paper's number in shared/seeds (e.g. "002")
    control_dt: float
    physics_dt: float
    trajectories: dict[str, TrajectoryChoice]
    default_trajectory: str
    initial_error: tuple[float, ...]
    metric_t0: float  # s, start of the steady-state metrics window
    error_scale: float  # rad, σ in the reward's tracking term
    realism: str = "ideal"


@dataclass(frozen=True)
class FixedReference:
    """A reference factory that always gives the same (immutable) reference; picklable."""

    reference: JointReference

    def __call__(self, rng: np.random.Generator) -> JointReference:
        return self.reference


@dataclass(frozen=True)
class RandomSumOfSines:
    """The random reference family: a :class:`SumOfSines` drawn from ``rng`` per joint around
    ``center`` [rad] with amplitude ``amp`` [rad] and frequencies up to ``fmax`` [Hz]."""

    center: tuple[float, ...]
    amp: tuple[float, ...]
    fmax: float

    def __call__(self, rng: np.random.Generator) -> JointReference:
        return SumOfSines.sample(rng, np.asarray(self.center), np.asarray(self.amp), self.fmax)


@dataclass(frozen=True)
class RandomStepsAndSines:
    """A random family that also stands still: a :class:`StepsAndSines` whose kind is drawn uniformly from
    sines only, steps only (the target held between jumps, as the paper step) or both.

    The arm rests at ``center`` + U(±``step_amp``) [rad]; the targets jump at t = 0 and after holds of
    U(``hold``) [s] to ``center`` + U(±``step_amp``) per joint (``n_steps`` jumps, some past the episode's
    end); the sines are :class:`RandomSumOfSines`'s (``amp`` [rad], up to ``fmax`` [Hz]) around the start.
    Every episode makes the same draws whatever its kind (the kind zeroes the sines or the steps).
    """

    center: tuple[float, ...]
    amp: tuple[float, ...]
    fmax: float
    step_amp: tuple[float, ...]
    hold: tuple[float, float] = (0.2, 2.0)
    n_steps: int = 4

    def __call__(self, rng: np.random.Generator) -> JointReference:
        n, m = len(self.center), self.n_steps
        c, a = np.asarray(self.center), np.asarray(self.step_amp)
        start = c + a * rng.uniform(-1.0, 1.0, n)
        targets = c + a * rng.uniform(-1.0, 1.0, (m, n))
        times = np.concatenate([[0.0], np.cumsum(rng.uniform(*self.hold, m - 1))])
        sines = SumOfSines.sample(rng, start, np.asarray(self.amp), self.fmax)
        kind = int(rng.integers(3))  # 0: sines only, 1: steps only, 2: both
        sizes = np.diff(np.vstack([start, targets]), axis=0) * (kind != 0)
        if kind == 1:
            zero = tuple(tuple(0.0 for _ in row) for row in sines.amplitude)
            sines = SumOfSines(sines.center, zero, sines.frequency_hz, sines.phase)
        as_t = lambda x: tuple(tuple(float(v) for v in row) for row in x)  # noqa: E731
        return StepsAndSines(sines, tuple(float(t) for t in times), as_t(sizes))


def _random(center: tuple[float, float], amp: tuple[float, float], fmax: float) -> ReferenceFactory:
    return RandomSumOfSines(center, amp, fmax)


Q45 = math.pi / 4

TRACKING_SETTINGS: dict[str, TrackingSetting] = {
    "planar2": TrackingSetting(
        robot="planar2",
        paper="002",
        control_dt=1e-3,
        physics_dt=5e-4,
        trajectories={
            "parabolic_blend": TrajectoryChoice(
                FixedReference(ParabolicBlend((0.0, 0.0), (Q45, Q45), 3.42, 10.0)), 10.0
            ),
            "cubic": TrajectoryChoice(FixedReference(Cubic((0.0, 0.0), (Q45, Q45), 10.0)), 10.0),
            "sinusoid": TrajectoryChoice(FixedReference(Sinusoid((math.pi / 9, math.pi / 6), (0.05, 0.1))), 20.0),
            "random": TrajectoryChoice(_random((0.0, 0.0), (0.6, 0.6), 0.2), 10.0, random=True),
        },
        default_trajectory="parabolic_blend",
        initial_error=(math.radians(10.0), math.radians(-10.0)),
        metric_t0=2.0,
        error_scale=0.05,
    ),
    "direct_drive2": TrackingSetting(
        robot="direct_drive2",
        paper="004",
        control_dt=2.5e-3,
        physics_dt=5e-4,
        trajectories={
            "exp_sinusoid": TrajectoryChoice(
                FixedReference(ExpSinusoid(
                    b=(math.pi / 4, math.pi / 3), c=(math.pi / 9, 4 * math.pi / 9), d=(2.0, 1.8), omega=(7.5, 1.75)
                )),
                10.0,
            ),
            "random": TrajectoryChoice(_random((0.0, 0.0), (0.8, 0.8), 0.5), 10.0, random=True),
            # the paper reference's envelope (|q̇_d| to 2.9 / 3.8 rad/s, |q̈_d| to 22 / 12 rad/s², q_2 to 2.4 rad)
            # is outside "random"'s (|q̈_d| at most 4.3 / 5.0 rad/s² over 50 draws): a training family that covers
            # its speeds (q_2 to about 2.1 rad: a wider amplitude at 1.2 Hz would ask more than the 6 rad/s limit);
            # tests/test_references.py checks the envelopes
            "random_wide": TrajectoryChoice(_random((0.0, 0.8), (0.8, 0.8), 1.2), 10.0, random=True),
        },
        default_trajectory="exp_sinusoid",
        initial_error=(0.0, 0.0),
        metric_t0=0.0,
        error_scale=0.02,
        realism="paper",
    ),
    "scara": TrackingSetting(
        robot="scara",
        paper="003",
        control_dt=1e-3,
        physics_dt=5e-4,
        trajectories={
            "step": TrajectoryChoice(FixedReference(Step((0.5, 0.5))), 2.0),
            "ramp": TrajectoryChoice(FixedReference(Ramp((0.5, 0.5))), 2.0),
            "sinusoid": TrajectoryChoice(FixedReference(Sinusoid((0.5, 0.5), (0.5, 0.5))), 2.0),
            "random": TrajectoryChoice(_random((0.0, 0.0), (0.8, 0.8), 1.0), 2.0, random=True),
            # "random" never stands still; this family also holds targets after jumps (the paper step's case)
            "random_steps": TrajectoryChoice(
                RandomStepsAndSines((0.0, 0.0), (0.8, 0.8), 1.0, (0.6, 0.6)), 2.0, random=True
            ),
        },
        default_trajectory="step",
        initial_error=(0.0, 0.0),
        metric_t0=1.0,
        error_scale=0.05,
    ),
}

#: The CICESE arm's encoders (Kelly, Santibáñez & Loría 2005): 1 024 000 and 655 360 counts/rev.
ENCODER_RESOLUTION = {"direct_drive2": (2 * math.pi / 1_024_000, 2 * math.pi / 655_360)}
#: Friction beyond the seed's model in the "paper" plant: Stribeck static/Coulomb ratio.
PAPER_STRIBECK_RATIO = {"direct_drive2": 1.3}

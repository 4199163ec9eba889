"""What the benchmark runs: the conditions of every env and the sweep's tasks.

**Seeds are samples.** A CI over seeds only means something if the seeds give different episodes,
so every condition is one of two kinds (:func:`conditions` lists them with what they draw):

* *multi-seed*: each seed draws something from the env's seeded ``np_random``, and the row is the
  mean over the seeds' episodes with a 95 % bootstrap CI;
* *one episode*: a deterministic setting (the papers' exact references) is run once (seed 0) and
  reported as that value, without a CI — five copies of one episode are not five samples.

Conditions per env family (E = random initial-error bound, added per joint to the paper's start):

* tracking envs (``Planar2Track``, ``DirectDrive2Track``, ``ScaraTrack``): ``paper reference``
  (the paper's reference, start and plant: one episode — the setting the reproductions compare);
  then, each drawing the initial error e₀ = paper e₀ + U(−E, E) per joint and seed on top of its
  named factor: ``nominal``, ``payload … kg (unknown)`` (the paper's payload, unknown to the nominal
  model), ``plant ±20 %`` (link masses and inertias × U(0.8, 1.2) per seed), ``disturbance +
  noise`` (white torque disturbance and position noise, drawn per step), ``random references``
  (``trajectory="random"``: a sum-of-sines reference drawn per seed — references nobody tuned
  for); and where shipped RL models act at a coarser control period (10 ms), every one of these
  conditions again at that period (``"<condition> @10 ms"``: every policy acts every 10 ms there,
  so the RL rows are compared with everything else at the period they were trained at).
  E is the paper's initial-error size where the paper has one (seed 002: 10°, added to its
  (10°, −10°) start) and otherwise the env's own tracking-error scale σ (its reward's error
  normaliser: direct_drive2 0.02 rad, scara 0.05 rad), since seeds 003 and 004 start on the
  reference.
* reach envs (``*Reach``): ``paper reference`` (the seed's start → far target, one episode) and
  ``random targets`` (``target="random"``: FK of a random joint vector per seed).
* path envs (``*PathTrack``): ``paper reference`` (the seed's path, one episode) and ``random
  lines`` (``path="random_line"``: a straight line from the path's start to a random reachable
  point per seed, in the default path's duration).
* digger envs: ``WireDiggerTrack``: ``paper reference`` (seed 001's harmonic excitation, one
  episode) and ``random references`` (``trajectory="random"``: random excitation per seed);
  ``WireDiggerDig``: ``paper reference`` (the digging cycle in nominal loose regolith, one episode)
  and ``soil ±20 %`` (``soil_spread=0.2``: every soil parameter × U(0.8, 1.2) per seed).

``quick`` shortens the planar2, direct-drive and digger-tracking episodes to 4 s (SCARA's 2 s,
the kinematic tasks and the 12 s digging cycle run in full).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from fuzzybench.policies import RL_MODELS, PolicyEntry

#: env id → control period [s] the shipped RL models act at (from their listing)
RL_CONTROL_DT = {env: need["control_dt"] for _, _, envs, need in RL_MODELS.values() for env in envs
                 if "control_dt" in need}
#: env id → (payload of the "unknown payload" condition [kg], torque disturbance σ [N·m],
#: random initial-error bound E [rad]: seed 002's 10°; else the env's tracking-error scale σ)
TRACKING_ENVS = {
    "Planar2Track-v0": (0.205, 0.02, math.radians(10.0)),
    "DirectDrive2Track-v0": (0.5, 1.0, 0.02),
    "ScaraTrack-v0": (4.0, 1.0, 0.05),
}
KINEMATIC_REACH = ("Planar2Reach-v0", "Planar4Reach-v0", "Arm7Reach-v0")
KINEMATIC_PATH = ("Planar2PathTrack-v0", "Planar4PathTrack-v0", "Arm7PathTrack-v0")
PAPER_REFERENCE = "paper reference"


@dataclass(frozen=True)
class Setting:
    """One condition on one env: display name, env id, env kwargs and what each seed draws
    (``None``: nothing — a deterministic setting, run as one episode)."""

    name: str
    env_id: str
    env_kwargs: dict[str, Any]
    draws: str | None

    @property
    def multi_seed(self) -> bool:
        return self.draws is not None


@dataclass(frozen=True)
class Task:
    """One cell of the sweep: a policy (by name) on one env setting for a list of seeds."""

    policy: str
    condition: str
    env_id: str
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    seeds: tuple[int, ...] = (0,)


def _tracking_conditions(env_id: str, quick: bool) -> list[Setting]:
    payload, dist, e_max = TRACKING_ENVS[env_id]
    short = {"duration": 4.0} if quick and env_id != "ScaraTrack-v0" else {}
    e0 = {"random_initial_error": e_max, **short}
    drawn_e0 = f"initial error + U(±{e_max:.3g} rad)"
    out = [
        Setting(PAPER_REFERENCE, env_id, dict(short), None),
        Setting("nominal", env_id, dict(e0), drawn_e0),
        Setting(f"payload {payload} kg (unknown)", env_id, {"payload_kg": payload, **e0}, drawn_e0),
        Setting("plant ±20 %", env_id, {"plant_perturbation": 0.2, **e0},
                f"link masses, inertias × U(0.8, 1.2); {drawn_e0}"),
        Setting("disturbance + noise", env_id, {"torque_disturbance": dist, "sensor_noise": 1e-3, **e0},
                f"torque disturbance σ {dist} N·m and position noise σ 1e-3 rad per step; {drawn_e0}"),
        Setting("random references", env_id, {"trajectory": "random", **e0},
                f"sum-of-sines reference; {drawn_e0}"),
    ]
    if env_id in RL_CONTROL_DT:  # the shipped RL models act every 10 ms: every condition again at that rate
        out += at_control_period(out, RL_CONTROL_DT[env_id])
    return out


def at_control_period(settings: list[Setting], control_dt: float) -> list[Setting]:
    """Each setting again with the control period ``control_dt`` [s], named ``"<name> @<ms> ms"`` (what the
    tracking envs get where shipped RL models act at that period)."""
    return [Setting(f"{s.name} @{control_dt * 1e3:g} ms", s.env_id, {**s.env_kwargs, "control_dt": control_dt},
                    s.draws) for s in settings]


def conditions(env_ids: list[str], quick: bool) -> list[Setting]:
    """The conditions of every env (see the module docstring), each with what a seed draws."""
    out: list[Setting] = []
    for env_id in env_ids:
        if env_id in TRACKING_ENVS:
            out += _tracking_conditions(env_id, quick)
        elif env_id in KINEMATIC_REACH:
            out += [Setting(PAPER_REFERENCE, env_id, {}, None),
                    Setting("random targets", env_id, {"target": "random"}, "target FK(q), q ~ U(0.9·joint range)")]
        elif env_id in KINEMATIC_PATH:
            out += [Setting(PAPER_REFERENCE, env_id, {}, None),
                    Setting("random lines", env_id, {"path": "random_line"},
                            "line from the path's start to FK(q), q ~ U(0.9·joint range)")]
        elif env_id == "WireDiggerTrack-v0":
            short = {"duration": 4.0} if quick else {}
            out += [Setting(PAPER_REFERENCE, env_id, dict(short), None),
                    Setting("random references", env_id, {"trajectory": "random", **short},
                            "random excitation reference")]
        elif env_id == "WireDiggerDig-v0":
            out += [Setting(PAPER_REFERENCE, env_id, {}, None),
                    Setting("soil ±20 %", env_id, {"soil_spread": 0.2}, "every soil parameter × U(0.8, 1.2)")]
        else:  # an env this module does not know yet: run it once rather than fake a spread
            out.append(Setting(PAPER_REFERENCE, env_id, {}, None))
    return out


def plan(settings: list[Setting], policies: Mapping[str, PolicyEntry], seeds: tuple[int, ...]) -> list[Task]:
    """The sweep: every policy on every setting it applies to (its env ids — ``None``: the tracking
    and digger envs — and the env kwargs it needs), all ``seeds`` for a multi-seed setting, the first otherwise."""
    return [
        Task(name, s.name, s.env_id, s.env_kwargs, seeds if s.multi_seed else seeds[:1])
        for s in settings
        for name, entry in policies.items()
        if entry.applies_to(s.env_id) and all(s.env_kwargs.get(k) == v for k, v in entry.env_kwargs.items())
    ]

"""Identification data of the wire digger (seed 001, §2.1): collect, save as ``.npz`` (atomically), load, prepare.

The command line is ``python scripts/collect_id_data.py --out data/wire_digger_id.npz [--duration 20]
[--random-seeds 1 2 3] [--fit data/wire_digger_fuzzy_id.npz]``.

The arm follows the harmonic excitation and random multisine excitations of ``WireDiggerTrack-v0``
under the nominal-model controller (:class:`agents.fuzzy_id.controller.FuzzyModelBasedController`
with the analytic model, PD + robust feedback). Recorded per control period: the measured joint
positions (the env's encoder-quantised ``q``) and the five actuator torques actually applied
(the seed's "measured current × torque constant × gear ratio × efficiency"). Velocities and
accelerations are *not* recorded: like the seed, the identification computes them from the
positions (:func:`prepare`: Butterworth 35 Hz + central differences per segment).
"""

from __future__ import annotations

import json
import os
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

import fuzzy_envs  # noqa: F401  (registers the envs)
from agents.fuzzy_id import prepare_identification_data
from agents.fuzzy_id.controller import FuzzyModelBasedController
from fuzzy_envs.io import atomic_path

Array = NDArray[np.float64]
FORMAT = "fuzzy_envs.wire_digger_id_data/1"


@dataclass(frozen=True)
class CollectArgs:
    """Options.

    Attributes:
        out: output ``.npz`` path.
        duration: seconds of each excitation segment [s].
        harmonic: include the harmonic excitation segment.
        random_seeds: seeds of the random multisine segments (one segment each).
        torque_noise: σ of Gaussian noise on the recorded torques, relative to each actuator's limit.
        seed: seed of that noise.
    """

    out: Path = Path("data/wire_digger_id.npz")
    duration: float = 20.0
    harmonic: bool = True
    random_seeds: tuple[int, ...] = (1, 2, 3)
    torque_noise: float = 0.0
    seed: int = 0
    env_kwargs: dict[str, Any] = field(default_factory=dict)


def run_segment(trajectory: str, seed: int, duration: float, **env_kwargs: Any) -> dict[str, Array]:
    """One excitation run: measured q ``(N, 4)`` [rad], applied actuator torques ``(N, 5)`` [N·m],
    true q, reference, tensions, |feedback part| of each input ``feedback_abs`` ``(N, 5)`` [N·m]
    (the applied input minus the nominal model's part); ``dt`` [s] and the actuator limits
    ``u_high`` [N·m]."""
    env = gym.make("WireDiggerTrack-v0", trajectory=trajectory, duration=duration, **env_kwargs)
    try:
        ctrl = FuzzyModelBasedController.from_env(env, model="nominal")
        obs, _ = env.reset(seed=seed)
        ctrl.reset()
        lay = env.unwrapped.obs_layout
        rec: dict[str, list[Array]] = {"q": [], "tau": [], "q_true": [], "q_ref": [], "tension": []}
        rec["feedback_abs"] = []
        while True:
            rec["q"].append(obs[lay["q"]].astype(float))  # the sample the controller saw
            before = ctrl.abs_feedback.copy()
            action, _ = ctrl.predict(obs)
            rec["feedback_abs"].append(ctrl.abs_feedback - before)  # |u − u_model| of this step
            obs, _, term, trunc, info = env.step(action)
            if "failure" in info:
                raise RuntimeError(f"excitation {trajectory}/{seed} failed: {info['failure']}")
            rec["tau"].append(info["applied_input"])
            rec["q_true"].append(info["q"])
            rec["q_ref"].append(info["q_ref"])
            rec["tension"].append(info["tension"])
            if term or trunc:
                break
        return {k: np.asarray(v, float) for k, v in rec.items()} | {
            "dt": np.float64(env.unwrapped.control_dt),
            "u_high": np.asarray(env.action_space.high, float),
        }
    finally:
        env.close()


def collect(args: CollectArgs) -> dict[str, Array]:
    """All segments concatenated; ``segment`` holds each sample's segment index."""
    plan = ([("harmonic", 0)] if args.harmonic else []) + [("random", s) for s in args.random_seeds]
    if not plan:
        raise ValueError("nothing to collect: enable harmonic or give random_seeds")
    parts = [run_segment(traj, seed, args.duration, **args.env_kwargs) for traj, seed in plan]
    data = {k: np.concatenate([p[k] for p in parts]) for k in ("q", "tau", "q_true", "q_ref", "tension")}
    data["segment"] = np.concatenate([np.full(len(p["q"]), i) for i, p in enumerate(parts)])
    data["dt"] = parts[0]["dt"]
    if args.torque_noise > 0:
        rng = np.random.default_rng(args.seed)
        limit = parts[0]["u_high"]
        data["tau"] = data["tau"] + rng.normal(0, args.torque_noise, data["tau"].shape) * limit
    meta = {"format": FORMAT, "plan": plan} | {k: str(v) for k, v in asdict(args).items()}
    data["meta"] = np.asarray(json.dumps(meta))
    return data


def save_npz_atomic(path: Path, data: dict[str, Array]) -> Path:
    """Write ``data`` to ``path`` through a temporary file, fsync and rename (never half-written)."""
    path = Path(path)
    with atomic_path(path, suffix=".npz") as tmp, open(tmp, "wb") as fh:
        np.savez_compressed(fh, **data)
        fh.flush()
        os.fsync(fh.fileno())
    return path


def load(path: Path) -> dict[str, Array]:
    """Read a file written by :func:`save_npz_atomic`; refuses other formats."""
    with np.load(path, allow_pickle=False) as z:
        data = {k: z[k] for k in z.files}
    meta = json.loads(str(data.get("meta", "{}")))
    if meta.get("format") != FORMAT:
        raise ValueError(f"{path}: not a wire-digger ID-data file (format {meta.get('format')!r}; need {FORMAT})")
    return data


def prepare_segment(q: Array, tau: Array, dt: float, trim: int = 100) -> tuple[Array, Array, Array, Array]:
    """One segment filtered (35 Hz, zero phase) and differenced, minus ``trim`` samples at each end:
    the zero-phase filter's start/end transients corrupt q̈ there (the runs start in motion)."""
    prep = prepare_identification_data(q, tau, dt)
    keep = slice(trim, prep.q.shape[0] - trim)
    if keep.stop - keep.start < 10:
        raise ValueError(f"segment of {q.shape[0]} samples is too short for trim={trim}")
    return prep.q[keep], prep.qd[keep], prep.qdd[keep], prep.tau[keep]


def prepare(data: dict[str, Array], trim: int = 100) -> tuple[Array, Array, Array, Array]:
    """(q, q̇, q̈, τ) ready for :meth:`FuzzyInverseDynamics.fit`: each segment filtered and
    differenced on its own (a filter across a segment boundary would invent motion), see
    :func:`prepare_segment`."""
    out: list[tuple[Array, ...]] = []
    for s in np.unique(data["segment"]):
        m = data["segment"] == s
        out.append(prepare_segment(data["q"][m], data["tau"][m], float(data["dt"]), trim))
    q, qd, qdd, tau = (np.concatenate([o[i] for o in out]) for i in range(4))
    return q, qd, qdd, tau


def fit(data: dict[str, Array]) -> Any:
    """A :class:`agents.fuzzy_id.FuzzyInverseDynamics` fitted to ``data`` (segments prepared by :func:`prepare`)."""
    from agents.fuzzy_id import FuzzyInverseDynamics

    return FuzzyInverseDynamics.fit(*prepare(data))


def validation_references() -> dict[str, Any]:
    """The validation trajectories of seed 001's kind (§2.3, Fig. 6: "a different set of
    trajectories", "sinusoidal and periodic"), not used for identification.

    ``sinusoidal``: per joint two sines at frequencies that the harmonic excitation does not use
    (0.3–0.6 Hz and 0.8–1.2 Hz, phases 0.5–2 rad). ``periodic``: a 0.25 Hz fundamental with its
    2nd and 3rd harmonics. Both are centred like the excitation with 70 % / 65 % of its amplitude
    budget, so that they stay mostly inside the identified range (the report states the share of
    samples outside it).
    """
    from fuzzy_envs.tasks.digger_references import EXCITATION_AMPLITUDE, EXCITATION_CENTER, SumOfSines

    amp = np.asarray(EXCITATION_AMPLITUDE, float)

    def rows(*fractions: float) -> tuple[tuple[float, ...], ...]:
        return tuple(tuple(float(v) for v in f * amp) for f in fractions)

    return {
        "sinusoidal": SumOfSines(
            tuple(EXCITATION_CENTER),
            rows(0.5, 0.2),
            ((0.3, 0.4, 0.5, 0.6), (0.8, 1.0, 1.2, 0.9)),
            ((0.0,) * 4, (0.5, 1.0, 1.5, 2.0)),
        ),
        "periodic": SumOfSines(
            tuple(EXCITATION_CENTER),
            rows(0.35, 0.2, 0.1),
            ((0.25,) * 4, (0.5,) * 4, (0.75,) * 4),
            ((0.0,) * 4, (1.0, 2.0, 0.5, 1.5), (2.0, 0.3, 1.2, 0.7)),
        ),
    }

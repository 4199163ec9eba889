"""The gymnasium env class of ``WireDiggerTrack-v0`` and ``WireDiggerDig-v0``: :class:`WireDiggerEnv`
(registered by :mod:`fuzzy_envs.registration`; references in :mod:`fuzzy_envs.tasks.digger_references`)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from fuzzy_envs import validation as check
from fuzzy_envs.envs.base import MAX_SENSOR_NOISE, ArmEnv
from fuzzy_envs.robots.dynamics import FrictionModel
from fuzzy_envs.robots.wire_digger import (
    SCOOP_CAPACITY_M3,
    WireDiggerKinematics,
    WireDiggerModel,
    wire_digger_spec,
)
from fuzzy_envs.tasks.digger_references import (
    EXCITATION_AMPLITUDE,
    EXCITATION_CENTER,
    DigCycle,
    harmonic_excitation,
)
from fuzzy_envs.tasks.references import JointReference, SumOfSines
from fuzzy_envs.tasks.sensing import VELOCITY_ESTIMATES, JointSensor, SensorConfig
from fuzzy_envs.tasks.soil import SoilParams, collected_soil_mass, soil_force

Array = NDArray[np.float64]
TASKS = {"track": "WireDiggerTrack-v0", "dig": "WireDiggerDig-v0"}
#: Encoders: joints 1, 2 — 2048-count motor encoders behind 536:1 gears; passive q4, q5 — 16-bit
#: absolute encoders on the joints [rad/count].
ENCODER_RESOLUTION = (
    2 * math.pi / (2048 * 536),
    2 * math.pi / (2048 * 536),
    2 * math.pi / 2**16,
    2 * math.pi / 2**16,
)
TOOL_WIDTH = 0.08  # m, scoop width


class WireDiggerEnv(ArmEnv):
    """The seed-001 wire-actuated 4-DOF digging arm: joint tracking in free space or digging.

    **Description.** Joints q1 (azimuth), q2 (shoulder) are driven by geared motors; the passive
    elbow q4 and scoop joint q5 by three pull-only wires (τ = −J_wᵀ T, T ≥ 0). ``task="track"``
    follows harmonic or random excitation references (the seed's identification trajectories);
    ``task="dig"`` follows digging cycles through soil whose resistive force (FEE-type,
    :func:`fuzzy_envs.tasks.soil.soil_force`) acts on the scoop tip below z = 0 as joint torques
    J_tipᵀ F, and the swept soil fills the scoop (a growing payload at the scoop centre, capped at
    0.5 L, emptied in the dump phase).

    **Action space.** ``Box(low, high, (5,), float32)``: the five actuator output torques
    u = (τ_1, τ_2 [N·m, ±40.64], τ_w1, τ_w2 [drum N·m, 0 … 1.49], τ_w3 [0 … 4.79]) — the seed's
    τ_i = N η K_T i_m of current-controlled drives. A wire tension is
    T = max(0, (τ_w − f_drum(ω))/r): never negative; ``info["slack"]`` flags T = 0.

    **Observation space.** Flat ``Box`` (float32), layout ``env.unwrapped.obs_layout``:
    ``q`` (4, measured: encoder-quantised), ``qd`` (4), ``q_ref``, ``qd_ref``, ``qdd_ref`` (4 each);
    for ``dig`` also ``tip`` (3, tip position [m]) and ``soil_mass`` (1, scoop contents [kg]).

    **Reward.** −Σ(e_i/0.02 rad)² − 0.01·mean((u/u_max)²) (+ 10·Δm_collected [kg] when digging);
    terms in ``info["reward_terms"]``. ``info`` also holds tensions, peak tensions, ∫u² dt, depth,
    soil force, collected and delivered mass.

    **Start.** On q_ref(0) + ``initial_error`` with q̇ = q̇_ref(0) (digging: at rest).
    **End.** ``TimeLimit`` after ``duration`` (track: 20 s; dig: ``n_cycles`` × 12 s); termination
    only on a physics failure.

    **Arguments.** ``task`` ("track"/"dig"), ``trajectory`` ("harmonic"/"random" or a
    JointReference; dig: the cycle), ``soil`` (preset name or SoilParams), ``soil_spread`` (relative
    perturbation per reset), ``depth`` [m], ``azimuth`` [rad], ``n_cycles``, ``payload_kg`` [kg] (soil
    in the scoop from the start, unknown to the nominal model), ``control_dt`` (1 ms), ``physics_dt``
    (track 1 ms; dig 0.5 ms: the soil's viscous term is integrated explicitly), ``duration`` [s], ``initial_error``
    [rad], ``encoder_resolution`` [rad/count] (None: exact), ``velocity_estimate`` ("true"/
    "difference"), ``sensor_noise`` [rad], ``min_tension`` (reported pre-tension [N]),
    ``render_mode``. **Version history.** v0: initial release.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 30}  # noqa: RUF012 - gymnasium API

    def __init__(
        self,
        task: str = "track",
        trajectory: str | JointReference | None = None,
        soil: str | SoilParams = "loose_regolith",
        soil_spread: float = 0.0,
        depth: float = 0.05,
        azimuth: float = 0.0,
        n_cycles: int = 1,
        payload_kg: float = 0.0,
        control_dt: float = 1e-3,
        physics_dt: float | None = None,
        duration: float | None = None,
        initial_error: Sequence[float] | float = 0.0,
        encoder_resolution: Sequence[float] | float | None = ENCODER_RESOLUTION,
        velocity_estimate: str = "true",
        sensor_noise: float = 0.0,
        min_tension: float = 10.0,
        render_mode: str | None = None,
    ) -> None:
        if task not in TASKS:
            raise ValueError(f"task must be one of {sorted(TASKS)}, got {task!r}")
        self.task, self.robot_name, self.n_dof = task, "wire_digger", 4
        self.payload_kg = check.positive("payload_kg", payload_kg, allow_zero=True, unit="kg")
        self.base_spec = wire_digger_spec()
        self.kin = WireDiggerKinematics(self.base_spec)
        self.wires = self.kin.wires
        self.drum_radius = np.array([w.drum_radius for w in self.wires])
        self._drum_b = np.array([w.viscous for w in self.wires])
        self._drum_fc = np.array([w.coulomb for w in self.wires])
        self._drum_eps = np.array([w.smoothing for w in self.wires])
        # --- task --------------------------------------------------------------------------------
        if not isinstance(n_cycles, int) or isinstance(n_cycles, bool) or n_cycles < 1:
            raise ValueError(f"n_cycles must be an int >= 1, got {n_cycles!r}")
        self.random_reference = False
        if task == "dig":
            if trajectory not in (None, "dig"):
                raise ValueError(f"trajectory for task 'dig' must be None or 'dig', got {trajectory!r}")
            self.reference: Any = DigCycle(
                check.positive("depth", depth, allow_zero=True, unit="m"),
                check.real_number("azimuth", azimuth, -math.pi / 2, unit="rad"),
            )
            default_duration = n_cycles * self.reference.period
        elif trajectory in (None, "harmonic"):
            self.reference, default_duration = harmonic_excitation(), 20.0
        elif trajectory == "random":
            self.random_reference, default_duration = True, 20.0
            self.reference = harmonic_excitation()
        elif callable(trajectory) and getattr(trajectory, "n_dof", None) == 4:
            self.reference, default_duration = trajectory, 20.0
        else:
            raise ValueError(
                f"trajectory must be 'harmonic', 'random' or a JointReference (n_dof=4), got {trajectory!r}"
            )
        self.trajectory_name = trajectory if isinstance(trajectory, str) else ("dig" if task == "dig" else "harmonic")
        if isinstance(soil, str):
            soil = SoilParams.preset(soil)
        if not isinstance(soil, SoilParams):
            raise ValueError(f"soil must be one of {list(SoilParams.PRESETS)} or a SoilParams, got {soil!r}")
        self.soil_nominal = self.soil = soil
        self.soil_spread = check.positive("soil_spread", soil_spread, allow_zero=True)
        # --- timing ------------------------------------------------------------------------------

        default_physics = 5e-4 if task == "dig" else 1e-3
        self._init_timing(control_dt, default_physics if physics_dt is None else physics_dt)
        self._init_episode(check.positive("duration", default_duration if duration is None else duration, unit="s"))
        self.metric_t0 = 0.0
        self.initial_error = self.check_initial_error(initial_error)
        check.choice("velocity_estimate", velocity_estimate, VELOCITY_ESTIMATES)
        res = None
        if encoder_resolution is not None:
            res = tuple(check.per_joint("encoder_resolution", encoder_resolution, 4, 0.0, lo_open=True).tolist())
        noise = check.positive("sensor_noise", sensor_noise, allow_zero=True, hi=MAX_SENSOR_NOISE, unit="rad")
        self.sensor_config = SensorConfig(res, velocity_estimate, noise, 0.0)
        self.min_tension = check.positive("min_tension", min_tension, allow_zero=True, unit="N")
        self._init_render_mode(render_mode)
        # --- spaces --------------------------------------------------------------------------------
        j_lim = np.array([j.actuator.input_limit for j in self.base_spec.joints[:2]])
        w_lim = np.array([w.torque_limit for w in self.wires])
        self._u_low = np.concatenate([-j_lim, np.zeros(3)])
        self._u_high = np.concatenate([j_lim, w_lim])
        self.action_space = spaces.Box(
            self._u_low.astype(np.float32), self._u_high.astype(np.float32), dtype=np.float32
        )
        sizes = [("q", 4), ("qd", 4), ("q_ref", 4), ("qd_ref", 4), ("qdd_ref", 4)]
        if task == "dig":
            sizes += [("tip", 3), ("soil_mass", 1)]
        self.observation_space = self._publish_layout(sizes)
        start = self.observation_space.shape[0]
        self.action_names = ("joint1", "joint2", "wire1", "wire2", "wire3")
        # --- plant ---------------------------------------------------------------------------------
        self.plant_spec = wire_digger_spec(self.payload_kg)
        self._init_simulation(self.base_spec.gravity)
        self.sim.load_robot(self.plant_spec)
        scoop = self.plant_spec.links[3].inertial
        self._scoop_mass, self._scoop_inertia = scoop.mass, list(np.diag(scoop.tensor))
        if np.any(scoop.tensor != np.diag(np.diag(scoop.tensor))):
            raise ValueError("the scoop's inertia must be diagonal in its COM frame")
        self._friction = FrictionModel(tuple(j.friction for j in self.plant_spec.joints))
        self._vel_limit = 10.0 * np.array([j.velocity_limit for j in self.plant_spec.joints])
        self._sensor = JointSensor(self.sensor_config, 4, self.control_dt)
        self.t, self._q, self._qd = 0.0, np.zeros(4), np.zeros(4)
        self._obs = np.zeros(start, dtype=np.float32)
        self._reset_stats()

    # --- models ------------------------------------------------------------------------------------
    def nominal_model(self, include_payload: bool = False, include_friction: bool = True) -> WireDiggerModel:
        """The analytic :class:`WireDiggerModel` (joint DynamicsModel + wire Jacobian) without the
        payload (unless ``include_payload``), without drum friction and without the soil."""
        spec = self.plant_spec if include_payload else self.base_spec
        return WireDiggerModel(spec, include_friction=include_friction, t_min=self.min_tension)

    def _reset_stats(self) -> None:
        self.soil_mass = 0.0
        self.delivered_mass = 0.0
        self.peak_tension = np.zeros(3)
        self.effort = np.zeros(5)
        self.max_depth = 0.0

    # --- gymnasium API -----------------------------------------------------------------------------
    def reset(
        self, *, seed: int | None = None, options: Mapping[str, Any] | None = None
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        options = self._begin_reset(seed, options, ("initial_error",))
        err = options.get("initial_error", self.initial_error)
        rng = self.np_random
        if self.random_reference:
            self.reference = SumOfSines.sample(
                rng, np.asarray(EXCITATION_CENTER), np.asarray(EXCITATION_AMPLITUDE), 1.4, n_terms=4
            )
        self.soil = self.soil_nominal.sample(rng, self.soil_spread) if self.soil_spread > 0 else self.soil_nominal
        self._reset_stats()
        self._set_soil_payload(0.0)
        q_ref, qd_ref, _ = self.reference(0.0)
        # start on the reference's velocity too: the excitation sines do not start at rest
        self._q, self._qd = q_ref + err, np.asarray(qd_ref, float).copy()
        self.sim.reset_state(self._q, self._qd)
        self.t = 0.0
        self._tip = self.kin.tip_position(self._q)
        self._sensor.reset(self._q, rng)
        self._ready = True
        self._last_obs = self._observe()
        return self._last_obs.copy(), {"t": 0.0, "q_ref": q_ref, "error": q_ref - self._q}

    def _set_soil_payload(self, mass: float) -> None:
        if abs(mass - self.soil_mass) > 1e-3 or mass == 0.0:
            # the soil sits at the scoop's COM: the mass changes, the inertia about the COM does not.
            # (PyBullet resets the local inertia when only the mass is given, so pass it again.)
            self.sim.set_link_mass(3, self._scoop_mass + mass, self._scoop_inertia)
        self.soil_mass = mass

    def _observe(self) -> NDArray[np.float32]:
        q_m, qd_m = self._sensor.measure(self._q, self._qd, self.np_random)
        q_ref, qd_ref, qdd_ref = self.reference(self.t)
        self._ref = np.asarray(q_ref, float)
        obs = self._obs
        obs[0:4], obs[4:8], obs[8:12], obs[12:16], obs[16:20] = q_m, qd_m, q_ref, qd_ref, qdd_ref
        if self.task == "dig":
            obs[20:23], obs[23] = self._tip, self.soil_mass
        return obs

    def _tensions(self, wire_jac: Array, qd: Array, drum: Array) -> Array:
        omega = -(wire_jac @ qd) / self.drum_radius  # reel-in speed of each drum [rad/s]
        loss = self._drum_b * omega + self._drum_fc * np.tanh(omega / self._drum_eps)
        return np.fmax((drum - loss) / self.drum_radius, 0.0)

    def _soil_force(self, tip: Array, tip_jac: Array, qd: Array) -> Array:
        if tip[2] >= 0.0:
            return np.zeros(3)
        v = tip_jac @ qd
        force = soil_force(tip, v, self.soil, 0.0, tool_width=TOOL_WIDTH)
        speed = float(np.linalg.norm(v))
        if speed > 0.0:
            # explicit-integration guard: within one physics step the resistive force may at most
            # halve the tip speed (effective tip mass along v̂ from the plant's mass matrix)
            vhat = v / speed
            jv = vhat @ tip_jac
            m_eff = 1.0 / float(jv @ np.linalg.solve(self.sim.mass_matrix(self._q), jv))
            cap = 0.5 * m_eff * speed / self.physics_dt
            mag = float(np.linalg.norm(force))
            if mag > cap:
                force = force * (cap / mag)
        return force

    def step(self, action: Any) -> tuple[NDArray[np.float32], float, bool, bool, dict[str, Any]]:
        self._check_ready()
        u = np.asarray(action, dtype=float).reshape(-1)
        if u.shape != (5,):
            raise ValueError(f"action must have shape (5,), got {np.shape(action)}")
        if not np.isfinite(u).all():
            raise ValueError(f"action must be finite, got {u.tolist()} (allowed: {self._u_low} .. {self._u_high})")
        applied = np.minimum(np.maximum(u, self._u_low), self._u_high)
        saturated = applied >= self._u_high * (1 - 1e-6)
        saturated[:2] |= applied[:2] <= self._u_low[:2] * (1 - 1e-6)
        q, qd = self._q, self._qd
        for _ in range(self.n_substeps):
            _, wire_jac, tip, tip_jac = self.kin.full_state(q)
            tension = self._tensions(wire_jac, qd, applied[2:])
            drive = -wire_jac.T @ tension
            drive[:2] += applied[:2]
            force = self._soil_force(tip, tip_jac, qd) if self.task == "dig" else np.zeros(3)
            self.sim.step(drive - self._friction(qd) + tip_jac.T @ force)
            q, qd = self.sim.joint_state()
            self._q, self._qd = q, qd
        self.t += self.control_dt
        if not (np.isfinite(q).all() and np.isfinite(qd).all()) or (np.abs(qd) > self._vel_limit).any():
            info = {
                "t": self.t,
                "failure": f"non-finite or runaway joint state q={q.tolist()}, qd={qd.tolist()}",
                "applied_input": applied,
                "saturated": saturated,
            }
            return self._last_obs.copy(), -1e3, True, False, info
        tip = self.kin.tip_position(q)
        depth = max(0.0, -float(tip[2]))
        gained = 0.0
        if self.task == "dig":
            if depth > 0.0:
                cap = self.soil.bulk_density * SCOOP_CAPACITY_M3
                swept = collected_soil_mass(np.stack([self._tip, tip]), self.soil, TOOL_WIDTH)
                gained = min(swept, cap - self.soil_mass)
                self._set_soil_payload(self.soil_mass + gained)
            if self.reference.phase(self.t) == "dump" and self.soil_mass > 0.0:
                self.delivered_mass += self.soil_mass
                self._set_soil_payload(0.0)
        self._tip = tip
        self.max_depth = max(self.max_depth, depth)
        self.peak_tension = np.fmax(self.peak_tension, tension)
        self.effort += applied**2 * self.control_dt
        obs = self._observe()
        self._last_obs = obs
        err = self._ref - q
        r_track = -float(np.sum((err / 0.02) ** 2))
        r_effort = -0.01 * float(np.mean((applied / self._u_high) ** 2))
        r_dig = 10.0 * gained
        info = {
            "t": self.t,
            "q": q,
            "q_ref": self._ref,
            "error": err,
            "action": u,
            "applied_input": applied,
            "saturated": saturated,
            "joint_torque": drive,
            "tension": tension,
            "slack": tension <= 0.0,
            "peak_tension": self.peak_tension.copy(),
            "effort": self.effort.copy(),
            "reward_terms": {"tracking": r_track, "effort": r_effort, "dig": r_dig},
        }
        if self.task == "dig":
            info.update(
                tip=tip,
                depth=depth,
                max_depth=self.max_depth,
                soil_force=force,
                collected_mass=self.soil_mass,
                delivered_mass=self.delivered_mass,
                phase=self.reference.phase(self.t),
            )
        return obs.copy(), r_track + r_effort + r_dig, False, False, info

    def render(self) -> NDArray[np.uint8] | None:
        if self.render_mode != "rgb_array":
            return None
        return self.sim.render(target=(0.5, 0.0, 0.2), distance=2.0, yaw=0.0, pitch=-5.0)

"""``RobotTaskEnv``: one robot + one joint-tracking task + one PyBullet simulation, as a gymnasium env."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from fuzzy_envs import validation as check
from fuzzy_envs.envs.base import MAX_INITIAL_ERROR, MAX_SENSOR_NOISE, ArmEnv
from fuzzy_envs.robots import ROBOTS, analytic_model
from fuzzy_envs.robots.dynamics import FrictionModel
from fuzzy_envs.robots.spec import Friction, RobotSpec
from fuzzy_envs.tasks.joint_tracking import (
    ENCODER_RESOLUTION,
    PAPER_STRIBECK_RATIO,
    TRACKING_SETTINGS,
    FixedReference,
    TrackingSetting,
)
from fuzzy_envs.tasks.references import JointReference
from fuzzy_envs.tasks.sensing import VELOCITY_ESTIMATES, JointSensor, SensorConfig

Array = NDArray[np.float64]
REALISM = ("ideal", "paper")


class RobotTaskEnv(ArmEnv):
    """Joint trajectory tracking with a torque- or voltage-driven arm in PyBullet.

    **Description.** The arm starts at rest with an initial error from the reference and must
    follow q_d(t) (analytic position, velocity, acceleration). Robots and papers: ``planar2``
    (seed 002, voltage), ``direct_drive2`` (seed 004, torque), ``scara`` (seed 003, torque).

    **Action space.** ``Box(-u_max, u_max, (n,), float32)`` in the actuator's physical unit:
    volts for DC-motor joints (planar2: ±10 V), N·m for direct-drive/torque-mode joints
    (direct_drive2: ±150/±15 N·m; scara: ±150/±60 N·m). Out-of-range actions are clipped to the
    bounds; ``info["saturated"]`` flags inputs at their limit; a NaN/inf action or a wrong shape raises.

    **Observation space.** ``Box(-inf, inf, (5n + n·K,), float32)``; the layout is published as
    ``env.unwrapped.obs_layout`` (ordered name → slice):

    ============  ======  =============================================
    name          size    meaning
    ============  ======  =============================================
    ``q``         n       measured joint positions [rad]
    ``qd``        n       measured (or estimated) joint velocities [rad/s]
    ``q_ref``     n       reference position q_d(t) [rad]
    ``qd_ref``    n       reference velocity [rad/s]
    ``qdd_ref``   n       reference acceleration [rad/s²]
    ``lookahead`` n·K     q_d(t + k·Δt), k = 1..K, joint-major per k [rad] (only if K > 0)
    ============  ======  =============================================

    **Reward.** r = −Σ_i (e_i/σ)² − w_u·mean_i (u_i/u_max,i)², e = q_d − q (true positions),
    σ = the setting's error scale (0.05 rad planar2/scara, 0.02 rad direct_drive2), w_u = 0.01.
    The two terms are in ``info["reward_terms"]``.

    **Starting state.** q(0) = q_d(0) + ``initial_error`` (seed 002: (10°, −10°)), q̇(0) = 0; for a
    step reference q(0) = the pre-step position (0) + ``initial_error``.

    **Episode end.** Truncation after ``duration`` by gymnasium's ``TimeLimit`` (added at
    registration). Termination only on a physics failure (non-finite state or a joint velocity
    beyond 10× its limit): the last finite observation is returned and ``info["failure"]`` says why.

    **Arguments** (all keyword; an unknown name raises ``TypeError`` listing the allowed ones):
    ``robot`` (id), ``trajectory`` (a name of the robot's setting — e.g. ``"parabolic_blend"``,
    ``"cubic"``, ``"sinusoid"``, ``"random"`` — or a :class:`JointReference`), ``payload_kg`` [kg]
    (point mass at the tool, unknown to :meth:`nominal_model` unless asked), ``control_dt`` [s]
    (action period; a multiple of ``physics_dt``), ``physics_dt`` [s], ``duration`` [s],
    ``initial_error`` [rad], ``random_initial_error`` [rad] (uniform ± added at reset),
    ``reference_lookahead`` (K), ``torque_disturbance`` σ [N·m] (white, per control step),
    ``sensor_noise`` σ [rad] on positions (velocity noise σ/Δt·0.1 when velocities are true),
    ``plant_perturbation`` p (link masses and inertias scaled by U[1−p, 1+p] at each reset),
    ``realism`` (``"ideal"`` or ``"paper"``: quantised encoders, differenced velocity and Stribeck
    friction where the paper's arm has them), ``encoder_resolution`` [rad/count],
    ``velocity_estimate`` (``"true"``/``"difference"``), ``stribeck_ratio`` (f_s/f_c of the plant),
    ``render_mode``.

    **Public attributes** (what controllers and scripts may read): ``obs_layout``, ``control_dt``
    [s], ``physics_dt`` [s], ``n_dof``, ``robot_name``, ``base_spec`` (the robot's RobotSpec without
    payload or perturbation), ``plant_spec`` (this episode's plant), ``nominal_model()``,
    ``metric_t0`` [s], ``action_unit``, ``max_episode_steps``, ``reference`` (this episode's q_d(t)),
    ``reference_factory`` (rng → reference) and ``random_reference`` (drawn anew each reset),
    ``plant_for(scale)`` (the plant spec for link scales ``scale``), ``check_initial_error(value)``
    (what the batched envs of :mod:`fuzzy_envs.vector` reuse, so both draw and check alike).
    ``reset(options={"initial_error": [...]})`` overrides the initial error for one episode.
    ``physics_dt`` is refused if the explicit integration of the joint damping would diverge, or if a
    control step would need more than 10 000 physics steps. Bounds: ``initial_error`` and
    ``random_initial_error`` at most π rad per joint, ``sensor_noise`` at most 1 rad,
    ``plant_perturbation`` in [0, 1); numbers may be Python or numpy scalars; a bad value raises
    ``ValueError`` naming it and what is allowed.

    **Copies.** ``copy.deepcopy`` and ``pickle`` give an independent env with its own PyBullet client
    that continues identically (state, RNG); ``gym.make(env.spec)`` rebuilds the same env.

    **Version history.** v0: initial release.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 30}  # noqa: RUF012 - gymnasium API

    def __init__(
        self,
        robot: str = "planar2",
        trajectory: str | JointReference | None = None,
        payload_kg: float = 0.0,
        control_dt: float | None = None,
        physics_dt: float | None = None,
        duration: float | None = None,
        initial_error: Sequence[float] | float | None = None,
        random_initial_error: float = 0.0,
        reference_lookahead: int = 0,
        torque_disturbance: float | Sequence[float] = 0.0,
        sensor_noise: float = 0.0,
        plant_perturbation: float = 0.0,
        realism: str | None = None,
        encoder_resolution: Sequence[float] | float | None = None,
        velocity_estimate: str | None = None,
        stribeck_ratio: float | None = None,
        render_mode: str | None = None,
    ) -> None:
        if robot not in TRACKING_SETTINGS:
            raise ValueError(f"unknown robot {robot!r}; allowed: {sorted(TRACKING_SETTINGS)}")
        setting: TrackingSetting = TRACKING_SETTINGS[robot]
        self.setting = setting
        self.robot_name = robot
        self.base_spec: RobotSpec = ROBOTS[robot]()
        n = self.base_spec.n_dof
        self.n_dof = n

        # --- the task ---------------------------------------------------------------------------
        trajectory = setting.default_trajectory if trajectory is None else trajectory
        if isinstance(trajectory, str):
            if trajectory not in setting.trajectories:
                raise ValueError(
                    f"unknown trajectory {trajectory!r} for {robot}; allowed: {sorted(setting.trajectories)} "
                    "or a JointReference instance"
                )
            choice = setting.trajectories[trajectory]
            self.reference_factory, default_duration = choice.factory, choice.duration
            self.random_reference = choice.random
        elif callable(trajectory) and getattr(trajectory, "n_dof", None) == n:
            self.reference_factory, default_duration = FixedReference(trajectory), 10.0
            self.random_reference = False
        else:
            raise ValueError(f"trajectory must be a name or a JointReference with n_dof={n}, got {trajectory!r}")
        self.trajectory_name = trajectory if isinstance(trajectory, str) else type(trajectory).__name__
        self.reference: JointReference = self.reference_factory(np.random.default_rng(0))

        self.payload_kg = check.positive("payload_kg", payload_kg, allow_zero=True, unit="kg")

        physics_dt = setting.physics_dt if physics_dt is None else physics_dt
        control_dt = setting.control_dt if control_dt is None else control_dt
        self._init_timing(control_dt, physics_dt)
        self._init_episode(check.positive("duration", default_duration if duration is None else duration, unit="s"))
        self.metric_t0 = min(setting.metric_t0, 0.5 * self.duration)
        init = setting.initial_error if initial_error is None else initial_error
        self.initial_error = self.check_initial_error(init)
        self.random_initial_error = check.positive(
            "random_initial_error", random_initial_error, allow_zero=True, hi=MAX_INITIAL_ERROR, unit="rad"
        )
        self.lookahead = check.integer("reference_lookahead", reference_lookahead, 0)
        self.torque_disturbance = check.per_joint("torque_disturbance", torque_disturbance, n, 0.0, unit="N·m")
        self.sensor_noise = check.positive(
            "sensor_noise", sensor_noise, allow_zero=True, hi=MAX_SENSOR_NOISE, unit="rad"
        )
        self.plant_perturbation = check.real_number("plant_perturbation", plant_perturbation, 0.0, 1.0, hi_open=True)

        # --- realism: sensing and friction beyond the nominal model -----------------------------
        self.realism = setting.realism if realism is None else realism
        check.choice("realism", self.realism, REALISM)
        paper = self.realism == "paper"
        if encoder_resolution is None and paper:
            encoder_resolution = ENCODER_RESOLUTION.get(robot)
        if velocity_estimate is None:
            velocity_estimate = "difference" if paper else "true"
        check.choice("velocity_estimate", velocity_estimate, VELOCITY_ESTIMATES)
        res = None if encoder_resolution is None else tuple(
            check.per_joint("encoder_resolution", encoder_resolution, n, 0.0, lo_open=True, unit="rad/count")
        )
        self.sensor_config = SensorConfig(
            encoder_resolution=res,
            velocity_estimate=velocity_estimate,
            position_noise=self.sensor_noise,
            velocity_noise=0.0 if velocity_estimate == "difference" else 0.1 * self.sensor_noise / self.control_dt,
        )
        if stribeck_ratio is None:
            stribeck_ratio = PAPER_STRIBECK_RATIO.get(robot, 1.0) if paper else 1.0
        self.stribeck_ratio = check.positive("stribeck_ratio", stribeck_ratio)
        self._init_render_mode(render_mode)

        self._check_integration_stability()

        # --- spaces and layout ------------------------------------------------------------------
        limits = self.base_spec.input_limits
        self.action_space = spaces.Box(-limits.astype(np.float32), limits.astype(np.float32), dtype=np.float32)
        self._u_low, self._u_high = -limits, limits
        names = [("q", n), ("qd", n), ("q_ref", n), ("qd_ref", n), ("qdd_ref", n)]
        if self.lookahead:
            names.append(("lookahead", n * self.lookahead))
        self.observation_space = self._publish_layout(names)
        start = self.observation_space.shape[0]
        self.action_unit = self.base_spec.joints[0].actuator.unit
        self._lookahead_dt = self.control_dt * np.arange(1, self.lookahead + 1)

        # --- plant ------------------------------------------------------------------------------
        self._init_simulation(self.base_spec.gravity)
        self._plant_spec: RobotSpec | None = None
        self._sensor = JointSensor(self.sensor_config, n, self.control_dt)
        self._ideal_sensing = self.sensor_config.ideal
        self._ready = False
        self._error_scale = setting.error_scale
        self._inv_scale2 = 1.0 / setting.error_scale**2
        self._effort_weight = 0.01
        self._inv_u2 = 1.0 / (self.n_dof * limits**2)  # mean over joints of (u/u_max)²
        self._u_sat = limits * (1.0 - 1e-6)
        self._u_high_list = limits.tolist()
        self._u_sat_list = self._u_sat.tolist()
        self._inv_u2_list = self._inv_u2.tolist()
        self._action_shape = (n,)
        self._has_disturbance = bool(self.torque_disturbance.any())
        self.t = 0.0
        self._q = np.zeros(n)
        self._qd = np.zeros(n)
        self._obs = np.zeros(start, dtype=np.float32)
        self._load_plant(self.plant_for(np.ones(n)))

    # --- plant construction ---------------------------------------------------------------------
    def _check_integration_stability(self) -> None:
        """Refuse a ``physics_dt`` at which the explicit integration of the linear joint damping
        (back-EMF + viscous, D) diverges: it needs λ_max(M(q)⁻¹ D)·dt < 2 for every posture, checked
        for the lightest plant the perturbation can draw, with the payload."""
        lightest = self.base_spec.with_link_scaling(np.full(self.n_dof, 1.0 - self.plant_perturbation))
        spec = lightest.with_payload(self.payload_kg)
        damping = np.diag([j.actuator.velocity_damping + j.friction.viscous for j in spec.joints])
        if not damping.any():
            return
        model = analytic_model(spec, include_friction=False)
        q = np.zeros((25, self.n_dof))
        q[:, -1] = np.linspace(-np.pi, np.pi, 25)  # 2R arms: M depends on q2 only
        lam = max(float(np.max(np.real(np.linalg.eigvals(np.linalg.solve(m, damping)))))
                  for m in model.mass_matrix(q))
        if lam * self.physics_dt >= 2.0:
            raise ValueError(
                f"physics_dt={self.physics_dt} s is too large for {self.robot_name}: the explicit integration of "
                f"its joint damping (back-EMF + viscous) needs physics_dt < {2.0 / lam:.2e} s"
            )


    def plant_for(self, scale: Array) -> RobotSpec:
        spec = self.base_spec
        if np.any(scale != 1.0):
            spec = spec.with_link_scaling(scale)
        if self.stribeck_ratio != 1.0:
            spec = spec.with_friction(
                tuple(
                    Friction(
                        viscous=j.friction.viscous,
                        coulomb=j.friction.coulomb,
                        static=self.stribeck_ratio * j.friction.coulomb,
                        stribeck_velocity=0.05,
                        smoothing_velocity=j.friction.smoothing_velocity,
                    )
                    for j in spec.joints
                )
            )
        return spec.with_payload(self.payload_kg)

    def _load_plant(self, spec: RobotSpec) -> None:
        if spec != self._plant_spec:
            self.sim.load_robot(spec)
            self._plant_spec = spec
            acts = [j.actuator for j in spec.joints]
            self._gain = np.array([a.input_gain for a in acts])
            self._damping = np.array([a.velocity_damping for a in acts])
            self._friction = FrictionModel(tuple(j.friction for j in spec.joints))
            self._vel_limit = 10.0 * np.array([j.velocity_limit for j in spec.joints])
            # Python-float copies for the per-substep loop
            self._damping_list = (self._damping + self._friction.b).tolist()  # back-EMF + viscous
            self._gain_list = self._gain.tolist()
            self._emf_list = self._damping.tolist()
            self._fc_list = self._friction.fc.tolist()
            self._dfs_list = self._friction.dfs.tolist()
            self._ivs2_list = self._friction.inv_vs2.tolist()
            self._ie_list = self._friction.inv_eps.tolist()
            self._vel_limit_list = self._vel_limit.tolist()

    @property
    def plant_spec(self) -> RobotSpec:
        """The spec of the simulated plant this episode (payload, perturbation, extra friction)."""
        assert self._plant_spec is not None
        return self._plant_spec

    def nominal_model(self, include_payload: bool = False, include_friction: bool = True) -> Any:
        """The analytic :class:`~fuzzy_envs.policy.DynamicsModel` a controller may be given: the
        robot's spec without the payload (unless ``include_payload``), without the episode's
        parameter perturbation and without friction beyond the spec's (Stribeck)."""
        spec = self.base_spec.with_payload(self.payload_kg) if include_payload else self.base_spec
        return analytic_model(spec, include_friction=include_friction)

    # --- gymnasium API --------------------------------------------------------------------------
    def reset(
        self, *, seed: int | None = None, options: Mapping[str, Any] | None = None
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        options = self._begin_reset(seed, options, ("initial_error",))
        err = options.get("initial_error", self.initial_error)
        rng = self.np_random
        if self.random_reference or self.reference is None:
            self.reference = self.reference_factory(rng)
        scale = np.ones(self.n_dof)
        if self.plant_perturbation > 0:
            p = self.plant_perturbation
            scale = rng.uniform(1 - p, 1 + p, self.n_dof)
        self._load_plant(self.plant_for(scale))
        q_ref0, _, _ = self.reference(0.0)
        # A step reference starts the arm where it rests before the step, not at q_d(0).
        q_start = np.asarray(getattr(self.reference, "start_position", q_ref0), float)
        if self.random_initial_error > 0:
            err = err + rng.uniform(-self.random_initial_error, self.random_initial_error, self.n_dof)
        self._q = q_start + err
        self._qd = np.zeros(self.n_dof)
        self._qd_list = self._qd.tolist()
        self.sim.reset_state(self._q, self._qd)
        # The reference on the control grid, tabulated in chunks: per-step cost becomes a row
        # lookup, and t = k·Δt exactly (no accumulated rounding).
        self._tabulate_reference(0)
        if self._ref_table.shape[1] != 3 * self.n_dof or not np.isfinite(self._ref_table).all():
            raise ValueError(
                f"the reference {self.trajectory_name!r} must give finite (q_d, q̇_d, q̈_d) of {self.n_dof} joints; "
                f"got a table of shape {self._ref_table.shape} with non-finite entries="
                f"{not np.isfinite(self._ref_table).all()}"
            )
        self._ready = True
        self._k = 0
        self.t = 0.0
        self._sensor.reset(self._q, rng)
        self._last_good_obs = self._observe(self._q, self._qd)
        info = {"t": 0.0, "q_ref": q_ref0, "error": q_ref0 - self._q, "link_scale": scale}
        return self._last_good_obs.copy(), info

    _TABLE_ROWS = 50_000  # rows per reference chunk (≤ 50 s at 1 ms; bounded memory)

    def _tabulate_reference(self, k0: int) -> None:
        rows = min(self.max_episode_steps + 1, self._TABLE_ROWS) + self.lookahead + 1
        grid = (k0 + np.arange(rows)) * self.control_dt
        qg, qdg, qddg = self.reference(grid)
        self._ref_k0 = k0
        self._ref_q = np.ascontiguousarray(qg)
        self._ref_table = np.ascontiguousarray(np.concatenate([qg, qdg, qddg], axis=1))

    def _reference_row(self, k: int) -> tuple[Array, Array | None]:
        """(q_d, q̇_d, q̈_d) packed as one (3n,) row at step k, and the look-ahead positions."""
        i = k - self._ref_k0
        if i + self.lookahead >= len(self._ref_table):
            self._tabulate_reference(k)
            i = 0
        ahead = self._ref_q[i + 1 : i + 1 + self.lookahead].ravel() if self.lookahead else None
        return self._ref_table[i], ahead

    def _observe(self, q: Array, qd: Array, state_list: list[float] | None = None) -> NDArray[np.float32]:
        row, ahead = self._reference_row(self._k)
        n = self.n_dof
        self._ref = row[:n]
        obs = self._obs
        if self._ideal_sensing and state_list is not None:
            obs[: 2 * n] = state_list  # one write of the exact state (q then q̇)
        else:
            q_m, qd_m = self._sensor.measure(q, qd, self.np_random)
            obs[0:n] = q_m
            obs[n : 2 * n] = qd_m
        obs[2 * n : 5 * n] = row
        if ahead is not None:
            obs[5 * n :] = ahead
        return obs

    def step(self, action: Any) -> tuple[NDArray[np.float32], float, bool, bool, dict[str, Any]]:
        u = np.asarray(action, dtype=float)
        if u.shape != self._action_shape:
            u = u.reshape(-1) if u.size == self.n_dof and u.ndim <= 2 else u
            if u.shape != self._action_shape:
                raise ValueError(f"action must have shape ({self.n_dof},), got {np.shape(action)}")
        if not self._ready:
            self._check_ready()
        ul = u.tolist()
        if not all(map(math.isfinite, ul)):
            raise ValueError(f"action must be finite, got {ul} (allowed: {self._u_low} .. {self._u_high})")
        # The substep loop runs on Python floats: for 2–7 joints that is several times cheaper
        # than numpy's per-call overhead, and it is the env's hot path.
        hi = self._u_high_list
        applied = [x if -h <= x <= h else (h if x > h else -h) for x, h in zip(ul, hi)]
        drive = [g * x for g, x in zip(self._gain_list, applied)]
        if self._has_disturbance:
            noise = self.np_random.normal(0.0, 1.0, self.n_dof) * self.torque_disturbance
            drive = [d + w for d, w in zip(drive, noise.tolist())]
        qd = self._qd_list
        joint_torque = self._plant_torque
        sim = self.sim
        for _ in range(self.n_substeps):
            sim.step(joint_torque(drive, qd))
            states = sim.raw_joint_states()
            qd = [st[1] for st in states]
        ql = [st[0] for st in states]
        self._k += 1
        self.t = self._k * self.control_dt
        failure = None
        if not (all(map(math.isfinite, ql)) and all(map(math.isfinite, qd))):
            failure = "non-finite joint state"
        elif any(abs(v) > lim for v, lim in zip(qd, self._vel_limit_list)):
            failure = f"joint velocity {qd} rad/s beyond 10x the limit"
        # at the limit counts as saturated, whoever clipped
        saturated = np.array([abs(a) >= s for a, s in zip(applied, self._u_sat_list)])
        if failure is not None:
            info = {"t": self.t, "failure": failure, "q": np.array(ql), "error": self._ref - np.array(ql),
                    "applied_input": np.array(applied), "saturated": saturated}
            return self._last_good_obs.copy(), -1e3, True, False, info
        self._qd_list = qd
        state = np.array((ql, qd))
        q = state[0]
        self._q, self._qd = q, state[1]
        obs = self._observe(q, state[1], ql + qd)
        self._last_good_obs = obs
        err = self._ref - q
        e2 = err.tolist()
        r_track = -math.fsum(x * x for x in e2) * self._inv_scale2
        r_effort = -self._effort_weight * math.fsum(a * a * w for a, w in zip(applied, self._inv_u2_list))
        info = {
            "t": self.t,
            "q": q,
            "q_ref": self._ref,
            "error": err,
            "action": u,
            "applied_input": np.array(applied),
            "saturated": saturated,
            "joint_torque": np.array([d - c * v for d, c, v in zip(drive, self._emf_list, qd)]),
            "reward_terms": {"tracking": r_track, "effort": r_effort},
        }
        return obs.copy(), r_track + r_effort, False, False, info

    def _plant_torque(self, drive: list[float], qd: list[float]) -> list[float]:
        """Joint torques [N·m]: actuator drive minus back-EMF/viscous damping and dry friction
        (Coulomb, Stribeck), the spec's friction law on Python floats (see FrictionModel)."""
        f = self._friction
        if f.has_stribeck:
            return [
                d - c * v - (fc + dfs * math.exp(-v * v * ivs2)) * math.tanh(v * ie)
                for d, c, v, fc, dfs, ivs2, ie in zip(
                    drive, self._damping_list, qd, self._fc_list, self._dfs_list, self._ivs2_list, self._ie_list
                )
            ]
        return [
            d - c * v - fc * math.tanh(v * ie)
            for d, c, v, fc, ie in zip(drive, self._damping_list, qd, self._fc_list, self._ie_list)
        ]

    def render(self) -> NDArray[np.uint8] | None:
        if self.render_mode != "rgb_array":
            return None
        spec = self.base_spec
        reach = float(sum(abs(j.origin_xyz[0]) for j in spec.joints[1:]) + spec.tool_offset[0])
        base_z = spec.joints[0].origin_xyz[2]
        vertical = spec.joints[0].origin_rpy != (0.0, 0.0, 0.0)
        if vertical:
            return self.sim.render(target=(0.0, 0.0, base_z), distance=2.8 * reach, yaw=90.0, pitch=0.0)
        return self.sim.render(target=(0.0, 0.0, base_z), distance=2.8 * reach, yaw=0.0, pitch=-89.0)


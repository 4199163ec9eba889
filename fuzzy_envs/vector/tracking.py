"""``TrackingVectorEnv``: N joint-tracking arms (Planar2Track, DirectDrive2Track, ScaraTrack) stepped as arrays.

``gym.make_vec("Planar2Track-v0", num_envs=N, vectorization_mode="vector_entry_point", **kwargs)`` builds it
with the single env's keyword arguments. Env i is the PyBullet env :class:`~fuzzy_envs.envs.tracking.RobotTaskEnv`
(``gym.make(id, **kwargs)``) reset with seed s + i, to round-off: same observation layout (``obs_layout``),
action bounds and units (voltage actuators: input gain and back-EMF damping), reward and its terms, info,
time limit, and every random draw from env i's own generator in the single env's order (reference,
plant perturbation, initial error, sensor noise at reset; torque disturbance then sensor noise per step).

**Physics.** :class:`~fuzzy_envs.vector.dynamics.TwoLinkPlant`: the 2R closed form of the episode's plant
(payload and perturbation per arm) integrated the way PyBullet integrates the env's multibody —
semi-implicit Euler, PyBullet's ±100 rad/s velocity clamp and its joint-limit rows (URDF limits, solved as
PyBullet's projected Gauss–Seidel does). Measured against the PyBullet env, see ``tests/test_vector_tracking.py``.

**Autoreset.** ``metadata["autoreset_mode"]`` is ``AutoresetMode.NEXT_STEP`` by default (gymnasium's
``SyncVectorEnv`` default): the step after an episode ends resets that env, ignores its action and returns
the first observation with reward 0. ``autoreset_mode=AutoresetMode.SAME_STEP`` resets in the step that ends
the episode and puts the last observation in ``info["final_obs"]`` and its info in ``info["final_info"]``
(what :class:`~fuzzy_envs.vector.sb3.SB3VecEnv` uses). An autoreset draws from the env's generator as
``RobotTaskEnv.reset()`` without a seed does, so env i replays the single env's later episodes too.

**Seeding.** ``reset(seed=s)`` seeds env i with s + i (``SyncVectorEnv``'s rule), a list gives one seed
per env, ``None`` keeps the generators (random entropy at the first reset). ``options`` take
``initial_error`` (per joint, or (N, n)) and ``reset_mask`` (N,) bool (reset only those envs).

**Info** (gymnasium's vector convention: an array per key with a ``_key`` mask): ``t``, ``q``, ``q_ref``,
``error``, ``action``, ``applied_input``, ``saturated``, ``joint_torque``, ``reward_terms`` (``tracking``,
``effort``), ``failure`` (a string where a physics failure ended the episode, ``None`` elsewhere); after a
reset ``t``, ``q_ref``, ``error`` and ``link_scale``.

**Public attributes** (the single env's, batched): ``obs_layout``, ``control_dt``, ``physics_dt``,
``n_substeps``, ``n_dof``, ``robot_name``, ``base_spec``, ``metric_t0``, ``action_unit``, ``max_episode_steps``,
``nominal_model()``; per env ``payload_kg`` (N,), ``link_scale`` (N, n) and ``plant_spec(i)`` (a method: the
single env's ``plant_spec`` property of env i).

**Extension.** ``payload_kg=(lo, hi)`` draws each episode's payload per env from U(lo, hi) [kg] with a second
per-env generator (``SeedSequence(s + i).spawn(1)[0]``), so every other draw still equals the single env
with that env's payload (``vec.payload_kg[i]``). ``nominal_fraction=f`` (0 ≤ f ≤ 1, default 0) makes each
episode of env i, with probability f (one uniform per episode from a third per-env generator,
``SeedSequence(s + i).spawn(2)[1]``), a *nominal* one: payload 0, links unscaled, no torque disturbance
and no sensor noise — the benchmark's ``nominal`` condition on the episode's reference (``vec.nominal[i]``
says which). Every draw is still made (the payload, the link scaling, the normals, multiplied by zero), so
the other episodes and the references are those of ``f = 0``; with ``f = 0`` nothing extra is drawn
(bit-identical to no argument). A training mixture: a residual over an exact-model base sees the case where
its base needs no correction. Batched only (the single env and the PyBullet training backend refuse it).

**Differences from the PyBullet env** (all measured by the tests):

* round-off: the closed-form M⁻¹ instead of Featherstone's recursion (≈1e-16 rad per step; over 2 s of PD
  tracking with exploration the largest |Δq| measured is 9e-15 rad, over 10 s 7e-12 rad on the DirectDrive2
  'paper' plant, whose Stribeck/tanh friction is stiff, and ≤ 5e-15 rad on the other two). Round-off is
  amplified while a joint rests on a limit (PyBullet's Baumgarte term 0.2/h = 400 s⁻¹ acts on the penetration
  every step of contact): in a 3 s bang-bang run that keeps hitting
  the SCARA's limits the two plants drift apart to ~4e-4 rad; 1 s of limit contact stays below 1e-9 rad (tested);
* joint limits: the URDF limits (planar2 ±2.6, direct_drive2 ±3.0, scara ±2.5 rad) are PyBullet's, reproduced
  above. No paper reference reaches them under PD tracking (closest: DirectDrive2Track's joint 2 peaks at
  2.44 rad; the others stay ≥ 1.1 rad away), but longer ramps, initial errors near π and RL exploration can;
* the single env tabulates the reference in 50 000-row chunks, this one in one table per episode (same
  values); ``render_mode`` must be ``None`` (no camera); ``nominal_model()`` is the single env's;
* a physics failure (non-finite state, |q̇| > 10× the limit) returns the last finite observation and
  reward −1000 and terminates, as the single env does; the arm's arrays are set back to the last finite
  state until the autoreset (the single env's PyBullet body keeps the non-finite one).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space
from numpy.typing import NDArray

from fuzzy_envs import registration
from fuzzy_envs.envs.tracking import RobotTaskEnv
from fuzzy_envs.tasks.joint_tracking import RandomStepsAndSines, RandomSumOfSines
from fuzzy_envs.vector.base import BatchedArmEnv, env_mask, masked_info, scatter_info
from fuzzy_envs.vector.dynamics import JointFriction, TwoLinkBatch, TwoLinkPlant
from fuzzy_envs.vector.references import FixedReferenceTable, StepsAndSinesBatch, SumOfSinesBatch
from fuzzy_envs.vector.sensing import BatchJointSensor
from fuzzy_envs.vector.streams import NormalStreams

Array = NDArray[np.float64]
FAILURE_REWARD = -1e3


class TrackingVectorEnv(BatchedArmEnv):
    """N copies of a joint-tracking env id as one :class:`gymnasium.vector.VectorEnv` (module docstring).

    Args:
        env_id: ``Planar2Track-v0``, ``DirectDrive2Track-v0`` or ``ScaraTrack-v0``.
        num_envs: N ≥ 1.
        autoreset_mode: ``AutoresetMode.NEXT_STEP`` (default) or ``AutoresetMode.SAME_STEP`` (or their values).
        payload_kg: [kg] a value (as the single env) or a (lo, hi) range drawn per env and episode.
        nominal_fraction: probability in [0, 1] that an episode is nominal (module docstring; batched only).
        **kwargs: the single env's keyword arguments (``gym.make(env_id, **kwargs)``), checked by it.
    """

    def __init__(
        self,
        env_id: str,
        num_envs: int = 1,
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
        payload_kg: float | Sequence[float] = 0.0,
        nominal_fraction: float = 0.0,
        **kwargs: Any,
    ) -> None:
        if env_id not in registration.TRACKING_IDS:
            raise ValueError(f"TrackingVectorEnv covers {sorted(registration.TRACKING_IDS)}, not {env_id!r}")
        self._init_batch(num_envs, autoreset_mode, render_fps=30)
        n_envs = self.num_envs
        if kwargs.get("render_mode") is not None:
            raise ValueError("the batched env has no camera: render_mode must be None (use gym.make for images)")
        self._payload_range = _payload_range(payload_kg)
        self._nominal_fraction = _fraction(nominal_fraction)
        lo = self._payload_range[0] if self._payload_range else float(payload_kg)  # type: ignore[arg-type]
        template = registration.make(env_id, payload_kg=lo, **kwargs).unwrapped
        assert isinstance(template, RobotTaskEnv)
        template.close()  # only its validated configuration is used, never its PyBullet client
        self.template = template
        self.env_id = env_id

        # --- the single env's public configuration ------------------------------------------------------------
        t = template
        self.robot_name, self.n_dof, self.base_spec = t.robot_name, t.n_dof, t.base_spec
        self.control_dt, self.physics_dt, self.n_substeps = t.control_dt, t.physics_dt, t.n_substeps
        self.max_episode_steps, self.duration, self.metric_t0 = t.max_episode_steps, t.duration, t.metric_t0
        self.obs_layout, self.action_unit, self.lookahead = dict(t.obs_layout), t.action_unit, t.lookahead
        self.single_observation_space, self.single_action_space = t.observation_space, t.action_space
        self.observation_space = batch_space(t.observation_space, n_envs)
        self.action_space = batch_space(t.action_space, n_envs)
        n = self.n_dof

        # --- plant -------------------------------------------------------------------------------------------
        plant0 = t.plant_spec  # base spec + this realism's friction (+ the fixed payload)
        self._friction = JointFriction.from_spec(plant0)
        acts = [j.actuator for j in plant0.joints]
        self._gain = np.array([a.input_gain for a in acts])
        self._emf = np.array([a.velocity_damping for a in acts])
        self._u_high = t.base_spec.input_limits
        self._u_sat = self._u_high * (1.0 - 1e-6)
        self._inv_u2 = 1.0 / (n * self._u_high**2)
        self._vel_limit = 10.0 * np.array([j.velocity_limit for j in plant0.joints])
        self._lower = np.array([j.lower for j in plant0.joints])
        self._upper = np.array([j.upper for j in plant0.joints])
        self._inv_scale2 = 1.0 / t.setting.error_scale**2
        self._effort_weight = float(getattr(t, "_effort_weight", 0.01))
        self.payload_kg = np.full(n_envs, lo)
        self.link_scale = np.ones((n_envs, n))
        self.nominal = np.zeros(n_envs, dtype=bool)
        self._live = np.ones((1, n_envs))  # 0 in a nominal episode's column: its disturbance and noise off
        self._plant = TwoLinkPlant(self._params(), self._friction, self._lower, self._upper, self.physics_dt)

        # --- task ----------------------------------------------------------------------------------------------
        self.random_reference = bool(t.random_reference)
        factory = t.reference_factory
        self._references: FixedReferenceTable | SumOfSinesBatch
        if isinstance(factory, RandomStepsAndSines):
            self._references = StepsAndSinesBatch(n_envs, n, 3, factory.n_steps, self.control_dt, self.lookahead)
        elif self.random_reference:
            if not isinstance(factory, RandomSumOfSines):
                raise TypeError(f"the batched env draws the random families RandomSumOfSines and RandomStepsAndSines,"
                                f" not {type(factory).__name__}")
            self._references = SumOfSinesBatch(n_envs, n, 3, self.control_dt, self.lookahead)
        else:
            self._references = FixedReferenceTable(t.reference, self.control_dt, self.max_episode_steps, self.lookahead)
        self._factory = factory
        self._sensor = BatchJointSensor(t.sensor_config, n_envs, n, self.control_dt)
        self._n_disturb = n if bool(np.any(t.torque_disturbance)) else 0
        self._disturbance = np.asarray(t.torque_disturbance, float)
        self._noisy = self._n_disturb + self._sensor.normals_per_measure + self._sensor.normals_per_reset > 0

        # --- state (joint-major for the integrator) ------------------------------------------------------------
        self._payload_rngs: list[np.random.Generator | None] = [None] * n_envs
        self._nominal_rngs: list[np.random.Generator | None] = [None] * n_envs
        self._streams = NormalStreams(self._rngs, block=max(1024, 4 * (2 * n + self._n_disturb)))  # type: ignore[arg-type]
        self._q = np.zeros((n, n_envs))
        self._qd = np.zeros((n, n_envs))
        self._k = np.zeros(n_envs, dtype=np.intp)
        self._k_shared: int | None = 0  # every env at the same step (then one reference column serves all)
        obs_shape = t.observation_space.shape
        assert obs_shape is not None
        self._obs_t = np.zeros((obs_shape[0], n_envs), dtype=np.float32)
        self._ref = np.zeros((n, n_envs))
        col = lambda v: np.asarray(v, float).reshape(-1, 1)  # noqa: E731
        self._gain_c, self._emf_c, self._u_high_c = col(self._gain), col(self._emf), col(self._u_high)
        self._u_sat_c, self._inv_u2_c, self._vel_limit_c = col(self._u_sat), col(self._inv_u2), col(self._vel_limit)
        self._disturbance_c = col(np.broadcast_to(self._disturbance, (n,)))

    # --- plant parameters ------------------------------------------------------------------------------------
    def _params(self) -> TwoLinkBatch:
        return TwoLinkBatch.from_spec(self.base_spec, self.link_scale, self.payload_kg)

    def nominal_model(self, include_payload: bool = False, include_friction: bool = True) -> Any:
        """The single env's :meth:`~fuzzy_envs.envs.tracking.RobotTaskEnv.nominal_model` (the payload is the
        fixed one, or the range's lower end)."""
        return self.template.nominal_model(include_payload=include_payload, include_friction=include_friction)

    def plant_spec(self, i: int) -> Any:
        """Env ``i``'s plant this episode as a :class:`~fuzzy_envs.robots.spec.RobotSpec` — what the single env's
        ``plant_spec`` is after the same draws (link scaling, then the realism's friction, then the payload)."""
        t = self.template
        if self.payload_kg[i] == t.payload_kg:
            return t.plant_for(self.link_scale[i])
        scale = self.link_scale[i]
        spec = t.base_spec.with_link_scaling(scale) if np.any(scale != 1.0) else t.base_spec
        friction = tuple(j.friction for j in t.plant_for(np.ones(self.n_dof)).joints)
        return spec.with_friction(friction).with_payload(float(self.payload_kg[i]))

    # --- BatchedArmEnv hooks ----------------------------------------------------------------------------------
    reset_option_names = ("initial_error",)

    def _check_options(self, options: dict[str, Any]) -> dict[str, Any]:
        if "initial_error" in options:
            err = np.broadcast_to(np.asarray(options["initial_error"], float), (self.num_envs, self.n_dof))
            for row in np.unique(err, axis=0):
                self.template.check_initial_error(row)  # the single env's bounds and message
            options = {"initial_error": err}
        return options

    def _reseed(self, i: int, seed: int | None) -> None:
        self._streams.rewind(i)
        self._rngs[i], _ = seeding.np_random(seed)
        self._payload_rngs[i] = _child_rng(seed, 0)
        self._nominal_rngs[i] = _child_rng(seed, 1)

    def _observations(self) -> NDArray[np.float32]:
        return np.ascontiguousarray(self._obs_t.T)

    def _final_observation(self, i: int) -> NDArray[np.float32]:
        return self._obs_t[:, i].copy()

    def _reset_envs(self, idx: NDArray[np.intp], options: dict[str, Any] | None) -> dict[str, Any]:
        """Reset the envs ``idx``: the single env's draws per env (Python per reset env, not per step)."""
        err = None if not options else options.get("initial_error")
        n, t = self.n_dof, self.template
        p = t.plant_perturbation
        e_rand = t.random_initial_error
        f_nom = self._nominal_fraction
        q0 = np.empty((len(idx), n))
        for r, i in enumerate(idx.tolist()):
            self._streams.rewind(i)
            rng = self._rng(i)
            if self.random_reference:
                assert isinstance(self._references, SumOfSinesBatch)
                self._references.set(i, self._factory(rng))  # type: ignore[arg-type]
            self.link_scale[i] = rng.uniform(1 - p, 1 + p, n) if p > 0 else 1.0
            e = t.initial_error if err is None else err[i]
            if e_rand > 0:
                e = e + rng.uniform(-e_rand, e_rand, n)
            q0[r] = e
            if f_nom > 0.0:
                self.nominal[i] = self._nominal_rngs[i].random() < f_nom  # type: ignore[union-attr]
            if self._payload_range is not None:
                self.payload_kg[i] = self._payload_rngs[i].uniform(*self._payload_range)  # type: ignore[union-attr]
            if self.nominal[i]:
                self.payload_kg[i], self.link_scale[i] = 0.0, 1.0
            self._live[0, i] = 0.0 if self.nominal[i] else 1.0
        if p > 0 or self._payload_range or f_nom > 0.0:
            self._plant.params = self._params()
        self._k[idx] = 0
        if len(idx) == self.num_envs:
            self._k_shared = 0
        elif self._k_shared is not None:
            self._k_shared = None
        cols, ahead = self._references.columns(0, idx)
        q_ref0 = cols[:n]
        q = self._references.start(idx) + q0.T  # (n, k)
        self._q[:, idx] = q
        self._qd[:, idx] = 0.0
        k_reset = self._sensor.normals_per_reset
        z = self._streams.take(k_reset + self._sensor.normals_per_measure, env_mask(idx, self.num_envs))[idx].T
        if f_nom > 0.0:
            z = z * self._live[:, idx]
        self._sensor.reset(idx, q, z[:k_reset] if k_reset else None)
        q_m, qd_m = self._sensor.measure(idx, q, np.zeros_like(q), z[k_reset:] if self._noisy else None)
        self._write_obs(idx, q_m, qd_m, cols, ahead)
        self._ref[:, idx] = q_ref0
        scale = self.link_scale[idx].copy()
        error = (q_ref0 - q).T
        q_ref = np.broadcast_to(q_ref0.T, error.shape)
        info = {"t": np.zeros(len(idx)), "q_ref": q_ref, "error": error, "link_scale": scale}
        return scatter_info(info, idx, self.num_envs)

    def _write_obs(self, idx: Any, q: Array, qd: Array, cols: Array, ahead: Array | None) -> None:
        n, obs = self.n_dof, self._obs_t
        obs[:n, idx] = q
        obs[n : 2 * n, idx] = qd
        obs[2 * n : 5 * n, idx] = cols
        if ahead is not None:
            obs[5 * n :, idx] = ahead

    def _advance(
        self, actions: Any, stepping: NDArray[np.bool_] | None
    ) -> tuple[Array, NDArray[np.bool_], NDArray[np.bool_], dict[str, Any]]:
        n, n_envs = self.n_dof, self.num_envs
        u = self._actions(actions, n, f"{-self._u_high} .. {self._u_high}")
        applied = np.clip(np.ascontiguousarray(u.T), -self._u_high_c, self._u_high_c)  # (n, N)
        drive = self._gain_c * applied
        if self._n_disturb:
            kick = self._streams.take(n, stepping).T * self._disturbance_c
            drive += kick if self._nominal_fraction == 0.0 else kick * self._live
        q, qd = self._q, self._qd
        q_prev, qd_prev = q.copy(), qd.copy()
        with np.errstate(all="ignore"):
            self._plant.advance(q, qd, drive, self.n_substeps)
            sound = bool(np.isfinite(q).all() and (np.abs(qd) <= self._vel_limit_c).all())
        failed: NDArray[np.bool_] | None = None
        if not sound:
            finite = np.isfinite(q).all(axis=0) & np.isfinite(qd).all(axis=0)
            with np.errstate(invalid="ignore"):
                failed = np.asarray(~finite | (np.abs(qd) > self._vel_limit_c).any(axis=0), dtype=bool)
            if stepping is not None:
                failed &= stepping
            if not failed.any():
                failed = None
        self._k += 1
        if self._k_shared is not None:
            self._k_shared += 1
        ok = stepping if failed is None else (~failed if stepping is None else ~failed & stepping)
        sel: Any = slice(None) if ok is None else np.flatnonzero(ok)
        z = self._streams.take(self._sensor.normals_per_measure, ok).T if self._noisy else None
        if z is not None and self._nominal_fraction > 0.0:
            z = z * self._live
        k_now: Any = self._k_shared if self._k_shared is not None else self._k[sel]
        cols, ahead = self._references.columns(k_now, sel)
        q_m, qd_m = self._sensor.measure(sel, q[:, sel], qd[:, sel], None if z is None else z[:, sel])
        self._write_obs(sel, q_m, qd_m, cols, ahead)
        self._ref[:, sel] = cols[:n]
        err = self._ref - q
        r_track = err[0] * err[0]
        r_effort = applied[0] * applied[0] * self._inv_u2_c[0]
        for j in range(1, n):
            r_track += err[j] * err[j]
            r_effort += applied[j] * applied[j] * self._inv_u2_c[j]
        r_track *= -self._inv_scale2
        r_effort *= -self._effort_weight
        reward: Array = np.asarray(r_track + r_effort, dtype=float)
        truncated = self._k >= self.max_episode_steps
        terminated: NDArray[np.bool_] = np.zeros(n_envs, dtype=bool) if failed is None else failed.copy()
        info: dict[str, Any] = {
            "t": self._k * self.control_dt,
            "q": q.T.copy(),
            "q_ref": self._ref.T.copy(),
            "error": err.T,
            "action": u,
            "applied_input": applied.T,
            "saturated": (np.abs(applied) >= self._u_sat_c).T,
            "joint_torque": (drive - self._emf_c * qd).T,
            "reward_terms": {"tracking": r_track, "effort": r_effort},
        }
        info = masked_info(info, self._all)
        if failed is not None:
            reward[failed] = FAILURE_REWARD
            reasons = np.full(n_envs, None, dtype=object)
            reasons[failed & ~finite] = "non-finite joint state"
            for i in np.flatnonzero(failed & finite).tolist():
                reasons[i] = f"joint velocity {qd[:, i].tolist()} rad/s beyond 10x the limit"
            info["failure"], info["_failure"] = reasons, failed.copy()
            for key in ("q_ref", "action", "joint_torque", "reward_terms"):  # not in the single env's failure info
                info[f"_{key}"] = ~failed
            q[:, failed], qd[:, failed] = q_prev[:, failed], qd_prev[:, failed]  # the last finite state
        return reward, terminated, truncated, info


# --- helpers ---------------------------------------------------------------------------------------------------
def _payload_range(value: Any) -> tuple[float, float] | None:
    if isinstance(value, Sequence | np.ndarray) and not isinstance(value, str):
        lo, hi = (float(v) for v in value)
        if not (np.isfinite(lo) and np.isfinite(hi) and 0.0 <= lo <= hi):
            raise ValueError(f"payload_kg range must be (lo, hi) with 0 <= lo <= hi [kg], got {value!r}")
        return lo, hi
    return None


def _fraction(value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer):
        raise ValueError(f"nominal_fraction must be a number in [0, 1], got {value!r}")
    f = float(value)
    if not 0.0 <= f <= 1.0:  # also refuses NaN
        raise ValueError(f"nominal_fraction must be in [0, 1] (the probability of a nominal episode), got {value!r}")
    return f


def _child_rng(seed: int | None, child: int) -> np.random.Generator:
    """The per-env payload (``child=0``) or nominal-episode (``child=1``) generator: a child of the env's seed
    sequence (independent of its ``np_random`` and of each other; child k is the same for any spawn count > k)."""
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed).spawn(child + 1)[child]))

"""PD and computed torque on the tracking envs and the wire digger, through the common evaluation code."""

from __future__ import annotations

import numpy as np
import pytest

from baselines import PD, ComputedTorque, PDGravity
from fuzzy_envs.evaluation import compare, evaluate


def test_ctc_with_exact_model_tracks_direct_drive2() -> None:
    df = evaluate(ComputedTorque.from_env, "DirectDrive2Track-v0", seeds=[0], realism="ideal")
    row = df.iloc[0]
    assert not row["failed"]
    assert row["l2_deg"] < 0.05  # degrees, ideal sensing, exact model
    assert row["peak_input_j1"] <= 150 and row["peak_input_j2"] <= 15
    assert row["saturated_fraction_j1"] == 0 and row["saturated_fraction_j2"] == 0


def test_ctc_with_wrong_model_tracks_worse() -> None:
    import gymnasium as gym

    # 0.5 kg: heavier payloads drive joint 2 into its 15 N·m limit on this trajectory
    env = gym.make("DirectDrive2Track-v0", realism="ideal", payload_kg=0.5)
    exact = ComputedTorque.from_env(env, model=env.unwrapped.nominal_model(include_payload=True))
    nominal = ComputedTorque.from_env(env)
    e_exact = evaluate(exact, env, seeds=[0]).iloc[0]["l2_deg"]
    e_nominal = evaluate(nominal, env, seeds=[0]).iloc[0]["l2_deg"]
    env.close()
    assert e_exact < 0.05 < e_nominal


def test_pd_with_paper002_gains_is_stable_on_planar2() -> None:
    import gymnasium as gym

    env = gym.make("Planar2Track-v0")
    pd = PD.from_env(env)
    np.testing.assert_allclose(pd.kp, [40, 30])
    np.testing.assert_allclose(pd.kd, [0.01, 0.005])
    row = evaluate(pd, env, seeds=[0]).iloc[0]
    env.close()
    assert not row["failed"]
    # bounded error of the seed's order after the 2 s transient (seed: max 0.028 / 0.044 rad)
    assert row["max_error_j1"] < 0.06 and row["max_error_j2"] < 0.06
    assert row["settling_time_j1"] < 10.0


def test_scara_pd_preset_chatters_at_ten_times_its_control_period() -> None:
    """The SCARA's PD preset (tuned at the paper's 1 ms) is unstable in discrete time at 10 ms: its input swings
    across the actuator range every period (input_variation near 1, saturated most of the time), while CTC's at
    10 ms and the PD's at 1 ms stay smooth; the benchmark's leaderboard marks this (Δu columns)."""
    def preset(env: object) -> PD:  # a factory env -> PD with the 1 ms gains kept
        return PD.from_env(env, scale_to_period=False)

    coarse = evaluate(preset, "ScaraTrack-v0", seeds=[0], control_dt=0.01).iloc[0]
    fine = evaluate(PD.from_env, "ScaraTrack-v0", seeds=[0]).iloc[0]
    ctc = evaluate(ComputedTorque.from_env, "ScaraTrack-v0", seeds=[0], control_dt=0.01).iloc[0]
    for j in (1, 2):
        assert coarse[f"input_variation_j{j}"] > 0.5 and coarse[f"saturated_fraction_j{j}"] > 0.5
        assert fine[f"input_variation_j{j}"] < 0.01 and ctc[f"input_variation_j{j}"] < 0.05


def test_pd_from_env_scales_its_gains_to_a_coarse_control_period() -> None:
    """At every robot's default period (and on the direct-drive arm at 10 ms) ``from_env`` gives the presets;
    on the SCARA at 10 ms it lowers ω_n to the largest factor at which the sampled loop on the −20 % inertia
    stays stable (a 1 % larger factor is not), and that PD is smooth at 10 ms and tracks joint 2 of the paper
    step better than the chattering preset (measured 0.027 vs 0.158 rad)."""
    import gymnasium as gym

    from baselines.joint_control import (
        PD_PRESETS,
        PERIOD_CHECK_INERTIA,
        _configuration_grid,
        period_gain_scale,
        zoh_pd_radius,
    )

    defaults = (("ScaraTrack-v0", "scara", None), ("DirectDrive2Track-v0", "direct_drive2", None),
                ("DirectDrive2Track-v0", "direct_drive2", 0.01), ("Planar2Track-v0", "planar2", 0.01))
    for env_id, robot, period in defaults:
        env = gym.make(env_id, **({} if period is None else {"control_dt": period}))
        for cls in (PD, PDGravity):
            pol = cls.from_env(env)
            np.testing.assert_array_equal(pol.kp, PD_PRESETS[robot][0])
            np.testing.assert_array_equal(pol.kd, PD_PRESETS[robot][1])
        env.close()
    env = gym.make("ScaraTrack-v0", control_dt=0.01)
    kp, kd = (np.asarray(g, float) for g in PD_PRESETS["scara"])
    model, grid = env.unwrapped.nominal_model(), _configuration_grid(env)
    s = period_gain_scale(model, kp, kd, 0.01, grid)
    print(f"\nSCARA PD at 10 ms: gain scale s = {s:.3f}")
    assert 0.2 < s < 0.5
    for cls in (PD, PDGravity):
        pol = cls.from_env(env)
        np.testing.assert_allclose(pol.kp, kp * s * s, rtol=1e-12)
        np.testing.assert_allclose(pol.kd, kd * s, rtol=1e-12)
    radius = zoh_pd_radius(model, kp * s * s, kd * s, 0.01, grid, PERIOD_CHECK_INERTIA)
    assert radius.max() < 1.0 < zoh_pd_radius(model, kp * (1.01 * s) ** 2, kd * 1.01 * s, 0.01, grid,
                                              PERIOD_CHECK_INERTIA).max()
    np.testing.assert_array_equal(PD.from_env(env, kp=kp, kd=kd).kd, kd)  # given gains are used as they are
    np.testing.assert_array_equal(PD.from_env(env, scale_to_period=False).kp, kp)
    scaled = evaluate(PD.from_env(env), env, seeds=[0]).iloc[0]
    preset = evaluate(PD.from_env(env, scale_to_period=False), env, seeds=[0]).iloc[0]
    env.close()
    print(f"paper step rms j1 / j2 [rad]: scaled {scaled['rms_j1']:.4f} / {scaled['rms_j2']:.4f}, "
          f"preset {preset['rms_j1']:.4f} / {preset['rms_j2']:.4f}")
    assert scaled["input_variation_j1"] < 0.01 and scaled["input_variation_j2"] < 0.01
    assert scaled["saturated_fraction_j1"] == 0 and scaled["saturated_fraction_j2"] == 0
    assert scaled["rms_j2"] < 0.5 * preset["rms_j2"]


def test_scara_pd_preset_is_unstable_in_discrete_time_at_10_ms_on_the_stretched_arm() -> None:
    """Why: the PD loop on the nominal inertia at q = 0 (arm stretched), held over each period (zero-order hold
    of q̈ = M⁻¹u, exact for a constant M), has its spectral radius below 1 at 1 ms and above 1 at 10 ms; at
    q₂ = 90° it is stable at both (the chatter depends on the configuration). ``zoh_pd_radius`` equals the
    radius of scipy's exact zero-order-hold discretisation. ``pytest -s`` prints the radii."""
    import gymnasium as gym
    from scipy.signal import cont2discrete

    from baselines.joint_control import PD_PRESETS, zoh_pd_radius

    env = gym.make("ScaraTrack-v0")
    model = env.unwrapped.nominal_model()
    env.close()
    kp, kd = (np.asarray(g, float) for g in PD_PRESETS["scara"])
    stretched, bent = np.zeros(2), np.array([0.0, np.pi / 2])
    radii = {(name, dt): float(zoh_pd_radius(model, kp, kd, dt, q))
             for name, q in (("q=0", stretched), ("q2=90deg", bent)) for dt in (1e-3, 1e-2)}
    print("\nSCARA PD preset, discrete-time spectral radius:", {k: round(v, 3) for k, v in radii.items()})
    assert radii[("q=0", 1e-3)] < 1.0 < radii[("q=0", 1e-2)]
    assert radii[("q2=90deg", 1e-3)] < 1.0 and radii[("q2=90deg", 1e-2)] < 1.0
    gains = np.hstack([np.diag(kp), np.diag(kd)])
    for q in (stretched, bent):
        a_c = np.block([[np.zeros((2, 2)), np.eye(2)], [np.zeros((2, 2)), np.zeros((2, 2))]])
        b_c = np.vstack([np.zeros((2, 2)), np.linalg.inv(model.mass_matrix(q))])
        a_d, b_d, *_ = cont2discrete((a_c, b_c, np.eye(4), np.zeros((4, 2))), 1e-2, method="zoh")
        expected = np.abs(np.linalg.eigvals(a_d - b_d @ gains)).max()
        np.testing.assert_allclose(zoh_pd_radius(model, kp, kd, 1e-2, q), expected, rtol=1e-9)


def test_pd_gravity_beats_pd_on_vertical_arm() -> None:
    pd = evaluate(PD.from_env, "DirectDrive2Track-v0", seeds=[0], realism="ideal").iloc[0]
    pdg = evaluate(PDGravity.from_env, "DirectDrive2Track-v0", seeds=[0], realism="ideal").iloc[0]
    assert pdg["l2_deg"] < pd["l2_deg"]


def test_policies_handle_batched_observations() -> None:
    import gymnasium as gym

    env = gym.make("ScaraTrack-v0")
    obs, _ = env.reset(seed=0)
    for policy in (PD.from_env(env), PDGravity.from_env(env), ComputedTorque.from_env(env)):
        single, _ = policy.predict(obs)
        batch, _ = policy.predict(np.stack([obs, obs]))
        assert single.shape == (2,) and batch.shape == (2, 2)
        np.testing.assert_allclose(batch[0], single, rtol=1e-6)
    env.close()


def test_bad_gains_raise() -> None:
    import gymnasium as gym

    env = gym.make("ScaraTrack-v0")
    with pytest.raises(ValueError, match="kp must be"):
        PD.from_env(env, kp=[1.0, -2.0])
    env.close()


def test_compare_writes_table_and_plots(tmp_path) -> None:
    table = compare(
        {"PD": PD.from_env, "CTC": ComputedTorque.from_env},
        ["ScaraTrack-v0"],
        seeds=[0, 1],
        out_dir=tmp_path,
    )
    assert len(table) == 4 and set(table["policy"]) == {"PD", "CTC"}
    assert (tmp_path / "results.csv").exists() and (tmp_path / "ScaraTrack-v0_tracking.png").exists()
    assert not list(tmp_path.glob(".*"))  # no temporary files left behind


def test_incomplete_layout_is_refused() -> None:
    with pytest.raises(ValueError, match=r"obs_layout lacks \['qdd_ref'\]"):
        ComputedTorque(None, [1, 1], [1, 1], {"q": slice(0, 2), "qd": slice(2, 4), "q_ref": slice(4, 6),
                                              "qd_ref": slice(6, 8)}, np.full(2, -1.0), np.ones(2))


def test_digger_controllers_map_joint_torques_onto_the_wires() -> None:
    import gymnasium as gym

    env = gym.make("WireDiggerTrack-v0")
    obs, _ = env.reset(seed=0)
    geometry = env.unwrapped.nominal_model()
    pre = geometry.t_min * geometry.drum_radius  # drum torque of a wire at the pre-tension [N·m]
    rng = np.random.default_rng(0)
    batch = obs + rng.normal(0.0, 0.02, (8, obs.shape[0])).astype(np.float32)
    for policy in (PD.from_env(env), PDGravity.from_env(env), ComputedTorque.from_env(env)):
        assert policy.n_joints == 4 and policy.n_actions == 5
        single, _ = policy.predict(obs)
        many, _ = policy.predict(batch)
        assert single.shape == (5,) and many.shape == (8, 5)
        np.testing.assert_allclose(policy.predict(batch[3])[0], many[3], rtol=1e-6)
        assert np.all(many[:, 2:] >= pre - 1e-4)  # pull-only wires, lifted to the pre-tension
        # the joint torques the five inputs produce are the law's (where no limit clipped them)
        q = batch[:, :4].astype(float)
        law = policy._law(*policy._fields(batch))
        inside = np.all((many > env.action_space.low + 1e-3) & (many < env.action_space.high - 1e-3), axis=1)
        assert inside.any()
        np.testing.assert_allclose(geometry.joint_torques(q, many.astype(float))[inside], law[inside],
                                   rtol=1e-4, atol=1e-4)
    env.close()


def test_model_and_gravity_help_on_the_digger() -> None:
    # 1.5 s of seed 001's excitation: the nominal model (CTC) and its gravity (PD+g) beat plain PD
    rows = {name: evaluate(make.from_env, "WireDiggerTrack-v0", seeds=[0], duration=1.5).iloc[0]
            for name, make in (("PD", PD), ("PD+g", PDGravity), ("CTC", ComputedTorque))}
    assert not any(r["failed"] for r in rows.values())

    def mean_rms(r):
        return np.mean([r[f"rms_j{j}"] for j in range(1, 5)])

    assert mean_rms(rows["CTC"]) < mean_rms(rows["PD"]) and mean_rms(rows["PD+g"]) < mean_rms(rows["PD"])


def test_more_actuators_than_joints_needs_a_map() -> None:
    layout = {"q": slice(0, 4), "qd": slice(4, 8), "q_ref": slice(8, 12), "qd_ref": slice(12, 16),
              "qdd_ref": slice(16, 20)}
    with pytest.raises(ValueError, match="4 joints but 5 actuators; pass an actuator_map"):
        PD([1.0] * 4, [0.1] * 4, layout, np.full(5, -1.0), np.ones(5))
    with pytest.raises(ValueError, match="actuator_map must be callable"):
        PD([1.0] * 4, [0.1] * 4, layout, np.full(5, -1.0), np.ones(5), actuator_map="wires")


def test_digger_ctc_refuses_an_actuator_space_model() -> None:
    import gymnasium as gym

    class FiveOutputs:
        n_outputs = 5

    env = gym.make("WireDiggerTrack-v0")
    with pytest.raises(ValueError, match=r"needs a joint-space model .* FiveOutputs has 5"):
        ComputedTorque.from_env(env, model=FiveOutputs())
    env.close()

"""Tests of the tool–soil model (fuzzy_envs.tasks.soil)."""

from __future__ import annotations

import numpy as np
import pytest

from fuzzy_envs.tasks.soil import (
    SoilParams,
    collected_soil_mass,
    soil_force,
    soil_force_magnitude,
    swept_volume,
)

PRESETS = [SoilParams.preset(n) for n in SoilParams.PRESETS]


@pytest.mark.parametrize("params", PRESETS, ids=SoilParams.PRESETS)
def test_zero_above_surface(params: SoilParams) -> None:
    f = soil_force(np.array([[0.2, 0.01], [0.0, 0.5]]), np.array([[0.3, -0.1], [1.0, 0.0]]), params)
    np.testing.assert_array_equal(f, 0.0)
    f3 = soil_force(np.array([0.1, 0.2, 0.3]), np.array([0.1, 0.0, -0.2]), params, surface_z=0.25)
    np.testing.assert_array_equal(f3, 0.0)


@pytest.mark.parametrize("params", PRESETS, ids=SoilParams.PRESETS)
@pytest.mark.parametrize("dim", [2, 3])
def test_force_opposes_velocity(params: SoilParams, dim: int) -> None:
    rng = np.random.default_rng(0)
    pos = np.concatenate([rng.uniform(-1, 1, (50, dim - 1)), rng.uniform(-0.2, -0.01, (50, 1))], axis=1)
    vel = rng.normal(0, 0.2, (50, dim))
    f = soil_force(pos, vel, params)
    cos = np.sum(f * vel, axis=1) / (np.linalg.norm(f, axis=1) * np.linalg.norm(vel, axis=1))
    np.testing.assert_allclose(cos, -1.0, atol=1e-12)
    assert np.all(np.linalg.norm(f, axis=1) > 0)
    np.testing.assert_array_equal(soil_force(pos[0], np.zeros(dim), params), 0.0)  # at rest: no push


@pytest.mark.parametrize("params", PRESETS, ids=SoilParams.PRESETS)
def test_grows_with_depth_and_speed(params: SoilParams) -> None:
    depths = np.linspace(0.0, 0.3, 31)
    mag = soil_force_magnitude(depths, 0.1, params)
    assert mag[0] == 0.0 and np.all(np.diff(mag) > 0)
    speeds = np.linspace(0.0, 1.0, 11)
    assert np.all(np.diff(soil_force_magnitude(0.05, speeds, params)) > 0)
    shallow = np.linalg.norm(soil_force([0.0, -0.02], [0.1, 0.0], params))
    deep = np.linalg.norm(soil_force([0.0, -0.10], [0.1, 0.0], params))
    assert deep > shallow > 0


def test_compacted_resists_more_than_loose() -> None:
    loose, compact = PRESETS
    assert soil_force_magnitude(0.05, 0.1, compact) > 2 * soil_force_magnitude(0.05, 0.1, loose)


def test_sample_is_deterministic_per_generator() -> None:
    base = SoilParams.preset("compacted")
    a = base.sample(np.random.default_rng(42), 0.3)
    b = base.sample(np.random.default_rng(42), 0.3)
    c = base.sample(np.random.default_rng(43), 0.3)
    assert a == b and a != c and a.name == "compacted"
    for name in ("bulk_density", "cohesion", "viscous_coeff"):
        assert 0.7 * getattr(base, name) <= getattr(a, name) <= 1.3 * getattr(base, name)
    assert base.sample(np.random.default_rng(0), 0.0) == base


def test_swept_volume_and_collected_mass() -> None:
    params = SoilParams()
    path = np.array([[0.0, 0.0], [0.0, -0.05], [0.2, -0.05], [0.2, 0.0]])  # plunge, drag 0.2 m, lift
    assert swept_volume(path, tool_width=0.1) == pytest.approx(0.1 * 0.05 * 0.2)
    assert collected_soil_mass(path, params, tool_width=0.1) == pytest.approx(1500.0 * 1e-3)
    assert collected_soil_mass(path, params, tool_width=0.1, capacity_m3=5e-4) == pytest.approx(0.75)
    path3 = np.array([[0.0, 0.0, 0.1], [0.3, 0.4, 0.1]])  # entirely above the surface
    assert swept_volume(path3) == 0.0


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: SoilParams.preset("clay"), "clay"),
        (lambda: SoilParams(cohesion=-1.0), "cohesion"),
        (lambda: SoilParams(friction_angle=2.0), "friction_angle"),
        (lambda: SoilParams().sample(np.random.default_rng(0), 1.5), "spread"),
        (lambda: SoilParams().sample(0, 0.1), "Generator"),
        (lambda: soil_force([0.0], [0.0], SoilParams()), "tip_pos"),
        (lambda: soil_force([0.0, -1.0], [0.0, 1.0, 0.0], SoilParams()), "tip_vel"),
        (lambda: soil_force([0.0, -1.0], [1.0, 0.0], SoilParams(), tool_width=0.0), "tool_width"),
        (lambda: swept_volume(np.zeros((1, 2))), "tip_path"),
    ],
)
def test_bad_input_raises(call, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        call()

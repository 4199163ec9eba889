"""Seed-001 reproduction: the data file contract (fast) and the quick reproduction (slow)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fuzzybench.id_data import CollectArgs, collect, load, prepare, save_npz_atomic


def test_collect_save_load_prepare(tmp_path: Path) -> None:
    data = collect(CollectArgs(duration=0.5, harmonic=True, random_seeds=(3,)))
    assert data["q"].shape == (1000, 4) and data["tau"].shape == (1000, 5)
    assert np.all(data["tension"] >= 0.0) and np.all(data["tau"][:, 2:] >= 0.0)
    path = save_npz_atomic(tmp_path / "id.npz", data)
    back = load(path)
    np.testing.assert_array_equal(back["q"], data["q"])
    q, _, qdd, tau = prepare(back, trim=50)
    assert q.shape == (2 * (500 - 2 - 100), 4) and tau.shape[1] == 5
    assert np.all(np.isfinite(qdd))
    assert not list(tmp_path.glob(".*.npz"))  # no temporary file left behind


def test_load_refuses_other_files(tmp_path: Path) -> None:
    path = tmp_path / "other.npz"
    np.savez(path, q=np.zeros(3))
    with pytest.raises(ValueError, match="not a wire-digger ID-data file"):
        load(path)


def test_collect_refuses_empty_plan() -> None:
    with pytest.raises(ValueError, match="nothing to collect"):
        collect(CollectArgs(harmonic=False, random_seeds=()))


@pytest.mark.slow
def test_quick_reproduction(tmp_path: Path) -> None:
    from fuzzybench.repro import paper001

    res = paper001.run(tmp_path, quick=True)
    assert (tmp_path / "report.md").exists() and (tmp_path / "fig6_validation_torques.png").exists()
    for key in ("nrmse_fuzzy", "nrmse_residual", "nrmse_nominal", "nrmse_paper_style", "nrmse_paper_style_residual"):
        assert len(res[key]) == 5 and np.all(np.isfinite(res[key]))
    assert len(res["ablation"]) == len(paper001.VARIANTS) and len(res["weight_diagnostics"]) == 5
    assert all((tmp_path / f"fig6_{a.replace(' ', '')}.png").exists() for a in paper001.ACTUATORS)
    for lag in res["filter"].values():  # forward-backward filtering: no phase lag
        assert all(abs(v) <= 1 for v in lag["lag_samples"])
    rows = {(r["condition"], r["controller"]): r for r in res["control"]}
    for r in rows.values():
        assert not r["failed"] and min(r["min_tension_N"]) >= 0.0  # wires never push
    fb = rows[("track", "feedback only (PD + robust)")]
    fz = rows[("track", "fuzzy model + feedback")]
    assert np.mean(fz["rms_error_rad"]) < np.mean(fb["rms_error_rad"])
    assert np.mean(fz["model_share"]) > 0.5


def test_validation_references_are_the_seeds_kind() -> None:
    from fuzzybench.id_data import validation_references

    refs = validation_references()
    assert set(refs) == {"sinusoidal", "periodic"}
    for ref in refs.values():
        q = np.array([ref(t)[0] for t in np.linspace(0.0, 8.0, 41)])
        assert q.shape == (41, 4) and np.all(np.isfinite(q))
    per = refs["periodic"]
    np.testing.assert_allclose(per(1.3)[0], per(1.3 + 4.0)[0], atol=1e-12)  # period 4 s

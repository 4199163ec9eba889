"""Tests of the seed-003 reproduction (fuzzybench/repro/paper003.py) and of the seed's claim."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from fuzzy_envs.evaluation import Trajectory
from fuzzybench.repro import paper003
from fuzzybench.repro.common import write_json_atomic


def _traj(t: np.ndarray, e: np.ndarray) -> Trajectory:
    z = np.zeros_like(e)
    return Trajectory(t=t, q=z, q_ref=e, error=e, action=z, applied=z, saturated=z.astype(bool),
                      compute_s=np.zeros(len(t)), rewards=np.zeros(len(t)))  # fmt: skip


def test_steady_state_error_is_mean_abs_error_over_the_last_0_2_s() -> None:
    t = np.arange(1, 2001) * 1e-3
    e = np.stack([np.where(t > 1.8, -0.01, 1.0), np.where(t > 1.8, 0.02, 0.0)], axis=1)
    np.testing.assert_allclose(paper003.steady_state_error(_traj(t, e)), [0.01, 0.02])
    with pytest.raises(ValueError, match="empty"):
        paper003.steady_state_error(_traj(np.zeros(0), np.zeros((0, 2))))


def test_run_rejects_bad_arguments(tmp_path: Path) -> None:
    with pytest.raises(TypeError, match="out"):
        paper003.run(3, quick=True)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="quick"):
        paper003.run(tmp_path, quick="yes")  # type: ignore[arg-type]


def test_small_run_writes_report_figures_and_results(tmp_path: Path) -> None:
    res = paper003._run(tmp_path, True, payloads=(0.0,), n_trials=2, trial_payloads=(0.0,),
                        trial_references=("ramp",), duration=0.4)  # fmt: skip
    for name in ("report.md", "paper003.csv", "paper003_trials.csv", "fig_step_link1.png", "fig_ramp_link2.png",
                 "fig_sinusoid_link1.png", "fig_learning_trials.png", "rule_table_initial.png",
                 "rule_table_ramp_payload0kg_after2.json", "rule_table_ramp_payload0kg_after2.png"):  # fmt: skip
        assert (tmp_path / name).stat().st_size > 0, name
    assert res["paper_numbers"].startswith("none")
    assert res["units"]["ss_error"] == "rad"
    assert len(res["episodes"]) == 3 * 3 + 2  # 3 references × 1 payload × 3 controllers + 2 ablations
    assert set(res["steady_state_claim"]["cases"]) == {
        f"{r}_payload0kg_joint{j}" for r in ("step", "ramp") for j in (1, 2)
    }
    trial = res["trials"][0]
    assert len(trial["rms_full_rad_per_trial"]) == 2 and not any(trial["failed"])
    write_json_atomic(tmp_path / "results.json", res)
    assert json.loads((tmp_path / "results.json").read_text())["paper"] == "003"
    assert "no numbers" in (tmp_path / "report.md").read_text()


def _claim(payloads: tuple[float, ...]) -> dict:
    rows = [paper003._episode(factory, ref, p, paper003.DURATION_S, name)[0]
            for ref in paper003.CLAIM_REFERENCES for p in payloads
            for name, factory in paper003.CONTROLLERS.items()]  # fmt: skip
    return paper003._claims(rows, paper003.CLAIM_REFERENCES, payloads)


def test_sofc_steady_state_error_below_fixed_rule_and_pd_at_0_and_4_kg() -> None:
    claim = _claim((0.0, 4.0))
    assert claim["holds_everywhere"], claim["failures"]
    ramp = claim["cases"]["ramp_payload4kg_joint1"]
    assert ramp["SOFC_rad"] < 0.01 * ramp["PD_rad"]  # the learned table removes the ramp's lag


@pytest.mark.slow
def test_sofc_steady_state_claim_for_every_payload_0_to_4_kg() -> None:
    claim = _claim(paper003.PAYLOADS_KG)
    assert claim["holds_everywhere"], claim["failures"]


@pytest.mark.slow
def test_full_reproduction(tmp_path: Path) -> None:
    res = paper003.run(tmp_path, quick=False)
    assert res["steady_state_claim"]["holds_everywhere"]
    ramp = [t for t in res["trials"] if t["reference"] == "ramp"]
    assert all(t["rms_improved"] for t in ramp)

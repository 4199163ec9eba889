"""Seed-004 reproduction module (``fuzzybench/repro/paper004.py``) in its quick mode.

One quick run (10 s episodes: nominal, 0.5 kg payload, CTC with a 20 % mass error, AFC without
adaptation) is shared by the tests. The claim checks are physics and can fail.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from fuzzybench.repro import paper004


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any]]:
    out = tmp_path_factory.mktemp("paper004")
    return out, paper004.run(out, quick=True)


def _row(res: dict[str, Any], condition: str, controller: str) -> dict[str, Any]:
    return next(r for r in res["rows"] if r["condition"] == condition and r["controller"] == controller)


def test_result_is_strict_json_with_units_and_paper_values(quick_run: tuple[Path, dict[str, Any]]) -> None:
    _, res = quick_run
    text = json.dumps(res, allow_nan=False)
    assert json.loads(text)["paper"] == "004"
    assert res["quick"] is True and "60 s" in res["quick_note"]
    assert res["units"]["l2_deg"] == "deg" and res["units"]["peak_input"] == "N·m"
    assert res["paper_values"]["l2_deg"] == {"CTC": 0.3421, "AFC": 0.4272}
    assert _row(res, "nominal", "AFC")["paper_l2_deg"] == 0.4272
    assert _row(res, "nominal", "CTC")["paper_l2_deg"] == 0.3421
    assert res["plant"]["realism"] == "paper" and res["plant"]["velocity_estimate"] == "difference"
    assert res["plant"]["encoder_counts_per_rev"] == [1_024_000, 655_360]


def test_total_l2_is_the_root_sum_of_the_joint_values(quick_run: tuple[Path, dict[str, Any]]) -> None:
    _, res = quick_run
    for r in res["rows"]:
        assert r["l2_deg"] == pytest.approx((r["l2_deg_j1"] ** 2 + r["l2_deg_j2"] ** 2) ** 0.5, rel=1e-9)


def test_seed_claims_on_the_paper_plant(quick_run: tuple[Path, dict[str, Any]]) -> None:
    """Both track, AFC within the issue's 0.5°, torques inside 150 / 15 N·m, adaptation matters."""
    _, res = quick_run
    afc, ctc = _row(res, "nominal", "AFC"), _row(res, "nominal", "CTC")
    assert afc["l2_deg"] <= 0.5
    assert ctc["l2_deg"] < 0.5
    assert afc["within_torque_limits"] and ctc["within_torque_limits"]
    assert _row(res, "nominal", "AFC, adaptation off")["l2_deg"] > 2 * afc["l2_deg"]
    assert res["claims"]["afc_l2_le_0p5_deg"] and res["claims"]["parameters_bounded"]


def test_payload_unknown_to_ctc_degrades_ctc_more(quick_run: tuple[Path, dict[str, Any]]) -> None:
    _, res = quick_run
    afc, ctc = _row(res, "payload 0.5 kg", "AFC"), _row(res, "payload 0.5 kg", "CTC")
    assert ctc["l2_deg"] > 1.5 * _row(res, "nominal", "CTC")["l2_deg"]
    assert afc["l2_deg"] < 0.5 and afc["within_torque_limits"]


def test_estimates_and_timing_are_reported(quick_run: tuple[Path, dict[str, Any]]) -> None:
    _, res = quick_run
    est = res["estimates_fig44"]
    assert set(est) == {"F1", "F2", "G⁻¹11", "G⁻¹12", "G⁻¹22"}
    assert est["G⁻¹22"]["rms_true"] == pytest.approx(0.102, rel=1e-6)  # M22 of the seed model is constant
    assert res["boundedness"]["min_eig_ginv_rules"] > 0
    assert res["afc_predict_timing_us"]["median"] > 0  # reported, not bounded: the machine is shared


def test_report_csv_and_plots_written(quick_run: tuple[Path, dict[str, Any]]) -> None:
    out, res = quick_run
    for name in res["files"]:
        assert (out / name).is_file() and (out / name).stat().st_size > 0, name
    report = (out / "report.md").read_text()
    assert "QUICK mode" in report and "| condition |" in report and "0.4272" in report


@pytest.mark.parametrize(("out", "quick", "bad"), [("x", True, "out"), (Path("x"), 1, "quick")])
def test_bad_arguments_raise(out: Any, quick: Any, bad: str) -> None:
    with pytest.raises(TypeError, match=bad):
        paper004.run(out, quick=quick)


def test_required_torques_explain_the_2kg_saturation(quick_run: tuple[Path, dict[str, Any]]) -> None:
    """Inverse dynamics of the plant's own model along q_d: inside the limits nominally (SPEC: ≈ 76 and
    7 N·m), beyond joint 2's 15 N·m with 2 kg."""
    _, res = quick_run
    req = res["required_peak_torque_Nm"]
    assert req["nominal"] == pytest.approx([75.66, 6.90], abs=0.05)
    assert req["payload 0.5 kg"][1] < 15.0 < req["payload 2 kg"][1]

"""Seed-002 reproduction module (``fuzzybench/repro/paper002.py``) in its quick mode.

One quick run (4 s episodes, payload 0, ≈ 12 s) is shared by the tests. The claim check is
physics: it fails if the fuzzy PD does not beat the seed-gain PD on the seed-002 norm.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import pytest

from fuzzybench.repro import paper002


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any]]:
    out = tmp_path_factory.mktemp("paper002")
    return out, paper002.run(out, quick=True)


def test_result_is_strict_json_with_units(quick_run: tuple[Path, dict[str, Any]]) -> None:
    _, res = quick_run
    text = json.dumps(res, allow_nan=False)  # no NaN/inf, only JSON types
    assert json.loads(text)["paper"] == "002"
    assert res["quick"] is True and res["quick_note"]
    for key in ("paper002_norm", "rms", "max_error", "settling_time"):
        assert key in res["units"]
    assert len(res["rows"]) == 2 * len(paper002.TRAJECTORIES)  # PD and Fuzzy (no diagnostic in quick)
    assert len(res["ratios"]) == len(paper002.TRAJECTORIES)


def test_rows_hold_ours_and_the_papers_figures(quick_run: tuple[Path, dict[str, Any]]) -> None:
    _, res = quick_run
    row = next(r for r in res["rows"] if r["table"] == 3 and r["controller"] == "PD")
    assert (row["paper_norm_j1"], row["paper_max_error_j1"]) == (0.0170, 0.0281)
    assert (row["paper_norm_j2"], row["paper_max_error_j2"]) == (0.0269, 0.0435)
    fuzzy = next(r for r in res["rows"] if r["table"] == 3 and r["controller"] == "Fuzzy")
    assert (fuzzy["paper_norm_j1"], fuzzy["paper_max_error_j2"]) == (0.0124, 0.0364)
    table5 = next(r for r in res["rows"] if r["table"] == 5)
    assert table5["paper_norm_j1"] is None  # unreadable in the OCR
    for r in res["rows"]:
        assert r["metric_t0"] == pytest.approx(2.0)
        for j in (1, 2):
            norm, rms, mx = r[f"paper002_norm_j{j}"], r[f"rms_j{j}"], r[f"max_error_j{j}"]
            assert 0 < rms <= mx < 0.2  # tracking errors of the seed's order, no divergence
            # √Σe² = √N · RMS over the N = 2001 samples at 1 ms in [2 s, 4 s]
            assert norm == pytest.approx(rms * math.sqrt(2001), rel=1e-6)


def test_report_csv_and_plots_written(quick_run: tuple[Path, dict[str, Any]]) -> None:
    out, res = quick_run
    for name in res["files"]:
        assert (out / name).is_file() and (out / name).stat().st_size > 0, name
    report = (out / "report.md").read_text()
    assert "QUICK mode" in report and "| table |" in report


def test_fuzzy_norm_below_pd_on_both_joints(quick_run: tuple[Path, dict[str, Any]]) -> None:
    """The seed's claim on the quick setting: fuzzy √Σe² < PD's, joints 1 and 2, every reference."""
    _, res = quick_run
    by = {(r["trajectory"], r["controller"]): r for r in res["rows"]}
    for trajectory in paper002.TRAJECTORIES:
        for j in (1, 2):
            key = f"paper002_norm_j{j}"
            fz, pd_ = by[(trajectory, "Fuzzy")][key], by[(trajectory, "PD")][key]
            assert fz < pd_, f"{trajectory} joint {j}: fuzzy {fz:.4f} >= PD {pd_:.4f}"
    assert all(res["claims"]["norm_lower_both_joints"].values())


def test_rule_form_gives_the_same_numbers(quick_run: tuple[Path, dict[str, Any]]) -> None:
    _, res = quick_run
    check = res["rules_form_check"]
    assert check["same_missing_values"] is True
    assert check["max_abs_difference"] < 1e-6


def test_settling_is_measured_from_the_initial_error(quick_run: tuple[Path, dict[str, Any]]) -> None:
    _, res = quick_run
    for r in res["rows"]:
        for j in (1, 2):
            ts = r[f"settling_time_j{j}"]
            assert ts is not None and 0.1 < ts < 4.0  # a 10° start takes time to decay, but decays
            # a tighter band is reached later
            assert r[f"settling_time_0.25deg_j{j}"] >= ts >= r[f"settling_time_1deg_j{j}"]
            assert 0 < r[f"peak_input_j{j}"] <= 10.0 + 1e-6  # the ±10 V hardware limit


@pytest.mark.parametrize(("out", "quick", "bad"), [(123, True, "out"), (Path("x"), "yes", "quick")])
def test_bad_arguments_raise(out: Any, quick: Any, bad: str) -> None:
    with pytest.raises(TypeError, match=bad):
        paper002.run(out, quick=quick)

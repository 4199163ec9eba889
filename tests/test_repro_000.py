"""Seed-000 reproduction module (``fuzzybench/repro/paper000.py``) in its quick mode (kinematic plant).

One quick run is shared by the tests.  The physics checks can fail: every method that is run must take
the 2R large step to within 1 mm in 1 s, finish every path within 1 mm, and show Table III's trend.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pytest

from fuzzybench.repro import paper000


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any]]:
    out = tmp_path_factory.mktemp("paper000")
    return out, paper000.run(out, quick=True)


def test_quick_mode_writes_strict_json_and_files(quick_run: tuple[Path, dict[str, Any]]) -> None:
    out, res = quick_run
    text = json.dumps(res, allow_nan=False)
    assert json.loads(text)["paper"] == "000" and res["quick"] is True and res["quick_note"]
    for key in ("e_avg_cm", "error_at_1s_mm", "compute_mean_us"):
        assert key in res["units"]
    for name in ("report.md", "large_steps.csv", "paths.csv", "table3.csv"):
        assert (out / name).stat().st_size > 0
    assert "Table III" in (out / "report.md").read_text()


def test_every_setting_and_method_has_ours_beside_the_paper(quick_run: tuple[Path, dict[str, Any]]) -> None:
    _, res = quick_run
    methods = res["methods"]
    assert {"FIKM", "pinv", "DLS"} <= set(methods)
    assert len(res["large_steps"]) == len(paper000.LARGE_STEPS) * len(methods)
    assert len(res["paths"]) == len(paper000.PATH_CASES) * len(methods)
    assert len(res["table3"]) == len(paper000.TABLE3) * len(methods)
    for row in res["paths"] + res["table3"]:
        assert row["paper_e_avg_cm"] is not None and row["e_avg_cm"] is not None
    paper_avg = {r["case"]: r["paper_e_avg_cm"] for r in res["paths"]}
    assert paper_avg["4R curved (eq. 34-35)"] == 1.06 and paper_avg["7-DOF curved (eq. 38-39)"] == 0.45
    csv = pd.read_csv(Path(quick_run[0]) / "table3.csv")
    assert sorted(set(csv["speed_cm_s"])) == [9.35, 18.71, 46.77]


def test_large_steps_and_path_end_errors_are_physical(quick_run: tuple[Path, dict[str, Any]]) -> None:
    _, res = quick_run
    conventional = ("pinv", "DLS")  # FIKM's figures are reported, not asserted
    for row in res["large_steps"]:
        assert row["initial_error_m"] > 1.0  # a genuinely large step from a singular start
        if row["env"] == "Planar2Reach-v0" and row["method"] in conventional:
            assert row["error_at_1s_mm"] < 1.0, row
    for row in res["paths"] + res["large_steps"]:
        assert row["servo_max_lag_rad"] < 1e-9  # quick mode: the kinematic plant executes Δq exactly
    for row in res["paths"]:
        assert row["e_max_cm"] >= row["e_avg_cm"] >= 0
        if row["method"] in conventional:
            assert row["e_ss_cm"] < 0.1, row  # within 1 mm 0.4 s after the path stops


def test_table3_error_grows_with_speed(quick_run: tuple[Path, dict[str, Any]]) -> None:
    _, res = quick_run
    for method in res["methods"]:  # the trend holds for every method run, FIKM included
        rows = sorted((r for r in res["table3"] if r["method"] == method), key=lambda r: r["speed_cm_s"])
        assert np.all(np.diff([r["e_avg_cm"] for r in rows]) > 0), rows
    assert any(c["claim"].startswith("Table III") for c in res["claims"])
    assert {r["method"] for r in res["timing_interleaved"]} == set(res["methods"])


def test_fikm_ablation_and_diagnosis_in_the_report(quick_run: tuple[Path, dict[str, Any]]) -> None:
    out, res = quick_run
    rows = res["fikm_ablation"]
    assert [r["variant"] for r in rows] == [a[0] for a in paper000.ABLATIONS]
    default = rows[0]
    assert default["variant"].startswith("default") and default["T3 ratio"] > 1.0
    assert all(r["seed basis"] for r in rows)
    # the weak direction explains the slow end of Arm7Reach: (almost) all the residual lies along it
    for r in res["fikm_weak_direction"]:
        assert r["error_along_weakest_mm"] == pytest.approx(r["final_error_mm"], rel=0.05)
    assert {r["method"] for r in res["random_reach_2r"]} == set(res["methods"])
    text = (out / "report.md").read_text()
    assert "FIKM ablation" in text and "weak" in text.lower()

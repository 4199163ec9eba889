"""The benchmark sweep: local and Ray executors give identical tables; bad names are refused."""

from __future__ import annotations

import sys
from pathlib import Path

import pandas as pd
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))

import benchmark


def _tasks() -> list[benchmark.Task]:
    kw = {"duration": 0.05}
    return [
        benchmark.Task("PD", "nominal", "ScaraTrack-v0", kw, (0, 1)),
        benchmark.Task("CTC", "plant ±20 %", "ScaraTrack-v0", {"plant_perturbation": 0.2, **kw}, (0, 1)),
    ]


def _table(results: list) -> pd.DataFrame:
    return pd.concat([df for df, _ in results], ignore_index=True).drop(columns=["compute_mean_us", "compute_p99_us"])


def test_local_processes_equal_serial() -> None:
    serial = _table(benchmark.execute(_tasks(), "local", 1))
    parallel = _table(benchmark.execute(_tasks(), "local", 2))
    pd.testing.assert_frame_equal(serial, parallel)
    assert len(serial) == 4


def test_ray_executor_equals_local() -> None:
    pytest.importorskip("ray")
    local = _table(benchmark.execute(_tasks(), "local", 1))
    ray_table = _table(benchmark.execute(_tasks(), "ray", 2))
    pd.testing.assert_frame_equal(local, ray_table)


def test_bootstrap_ci_and_iqm() -> None:
    import numpy as np

    lo, hi = benchmark.bootstrap_ci(np.array([1.0, 2.0, 3.0, 4.0, 5.0]))
    assert lo < 3.0 < hi
    assert benchmark.iqm(np.array([0.0, 1.0, 2.0, 3.0, 100.0])) == pytest.approx(2.0)


def test_unknown_names_are_refused(tmp_path: Path) -> None:
    with pytest.raises(SystemExit):
        benchmark.main(["--policies", "NoSuchPolicy", "--out", str(tmp_path)])
    with pytest.raises(SystemExit):
        benchmark.main(["--envs", "NoSuchEnv-v0", "--out", str(tmp_path)])
    with pytest.raises(SystemExit, match="unknown executor"):
        benchmark.execute(_tasks(), "dask", 1)

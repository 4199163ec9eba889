"""fuzzybench is a package of the installed project: it imports without scripts/ on the path, the
``fuzzy-envs`` command line runs, and the layers import only downwards (fuzzy_envs → agents,
baselines → fuzzybench → scripts)."""

from __future__ import annotations

import ast
import re
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from fuzzybench import cli

ROOT = Path(__file__).resolve().parents[1]
MODULES = ["fuzzybench", "fuzzybench.policies", "fuzzybench.benchmark", "fuzzybench.id_data", "fuzzybench.repro",
           "fuzzybench.train", "fuzzybench.cli", *(f"fuzzybench.repro.paper{p}" for p in ("000", "001", "002", "003",
                                                                                          "004"))]


def _run(args: list[str], cwd: Path) -> subprocess.CompletedProcess[str]:
    """A fresh interpreter in ``cwd`` (not the checkout, so only the installed project is importable)."""
    return subprocess.run([sys.executable, *args], cwd=cwd, capture_output=True, text=True, timeout=300)


def test_imports_without_scripts_on_the_path(tmp_path: Path) -> None:
    code = (
        "import importlib, sys\n"
        f"for name in {MODULES!r}:\n"
        "    importlib.import_module(name)\n"
        "assert not [p for p in sys.path if p.rstrip('/').endswith('scripts')], sys.path\n"
        "leaked = sorted({'benchmark', 'policies', 'repro', 'collect_id_data'} & set(sys.modules))\n"
        "assert not leaked, leaked\n"
        "print('ok')\n"
    )
    res = _run(["-c", code], tmp_path)
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip().endswith("ok")


def test_fuzzy_envs_help(tmp_path: Path) -> None:
    res = _run(["-m", "fuzzybench.cli", "--help"], tmp_path)
    assert res.returncode == 0, res.stderr
    for name in cli.COMMANDS:
        assert name in res.stdout
    console = Path(sys.executable).with_name("fuzzy-envs")
    if console.is_file():  # the console script of `pip install -e .`
        res = subprocess.run([str(console), "--help"], cwd=tmp_path, capture_output=True, text=True, timeout=120)
        assert res.returncode == 0 and "collect-id-data" in res.stdout, res.stderr


@pytest.mark.parametrize("name", list(cli.COMMANDS))
def test_every_command_parses_its_flags(name: str, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        cli.main([name, "--help"])
    assert exc.value.code == 0
    assert cli.COMMANDS[name].description.split(":")[0] in capsys.readouterr().out.replace("\n", " ")


def test_script_and_console_command_give_the_same_table(tmp_path: Path) -> None:
    """``scripts/evaluate.py`` and ``fuzzy-envs evaluate`` run the same function: the same table."""
    flags = ["--policy", "PD", "--env", "ScaraTrack-v0", "--kw", "duration=0.05", "--seeds", "0", "1"]
    assert _run([str(ROOT / "scripts" / "evaluate.py"), *flags, "--out", str(tmp_path / "a")], tmp_path).returncode == 0
    assert cli.main(["evaluate", *flags, "--out", str(tmp_path / "b")]) == 0
    timing = ["compute_mean_us", "compute_p99_us"]
    tables = [pd.read_csv(tmp_path / d / "results.csv").drop(columns=timing) for d in ("a", "b")]
    pd.testing.assert_frame_equal(*tables)


def test_bad_input_is_refused(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        cli.main(["reproduce", "--paper", "999"])
    assert exc.value.code == 2 and "unknown paper" in capsys.readouterr().err
    with pytest.raises(SystemExit, match="unknown policy 'Nope'"):
        cli.main(["evaluate", "--policy", "Nope", "--env", "ScaraTrack-v0"])
    assert cli.main(["train", "--algo", "dqn9", "--env", "Planar2Track-v0"]) == 2
    assert "unknown algo 'dqn9'" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        cli.main(["no-such-command"])


# --- layers -------------------------------------------------------------------------------------------------------


def _imported_roots(path: Path) -> set[str]:
    """Top-level names of every absolute import in ``path`` (at any depth, so function-level imports count)."""
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out.update(a.name.split(".")[0] for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
            out.add(node.module.split(".")[0])
    return out


@pytest.mark.parametrize(("package", "forbidden"), [
    ("fuzzy_envs", {"agents", "baselines", "fuzzybench"}),
    ("agents", {"baselines", "fuzzybench"}),
    ("baselines", {"agents", "fuzzybench"}),
    ("fuzzybench", {"benchmark", "policies", "repro", "collect_id_data", "scripts"}),
])
def test_layers_import_downwards_only(package: str, forbidden: set[str]) -> None:
    bad = {str(f.relative_to(ROOT)): sorted(_imported_roots(f) & forbidden) for f in (ROOT / package).rglob("*.py")}
    assert not {k: v for k, v in bad.items() if v}


def test_no_import_path_manipulation() -> None:
    """No file of ours edits the import path (``sys.path``) or sets ``PYTHONPATH``: the installed project is found."""
    pattern = re.compile(r"\bsys\.path\b|PYTHON" + "PATH")
    this = Path(__file__).resolve()
    files = [f for d in ("scripts", "tests", "fuzzybench", "models", "fuzzy_envs", "agents", "baselines")
             for f in (ROOT / d).rglob("*.py") if f.resolve() != this]
    hits = [f"{f.relative_to(ROOT)}:{n}" for f in files
            for n, line in enumerate(f.read_text(encoding="utf-8").splitlines(), 1) if pattern.search(line)]
    assert not hits


def test_jsonable_gives_strict_json() -> None:
    import json

    import numpy as np

    from fuzzy_envs.io import jsonable

    data = {1: np.array([1.0, np.nan]), "t": (np.float64(np.inf), np.int64(3), np.bool_(True)), "s": "x"}
    assert json.dumps(jsonable(data), allow_nan=False) == '{"1": [1.0, null], "t": [null, 3, true], "s": "x"}'

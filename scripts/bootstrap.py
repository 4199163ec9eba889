"""Set up a virtualenv and run the project's main job or its tests — needs only python3.

    python3 scripts/bootstrap.py report   # venv + install + benchmark report (results/benchmark)
    python3 scripts/bootstrap.py test     # venv + install + the test suite (slow tests excluded)

The venv lives in ``.venv`` (``FUZZY_ENVS_VENV`` overrides). torch is pinned to 2.13.0, the CPU
build this project's machines carry on disk (pip's find-links); elsewhere pip may fetch a larger
CUDA build of the same version. The install is skipped when the venv already holds this exact
pyproject.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
VENV = Path(os.environ.get("FUZZY_ENVS_VENV", ROOT / ".venv"))
TORCH = "torch==2.13.0"
TEST_CMD = ["-m", "pytest", "-m", "not slow", "-q"]
REPORT_CMD = ["scripts/benchmark.py", "--quick", "--out", "results/benchmark"]


def python() -> Path:
    return VENV / ("Scripts/python.exe" if os.name == "nt" else "bin/python")


def run(cmd: list[str]) -> None:
    print("+", " ".join(cmd), flush=True)
    subprocess.run(cmd, cwd=ROOT, check=True)


def setup() -> None:
    stamp = VENV / ".fuzzy_envs_installed"
    marker = (ROOT / "pyproject.toml").read_text()
    if stamp.exists() and stamp.read_text() == marker:
        return
    if not python().exists():
        run([sys.executable, "-m", "venv", str(VENV)])
    pip = [str(python()), "-m", "pip", "install", "-q", "--disable-pip-version-check"]
    run([*pip, "--upgrade", "pip"])
    run([*pip, TORCH])
    run([*pip, "-e", ".[rl,dev]"])
    stamp.write_text(marker)


def main() -> int:
    job = sys.argv[1] if len(sys.argv) > 1 else "test"
    if job not in ("report", "test", "setup"):
        print(f"usage: bootstrap.py report|test|setup (got {job!r})", file=sys.stderr)
        return 2
    setup()
    extra = sys.argv[2:]
    if job == "report":
        run([str(python()), *REPORT_CMD, *extra])
    elif job == "test":
        run([str(python()), *TEST_CMD, *extra])
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

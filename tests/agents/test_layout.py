"""The controller layer's layout rules, read from the source (no import needed).

* ``agents`` and the classical baselines import nothing of this repo but ``fuzzy_envs`` (and,
  for ``agents``, themselves) — DESIGN.md's one dependency rule;
* no import cycle inside ``agents``, counting imports inside functions too, so a cycle cannot hide
  behind a function-level import.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
OURS = ("agents", "baselines", "fuzzy_envs", "scripts", "models")


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path) -> set[str]:
    """Every module of this repo that ``path`` imports, at any depth of the file."""
    out: set[str] = set()
    package = _module_name(path) if path.name == "__init__.py" else _module_name(path).rpartition(".")[0]
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*up, base] if base else up)
            out.add(base)
            out.update(f"{base}.{a.name}" for a in node.names)
    return {m for m in out if m.split(".")[0] in OURS}


def _graph(package: str) -> dict[str, set[str]]:
    files = sorted((ROOT / package).rglob("*.py"))
    modules = {_module_name(f): f for f in files}
    return {name: {m for m in _imports(f) if m in modules and m != name} for name, f in modules.items()}


@pytest.mark.parametrize(
    ("paths", "allowed"),
    [
        (["agents"], ("agents", "fuzzy_envs")),
        (["baselines/joint_control.py", "baselines/ik.py"], ("fuzzy_envs",)),
        (["fuzzy_envs/controller.py", "fuzzy_envs/policy.py", "fuzzy_envs/validation.py"], ("fuzzy_envs",)),
    ],
)
def test_controllers_depend_on_fuzzy_envs_only(paths: list[str], allowed: tuple[str, ...]) -> None:
    files = [f for p in paths for f in ((ROOT / p).rglob("*.py") if (ROOT / p).is_dir() else [ROOT / p])]
    bad = {str(f.relative_to(ROOT)): sorted(m for m in _imports(f) if m.split(".")[0] not in allowed) for f in files}
    assert not {k: v for k, v in bad.items() if v}


def test_no_import_cycle_in_agents() -> None:
    graph = _graph("agents")

    def visit(node: str, stack: list[str], done: set[str]) -> None:
        if node in stack:
            raise AssertionError(f"import cycle: {' -> '.join([*stack[stack.index(node):], node])}")
        if node in done:
            return
        for nxt in sorted(graph.get(node, ())):
            if not nxt.startswith(node + "."):  # a package importing its own submodules is no cycle
                visit(nxt, [*stack, node], done)
        done.add(node)

    done: set[str] = set()
    for name in sorted(graph):
        visit(name, [], done)

"""Read rl-baselines3-zoo hyperparameter files (``hyperparams/<algo>.yml``) without extra packages.

The zoo reads its files with ``yaml.safe_load`` (PyYAML, YAML 1.1). PyYAML is not a hard
dependency of this project (it is in the ``rl``/``dev`` extras), so :func:`load_yaml` uses it
when it is importable and otherwise parses the subset of YAML the zoo's files use, with PyYAML's
scalar rules so both readings agree:

* block mappings by indentation, block sequences (``- item``; an item may be ``name:`` followed
  by a nested mapping, or ``name: {}``), flow sequences of scalars ``[a, b]`` and ``{}``;
* scalars: ``null``/``~``, booleans (``true``/``True``/``yes``/``on``/… as YAML 1.1),
  integers, floats **with a dot** (``1.0e-3``; PyYAML reads ``1e-3`` as a *string*, which is why
  the zoo writes ``!!float 1e-3``), the tags ``!!float``/``!!int``/``!!str``, quoted strings;
* ``#`` comments. Anchors, aliases, multi-line strings and flow mappings with content raise
  :class:`ValueError` naming the line (write them out instead).
"""

from __future__ import annotations

import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

_INT = re.compile(r"^[-+]?(0|[1-9][0-9_]*)$")
_FLOAT = re.compile(r"^[-+]?([0-9][0-9_]*)?\.[0-9_]*([eE][-+][0-9]+)?$")
_TRUE = {"true", "True", "TRUE", "yes", "Yes", "YES", "on", "On", "ON"}
_FALSE = {"false", "False", "FALSE", "no", "No", "NO", "off", "Off", "OFF"}
_NULL = {"null", "Null", "NULL", "~", ""}


def load_yaml(path: str | Path) -> Any:
    """The content of a YAML file: ``yaml.safe_load`` if PyYAML is installed, else :func:`parse_yaml`."""
    text = Path(path).read_text(encoding="utf-8")
    try:
        import yaml  # type: ignore[import-untyped]
    except ImportError:
        return parse_yaml(text, source=str(path))
    return yaml.safe_load(text)


def _strip_comment(line: str) -> str:
    quote = None
    for i, ch in enumerate(line):
        if quote:
            if ch == quote:
                quote = None
        elif ch in "'\"":
            quote = ch
        elif ch == "#" and (i == 0 or line[i - 1] in " \t"):
            return line[:i].rstrip()
    return line.rstrip()


def _split_flow(body: str) -> list[str]:
    items, depth, quote, cur = [], 0, None, ""
    for ch in body:
        if quote:
            quote = None if ch == quote else quote
        elif ch in "'\"":
            quote = ch
        elif ch in "[(":
            depth += 1
        elif ch in "])":
            depth -= 1
        elif ch == "," and depth == 0:
            items.append(cur.strip())
            cur = ""
            continue
        cur += ch
    if cur.strip():
        items.append(cur.strip())
    return items


def scalar(token: str, where: str = "") -> Any:
    """One YAML 1.1 scalar as PyYAML's ``safe_load`` reads it (see the module docstring)."""
    tok = token.strip()
    if tok.startswith(("&", "*", "|", ">")):
        raise ValueError(f"{where}: anchors, aliases and block strings are not supported, got {tok!r}")
    if tok.startswith("!!"):
        tag, _, rest = tok.partition(" ")
        rest = rest.strip().strip("'\"")
        conv: dict[str, Callable[[str], Any]] = {
            "!!float": float,
            "!!int": int,
            "!!str": str,
            "!!bool": _TRUE.__contains__,
        }
        if tag not in conv:
            raise ValueError(f"{where}: unsupported tag {tag!r}; allowed: {sorted(conv)}")
        return conv[tag](rest)
    if len(tok) >= 2 and tok[0] == tok[-1] and tok[0] in "'\"":
        return tok[1:-1]
    if tok.startswith("["):
        if not tok.endswith("]"):
            raise ValueError(f"{where}: unterminated flow sequence {tok!r}")
        return [scalar(t, where) for t in _split_flow(tok[1:-1])]
    if tok.startswith("{"):
        if tok.replace(" ", "") != "{}":
            raise ValueError(f"{where}: flow mappings with content are not supported, got {tok!r}")
        return {}
    if tok in _NULL:
        return None
    if tok in _TRUE:
        return True
    if tok in _FALSE:
        return False
    if _INT.match(tok):
        return int(tok.replace("_", ""))
    if _FLOAT.match(tok) and any(c.isdigit() for c in tok):
        return float(tok.replace("_", ""))
    if tok in (".inf", "+.inf", ".Inf"):
        return float("inf")
    if tok in ("-.inf", "-.Inf"):
        return float("-inf")
    return tok


def _split_key(content: str, where: str) -> tuple[str, str] | None:
    """``key: value`` → (key, value); ``None`` if the line is not a mapping entry."""
    quote = None
    for i, ch in enumerate(content):
        if quote:
            quote = None if ch == quote else quote
        elif ch in "'\"" and i == 0:
            quote = ch
        elif ch == ":" and (i + 1 == len(content) or content[i + 1] in " \t"):
            key = content[:i].strip().strip("'\"")
            if not key:
                raise ValueError(f"{where}: empty mapping key")
            return key, content[i + 1 :].strip()
    return None


def parse_yaml(text: str, source: str = "<string>") -> Any:
    """Parse the zoo's YAML subset (module docstring); errors name ``source`` and the line."""
    lines: list[tuple[int, str, int]] = []
    for no, raw in enumerate(text.splitlines(), start=1):
        if "\t" in raw[: len(raw) - len(raw.lstrip())]:
            raise ValueError(f"{source}:{no}: tabs are not allowed for indentation")
        stripped = _strip_comment(raw)
        if stripped.strip() and stripped.strip() not in ("---", "..."):
            lines.append((len(stripped) - len(stripped.lstrip()), stripped.strip(), no))
    if not lines:
        return None
    value, pos = _block(lines, 0, lines[0][0], source)
    if pos != len(lines):
        raise ValueError(f"{source}:{lines[pos][2]}: unexpected indentation")
    return value


def _block(lines: list[tuple[int, str, int]], pos: int, indent: int, src: str) -> tuple[Any, int]:
    if lines[pos][1].startswith("- ") or lines[pos][1] == "-":
        return _sequence(lines, pos, indent, src)
    return _mapping(lines, pos, indent, src)


def _value_after(
    lines: list[tuple[int, str, int]], pos: int, indent: int, rest: str, src: str, no: int
) -> tuple[Any, int]:
    """The value of ``key: rest`` at ``lines[pos - 1]``: inline, or a nested block."""
    if rest:
        return scalar(rest, f"{src}:{no}"), pos
    if pos < len(lines) and (lines[pos][0] > indent or (lines[pos][0] == indent and lines[pos][1].startswith("-"))):
        return _block(lines, pos, lines[pos][0], src)
    return None, pos


def _mapping(lines: list[tuple[int, str, int]], pos: int, indent: int, src: str) -> tuple[dict[str, Any], int]:
    out: dict[str, Any] = {}
    while pos < len(lines) and lines[pos][0] == indent:
        _, content, no = lines[pos]
        kv = _split_key(content, f"{src}:{no}")
        if kv is None or content.startswith("- "):
            raise ValueError(f"{src}:{no}: expected 'key: value', got {content!r}")
        key, rest = kv
        if key in out:
            raise ValueError(f"{src}:{no}: duplicate key {key!r}")
        out[key], pos = _value_after(lines, pos + 1, indent, rest, src, no)
    if pos < len(lines) and lines[pos][0] > indent:
        raise ValueError(f"{src}:{lines[pos][2]}: unexpected indentation")
    return out, pos


def _sequence(lines: list[tuple[int, str, int]], pos: int, indent: int, src: str) -> tuple[list[Any], int]:
    out: list[Any] = []
    while pos < len(lines) and lines[pos][0] == indent and (lines[pos][1] == "-" or lines[pos][1].startswith("- ")):
        _, content, no = lines[pos]
        item = content[1:].strip()
        kv = _split_key(item, f"{src}:{no}") if item else None
        if kv is None:
            out.append(scalar(item, f"{src}:{no}"))
            pos += 1
            continue
        key, rest = kv  # "- name:" opens a mapping item whose first key is on the dash line
        item_indent = indent + 2  # the column of that key
        value, pos = _value_after(lines, pos + 1, item_indent, rest, src, no)
        item_map = {key: value}
        if pos < len(lines) and lines[pos][0] == item_indent and not lines[pos][1].startswith("- "):
            more, pos = _mapping(lines, pos, item_indent, src)
            item_map.update(more)
        out.append(item_map)
    return out, pos

"""Dotted paths into a scenario as a tree of dicts and lists: ``controller.eps_tau``, ``target[0]``.

A sweep's axes and draws name the scenario fields they set this way; :func:`check_value_type`
keeps a value in the type of the field it replaces.
"""

from __future__ import annotations

import json
import re
from typing import Any

from etg_drake.errors import ConfigError

_PATH_PART = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)(?:\[(\d+)\])?$")


def _split_path(path: str) -> list[str | int]:
    parts: list[str | int] = []
    for token in path.split("."):
        m = _PATH_PART.match(token)
        if m is None:
            raise ValueError(f"malformed path {path!r} (expected e.g. controller.eps_tau or target[0])")
        parts.append(m.group(1))
        if m.group(2) is not None:
            parts.append(int(m.group(2)))
    return parts


def get_path(tree: Any, path: str) -> Any:
    """The value at dotted ``path`` (``a.b[2]``) in nested dicts and lists; KeyError/IndexError if absent."""
    node = tree
    for part in _split_path(path):
        if isinstance(part, int):
            if not isinstance(node, list):
                raise KeyError(path)
            node = node[part]
        else:
            if not isinstance(node, dict) or part not in node:
                raise KeyError(path)
            node = node[part]
    return node


def set_path(tree: Any, path: str, value: Any) -> None:
    """Set the value at dotted ``path`` in place (the path must exist)."""
    parts = _split_path(path)
    node = tree
    for part in parts[:-1]:
        node = node[part]
    node[parts[-1]] = value


def check_value_type(field: str, old: Any, new: Any) -> Any:
    """``new`` in the type of the field's current value ``old`` (int → float allowed)."""
    if isinstance(old, bool):
        ok = isinstance(new, bool)
    elif isinstance(old, float | int):
        ok = isinstance(new, float | int) and not isinstance(new, bool)
        new = float(new) if ok and isinstance(old, float) else new
    elif isinstance(old, str):
        ok = isinstance(new, str)
    elif isinstance(old, list):
        ok = isinstance(new, list) and all(isinstance(v, float | int) for v in new)
    else:
        ok = False
    if not ok:
        raise ConfigError(field, f"expects a value like {json.dumps(old)}, got {json.dumps(new)}")
    return new


__all__ = ["check_value_type", "get_path", "set_path"]

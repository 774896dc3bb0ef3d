"""What the ``etg-drake`` subcommands share: the bad-input error (exit 2) and the checks of the paths
the commands write."""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from etg_drake.scenario import Scenario


class _BadInput(Exception):
    pass


def _check_writable(option: str, path: Path, *, directory: bool) -> None:
    """Raise :class:`_BadInput` unless ``path`` can be written as a directory (or as a file)."""
    if path.exists() and path.is_dir() != directory:
        what = "is a file; give a directory" if directory else "is a directory; give a file name"
        raise _BadInput(f"{option}: {path} {what}")
    existing = next((p for p in (path, *path.parents) if p.exists()), Path("."))
    if not existing.is_dir():
        raise _BadInput(f"{option}: {path} cannot be made: {existing} is a file, not a directory")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise _BadInput(f"{option}: {path} cannot be written: no write permission in {existing}")


def _prepare_out_dir(path: Path, overwrite: bool) -> Path:
    """An output directory that does not hold an earlier run (unless ``overwrite``)."""
    _check_writable("--out", path, directory=True)
    if path.exists() and any(path.iterdir()) and not overwrite:
        raise _BadInput(f"--out: {path} already holds files; choose another directory or pass --overwrite")
    path.mkdir(parents=True, exist_ok=True)
    return path


def _override_generator(scenario: Scenario, name: str | None) -> None:
    """``--generator NAME``: that generator with its defaults, unless the scenario already configures it."""
    if name and name != scenario.generator_name:
        scenario.generator = name
        scenario.validate()

"""What the ``etg-drake`` subcommands share: the bad-input error (exit 2) and the ``--out`` check."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from etg_drake.scenario import Scenario


class _BadInput(Exception):
    pass


def _prepare_out_dir(path: Path, overwrite: bool) -> Path:
    """An output directory that does not hold an earlier run (unless ``overwrite``)."""
    if path.exists() and any(path.iterdir()) and not overwrite:
        raise _BadInput(f"--out: {path} already holds files; choose another directory or pass --overwrite")
    path.mkdir(parents=True, exist_ok=True)
    return path


def _override_generator(scenario: Scenario, name: str | None) -> None:
    """``--generator NAME``: that generator with its defaults, unless the scenario already configures it."""
    if name and name != scenario.generator_name:
        scenario.generator = name
        scenario.validate()

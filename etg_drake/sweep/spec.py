"""A sweep: a base scenario and the axes that vary it, expanded into one scenario per run.

``SWEEP.yaml`` loads with ``yaml_load_typed`` (through :func:`load_sweep`) into
:class:`SweepSpec` and is validated at the boundary: a bad key or value raises
:class:`ConfigError` naming the field (``axes[1].field``, ``random.n``,
``base.controller.eps_tau``…).  Every key is optional:

    base:                     # a scenario (etg_drake.scenario.Scenario), keys as in SCENARIO.yaml
      duration: 12.0
    combine: product          # how the axis groups combine: product (default) or zip
    axes:
      - field: generator      # any scenario field by dotted path; [i] picks a vector entry
        values: [tg, etg]
      - field: controller.eps_tau
        grid: {start: 0.05, stop: 0.2, num: 4}
      - field: plant.tip_payload_mass   # axes of one group are zipped together
        group: case
        labels: [nominal, payload]
        values: [0.0, 0.5]
    random:                   # n random draws, each crossed with the axes' points
      n: 20
      seed: 1
      tasks: {}               # point-to-point tasks (draw_tasks); leave out for none
      uniform:                # any scalar field uniform in [low, high)
        - {field: plant.friction_scale, low: 0.5, high: 2.0}
    save_logs: false          # also keep each run's log.npz

:func:`etg_drake.sweep.expand.expand_runs` turns it into runs, each a valid
scenario before anything starts.  The scenario travels to a worker as
JSON text (which is YAML): pydrake objects do not pickle.
"""

# No `from __future__ import annotations`: yaml_load_typed reads the field types at run time.
import dataclasses
from pathlib import Path
from typing import Any

from etg_drake.errors import ConfigError
from etg_drake.params import load_params
from etg_drake.scenario import Scenario
from etg_drake.sweep.tasks import RANDOM_TASK_DURATION_S, TaskDraw

AxisValue = list[float] | float | int | bool | str
"""One point of an axis: a number, a flag, a name, or a vector (``target``, ``q0``, ``tau_max``…)."""

COMBINES = ("product", "zip")


@dataclasses.dataclass
class Grid:
    """``num`` evenly spaced values from ``start`` to ``stop`` (both included), like numpy's linspace."""

    start: float = 0.0
    stop: float = 1.0
    num: int = 2


@dataclasses.dataclass
class Axis:
    """One scenario field and the values it takes (``values`` or ``grid``, not both)."""

    field: str = ""
    """Dotted path into the scenario, e.g. ``controller.eps_tau``, ``plant.arm_mass_scale``,
    ``target`` or ``target[0]``."""
    values: list[AxisValue] = dataclasses.field(default_factory=list)
    grid: Grid | None = None
    labels: list[str] = dataclasses.field(default_factory=list)
    """Optional names of the points (as many as the values); shown in results as ``label``."""
    group: str = ""
    """Axes with the same non-empty group are zipped into one axis (equal lengths)."""


@dataclasses.dataclass
class UniformDraw:
    """A scalar scenario field drawn uniformly in [low, high)."""

    field: str = ""
    low: float = 0.0
    high: float = 1.0


@dataclasses.dataclass
class RandomSpec:
    n: int = 0
    """Number of draws (each crossed with every point of the axes)."""
    seed: int = 0
    """Seed of numpy's default Generator: the same seed gives the same runs."""
    tasks: TaskDraw | None = None
    uniform: list[UniformDraw] = dataclasses.field(default_factory=list)


@dataclasses.dataclass
class SweepSpec:
    """The content of SWEEP.yaml."""

    base: Scenario = dataclasses.field(default_factory=Scenario)
    combine: str = "product"
    axes: list[Axis] = dataclasses.field(default_factory=list)
    random: RandomSpec | None = None
    save_logs: bool = False
    """Keep every run's log.npz next to its metrics.json (off: a sweep of thousands stays small)."""

    def validate(self) -> None:
        """Raise :class:`ConfigError` naming the first bad field (also checks every expanded run)."""
        from etg_drake.sweep.expand import expand_runs  # expand imports this module

        expand_runs(self)


@dataclasses.dataclass
class RunSpec:
    """One run of a sweep."""

    id: str
    label: str
    values: dict[str, Any]
    """The axes' (and draws') values of this run, by dotted field path, in axis order."""
    scenario_json: str
    """The complete scenario as JSON (which is YAML): what the worker loads."""


def load_sweep(filename: str | Path | None = None, data: str | None = None) -> SweepSpec:
    """Load and validate SWEEP.yaml (file or string); :class:`ConfigError` names a bad field."""
    where = str(filename) if filename is not None else "<yaml>"
    try:
        return load_params(SweepSpec, filename=filename, data=data)
    except ConfigError:
        raise
    except (ValueError, TypeError) as err:  # yaml_load_typed's conversions of a wrongly typed value
        raise ConfigError(where, f"{type(err).__name__}: {err}") from None


def random_suite(n: int, seed: int, generators: tuple[str, ...] = ("tg", "etg")) -> SweepSpec:
    """The built-in random suite: ``n`` tasks of :func:`draw_tasks` (15 s each), each with every generator."""
    return SweepSpec(
        base=Scenario(duration=RANDOM_TASK_DURATION_S),
        axes=[Axis(field="generator", values=list(generators))],
        random=RandomSpec(n=n, seed=seed, tasks=TaskDraw()),
    )


__all__ = [
    "Axis",
    "Grid",
    "RandomSpec",
    "RunSpec",
    "SweepSpec",
    "UniformDraw",
    "load_sweep",
    "random_suite",
]

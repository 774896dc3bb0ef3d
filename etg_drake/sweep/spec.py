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

Each run's scenario is the base (as a dict) with the axis values set, loaded
again through :func:`etg_drake.scenario.load_scenario`, so every run is a
valid scenario before anything starts.  The scenario travels to a worker as
JSON text (which is YAML): pydrake objects do not pickle.
"""

# No `from __future__ import annotations`: yaml_load_typed reads the field types at run time.
import dataclasses
import itertools
import json
import math
import re
from pathlib import Path
from typing import Any

import numpy as np

from etg_drake.errors import ConfigError
from etg_drake.params import check_finite, check_positive, load_params
from etg_drake.scenario import Scenario, load_scenario

AxisValue = list[float] | float | int | bool | str
"""One point of an axis: a number, a flag, a name, or a vector (``target``, ``q0``, ``tau_max``…)."""

COMBINES = ("product", "zip")

RANDOM_TASK_DURATION_S = 15.0
"""Simulated time of the built-in random suite's runs."""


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
class TaskDraw:
    """Random point-to-point tasks: heading θ₀ and a target in an annulus around the start.

    q₀ is the base's with θ = θ₀; the target is (x₀ + ρ cos α, y₀ + ρ sin α, z) with ρ, α, z, θ₀
    uniform in their ranges (α in [0, 2π)); see :func:`draw_tasks`."""

    radius_min: float = 0.8
    radius_max: float = 2.8
    z_min: float = 0.3
    z_max: float = 0.3
    heading_min: float = -math.pi
    heading_max: float = math.pi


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


# ---------------------------------------------------------------- dotted paths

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


def _check_value_type(field: str, old: Any, new: Any) -> Any:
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


# ---------------------------------------------------------------- draws


def draw_tasks(n: int, seed: int, tasks: TaskDraw | None = None) -> list[tuple[float, float, float, float]]:
    """``n`` random point-to-point tasks ``(θ₀, ρ, α, z)`` from numpy's default Generator(``seed``).

    Per task, in this order: θ₀ uniform in [heading_min, heading_max) (default [−π, π)), ρ uniform in
    [radius_min, radius_max) (default [0.8, 2.8) m), α uniform in [0, 2π), and z uniform in
    [z_min, z_max] only when that range is not one value (default: z = 0.3 m, not drawn).  So task k
    does not depend on ``n``: a larger suite with the same seed starts with the smaller one.  The
    target is (x₀ + ρ cos α, y₀ + ρ sin α, z).  (The draw of issue 14's random suite.)
    """
    t = tasks or TaskDraw()
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        heading = float(rng.uniform(t.heading_min, t.heading_max))
        radius = float(rng.uniform(t.radius_min, t.radius_max))
        bearing = float(rng.uniform(0.0, 2.0 * math.pi))
        z = float(rng.uniform(t.z_min, t.z_max)) if t.z_max > t.z_min else float(t.z_min)
        out.append((heading, radius, bearing, z))
    return out


def _random_points(spec: RandomSpec, base: dict[str, Any]) -> list[dict[str, Any]]:
    points: list[dict[str, Any]] = [{} for _ in range(spec.n)]
    if spec.tasks is not None:
        x0, y0 = float(base["q0"][0]), float(base["q0"][1])
        for point, (theta, rho, alpha, z) in zip(
            points, draw_tasks(spec.n, spec.seed, spec.tasks), strict=True
        ):
            point["q0[2]"] = theta
            point["target"] = [x0 + rho * math.cos(alpha), y0 + rho * math.sin(alpha), z]
    # the uniform draws have their own stream (seed + 1), so adding one leaves the tasks unchanged
    rng = np.random.default_rng(spec.seed + 1)
    for draw in spec.uniform:
        for point, value in zip(points, rng.uniform(draw.low, draw.high, spec.n), strict=True):
            point[draw.field] = float(value)
    return points


# ---------------------------------------------------------------- expansion


def _axis_points(i: int, axis: Axis, base: dict[str, Any]) -> list[Any]:
    where = f"axes[{i}]"
    try:
        old = get_path(base, axis.field)
    except (KeyError, IndexError, ValueError):
        raise ConfigError(
            f"{where}.field",
            f"{axis.field!r} is not a scenario field (dotted path, e.g. controller.eps_tau, "
            f"plant.tip_payload_mass, target[0]; top level: {', '.join(base)})",
        ) from None
    if axis.grid is not None and axis.values:
        raise ConfigError(f"{where}", "give values or grid, not both")
    if axis.grid is not None:
        g = axis.grid
        check_finite(f"{where}.grid.start", g.start)
        check_finite(f"{where}.grid.stop", g.stop)
        if g.num < 1:
            raise ConfigError(f"{where}.grid.num", f"must be >= 1, got {g.num}")
        values: list[Any] = [float(v) for v in np.linspace(g.start, g.stop, g.num)]
    else:
        values = list(axis.values)
    if not values:
        raise ConfigError(f"{where}.values", "must hold at least one value (or give grid)")
    values = [_check_value_type(f"{where}.values[{j}]", old, v) for j, v in enumerate(values)]
    for j, value in enumerate(values):  # each value alone on the base: name the axis point that is bad
        tree = json.loads(json.dumps(base))
        set_path(tree, axis.field, value)
        try:
            load_scenario(data=json.dumps(tree))
        except ConfigError as err:
            raise ConfigError(f"{where}.values[{j}]", f"{axis.field} = {json.dumps(value)}: {err}") from None
    if axis.labels and len(axis.labels) != len(values):
        raise ConfigError(
            f"{where}.labels", f"must have one label per value ({len(values)}), got {len(axis.labels)}"
        )
    return values


def _groups(spec: SweepSpec, base: dict[str, Any]) -> list[list[tuple[dict[str, Any], str]]]:
    """The axis groups, each a list of points ``(field values, label)``."""
    order: list[str] = []
    members: dict[str, list[int]] = {}
    for i, axis in enumerate(spec.axes):
        key = axis.group or f"#{i}"
        if key not in members:
            order.append(key)
            members[key] = []
        members[key].append(i)
    groups = []
    for key in order:
        idx = members[key]
        columns = [_axis_points(i, spec.axes[i], base) for i in idx]
        n = len(columns[0])
        for i, col in zip(idx, columns, strict=True):
            if len(col) != n:
                raise ConfigError(
                    f"axes[{i}].values",
                    f"group {key!r} zips axes of {n} points, but this axis has {len(col)}",
                )
        points = []
        for k in range(n):
            values = {spec.axes[i].field: col[k] for i, col in zip(idx, columns, strict=True)}
            label = "/".join(spec.axes[i].labels[k] for i in idx if spec.axes[i].labels)
            points.append((values, label))
        groups.append(points)
    return groups


def expand_runs(spec: SweepSpec) -> list[RunSpec]:
    """Every run of the sweep, in a fixed order (draws outermost, then the axes, first axis slowest).

    Raises :class:`ConfigError` naming the field for a bad axis, draw or combination.
    """
    try:
        spec.base.validate()
    except ConfigError as err:
        raise ConfigError(f"base.{err.field}", str(err)[len(err.field) + 2 :]) from None
    if spec.combine not in COMBINES:
        raise ConfigError("combine", f"must be one of {', '.join(COMBINES)}, got {spec.combine!r}")
    base = dataclasses.asdict(spec.base)
    groups = _groups(spec, base)
    if spec.combine == "zip" and len({len(g) for g in groups}) > 1:
        raise ConfigError("combine", f"zip needs axis groups of equal length, got {[len(g) for g in groups]}")
    combos = (
        list(itertools.product(*groups)) if spec.combine == "product" else list(zip(*groups, strict=True))
    )
    draws: list[dict[str, Any]] = [{}]
    if spec.random is not None:
        draws = _validated_draws(spec.random, base)
    runs: list[RunSpec] = []
    for draw in draws:
        for combo in combos:
            values = dict(draw)
            labels = []
            for point_values, label in combo:
                values.update(point_values)
                if label:
                    labels.append(label)
            tree = json.loads(json.dumps(base))
            for field, value in values.items():
                set_path(tree, field, value)
            text = json.dumps(tree)
            k = len(runs)
            try:
                load_scenario(data=text)
            except ConfigError as err:
                shown = ", ".join(f"{f} = {json.dumps(v)}" for f, v in values.items())
                raise ConfigError(f"run {k} ({shown}): {err.field}", str(err)[len(err.field) + 2 :]) from None
            runs.append(RunSpec(f"{k:05d}", "/".join(labels), values, text))
    return runs


def _validated_draws(random: RandomSpec, base: dict[str, Any]) -> list[dict[str, Any]]:
    if random.n < 1:
        raise ConfigError("random.n", f"must be >= 1, got {random.n}")
    if random.seed < 0:
        raise ConfigError("random.seed", f"must be >= 0, got {random.seed}")
    if random.tasks is not None:
        t = random.tasks
        check_positive("random.tasks.radius_min", t.radius_min)
        for name in ("radius_max", "z_min", "z_max", "heading_min", "heading_max"):
            check_finite(f"random.tasks.{name}", getattr(t, name))
        for lo, hi in (("radius_min", "radius_max"), ("z_min", "z_max"), ("heading_min", "heading_max")):
            if getattr(t, lo) > getattr(t, hi):
                raise ConfigError(
                    f"random.tasks.{lo}", f"must be <= {hi} = {getattr(t, hi)}, got {getattr(t, lo)}"
                )
    for i, draw in enumerate(random.uniform):
        try:
            old = get_path(base, draw.field)
        except (KeyError, IndexError, ValueError):
            raise ConfigError(
                f"random.uniform[{i}].field", f"{draw.field!r} is not a scenario field"
            ) from None
        if isinstance(old, bool) or not isinstance(old, float | int):
            raise ConfigError(f"random.uniform[{i}].field", f"{draw.field!r} is not a scalar number")
        check_finite(f"random.uniform[{i}].low", draw.low)
        check_finite(f"random.uniform[{i}].high", draw.high)
        if draw.low > draw.high:
            raise ConfigError(f"random.uniform[{i}].low", f"must be <= high = {draw.high}, got {draw.low}")
    return _random_points(random, base)


# ---------------------------------------------------------------- loading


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
    "TaskDraw",
    "UniformDraw",
    "draw_tasks",
    "expand_runs",
    "get_path",
    "load_sweep",
    "random_suite",
    "set_path",
]

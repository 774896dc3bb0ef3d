"""A sweep file expanded into its runs: the axes' points, their combination, the random draws.

Each run's scenario is the base (as plain data, :func:`etg_drake.scenario.scenario_tree`: a
generator's config keeps its YAML tag) with the axis values set, loaded again through
:func:`etg_drake.scenario.scenario_from_tree`, so every run is a
valid scenario before anything starts; a bad axis, draw or combination
raises :class:`ConfigError` naming the field of the sweep file.
"""

from __future__ import annotations

import itertools
import json
from typing import Any

import numpy as np

from etg_drake.errors import ConfigError
from etg_drake.params import check_finite, check_positive
from etg_drake.scenario import scenario_from_tree, scenario_tree
from etg_drake.sweep.paths import check_value_type, get_path, set_path
from etg_drake.sweep.spec import COMBINES, Axis, RandomSpec, RunSpec, SweepSpec
from etg_drake.sweep.tasks import draw_tasks, task_target


def _random_points(spec: RandomSpec, base: dict[str, Any]) -> list[dict[str, Any]]:
    points: list[dict[str, Any]] = [{} for _ in range(spec.n)]
    if spec.tasks is not None:
        for point, (theta, rho, alpha, z) in zip(
            points, draw_tasks(spec.n, spec.seed, spec.tasks), strict=True
        ):
            point["q0[2]"] = theta
            point["target"] = task_target(base["q0"], rho, alpha, z)
    # the uniform draws have their own stream (seed + 1), so adding one leaves the tasks unchanged
    rng = np.random.default_rng(spec.seed + 1)
    for draw in spec.uniform:
        for point, value in zip(points, rng.uniform(draw.low, draw.high, spec.n), strict=True):
            point[draw.field] = float(value)
    return points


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
    values = [check_value_type(f"{where}.values[{j}]", old, v) for j, v in enumerate(values)]
    for j, value in enumerate(values):  # each value alone on the base: name the axis point that is bad
        tree = json.loads(json.dumps(base))
        set_path(tree, axis.field, value)
        try:
            scenario_from_tree(tree)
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
    base = scenario_tree(spec.base)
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
                scenario_from_tree(tree)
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


__all__ = ["expand_runs"]

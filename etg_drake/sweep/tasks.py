"""Random point-to-point tasks: the sweep file's ``random.tasks`` and the built-in random suite.

The one draw is :func:`draw_tasks`: per task, from a seed-fixed ``numpy`` Generator, the heading θ₀,
the target's distance ρ and direction α (and its height z when that range is not one value).  A
run starts at its base's q₀ with θ = θ₀ and has the target :func:`task_target`,
(x₀ + ρ cos α, y₀ + ρ sin α, z).  With the default ranges (:class:`TaskDraw`) and the paper's q₀
(Section 5.2, x = y = 0), 15 s each, these are the tasks of ``etg-drake sweep --random``; the
benchmarks take them one by one as :class:`RandomTask` (:func:`draw_random_tasks`).
"""

# No `from __future__ import annotations`: yaml_load_typed reads TaskDraw's field types at run time.
import dataclasses
import math
from collections.abc import Sequence

import numpy as np

from etg_drake.coordinates import THETA, X_C, Y_C
from etg_drake.ideal_report import PAPER_Q0
from etg_drake.scenario import Scenario

RANDOM_TASK_DURATION_S = 15.0
"""Simulated time of the built-in random suite's runs."""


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


def draw_tasks(n: int, seed: int, tasks: TaskDraw | None = None) -> list[tuple[float, float, float, float]]:
    """``n`` random point-to-point tasks ``(θ₀, ρ, α, z)`` from numpy's default Generator(``seed``).

    Per task, in this order: θ₀ uniform in [heading_min, heading_max) (default [−π, π)), ρ uniform in
    [radius_min, radius_max) (default [0.8, 2.8) m), α uniform in [0, 2π), and z uniform in
    [z_min, z_max] only when that range is not one value (default: z = 0.3 m, not drawn).  So task k
    does not depend on ``n``: a larger suite with the same seed starts with the smaller one.  The
    target is (x₀ + ρ cos α, y₀ + ρ sin α, z).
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


def task_target(q0: Sequence[float], distance: float, direction: float, height: float) -> list[float]:
    """The target of a drawn task from the start ``q0``: (x₀ + ρ cos α, y₀ + ρ sin α, z)."""
    x0, y0 = float(q0[X_C]), float(q0[Y_C])
    return [x0 + distance * math.cos(direction), y0 + distance * math.sin(direction), height]


@dataclasses.dataclass(frozen=True)
class RandomTask:
    """Task ``index`` of the built-in random suite: a :func:`draw_tasks` draw on the paper's q₀."""

    index: int
    heading: float
    """θ₀, rad."""
    distance: float
    """ρ, m (from the platform's start position to the target, horizontally)."""
    direction: float
    """α, rad."""
    height: float
    """z of the target, m."""

    @property
    def q0(self) -> list[float]:
        q = list(PAPER_Q0)
        q[X_C], q[Y_C], q[THETA] = 0.0, 0.0, self.heading
        return q

    @property
    def target(self) -> list[float]:
        return task_target(self.q0, self.distance, self.direction, self.height)

    def scenario(self, generator: str, **changes: object) -> Scenario:
        """The task as a validated scenario for ``generator``."""
        fields: dict[str, object] = {"duration": RANDOM_TASK_DURATION_S, **changes}
        sc = dataclasses.replace(Scenario(), generator=generator, q0=self.q0, target=self.target, **fields)  # type: ignore[arg-type]
        sc.validate()
        return sc


def draw_random_tasks(seed: int, n: int) -> list[RandomTask]:
    """The first ``n`` tasks of the suite for ``seed`` (a task's draw does not depend on ``n``)."""
    return [RandomTask(i, *draw) for i, draw in enumerate(draw_tasks(n, seed))]


__all__ = [
    "RANDOM_TASK_DURATION_S",
    "RandomTask",
    "TaskDraw",
    "draw_random_tasks",
    "draw_tasks",
    "task_target",
]

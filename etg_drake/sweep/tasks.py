"""Random point-to-point tasks: the distribution of issue 14's suite (and of ``etg-drake sweep --random``).

The draw is :func:`etg_drake.sweep.spec.draw_tasks` with its default ranges: per task, from a
seed-fixed ``numpy`` Generator, the heading θ₀ uniform in [−π, π), the target's distance ρ uniform
in [0.8, 2.8] m and its direction α uniform in [0, 2π); the start is the paper's q₀ (Section 5.2)
with x = y = 0 and θ = θ₀, the target (ρ cos α, ρ sin α, 0.3 m), the duration 15 s.
"""

from __future__ import annotations

import dataclasses
import math

from etg_drake.coordinates import THETA, X_C, Y_C
from etg_drake.ideal_report import PAPER_Q0
from etg_drake.scenario import Scenario
from etg_drake.sweep.spec import draw_tasks

RANDOM_TASK_DURATION_S = 15.0


@dataclasses.dataclass(frozen=True)
class RandomTask:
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
        return [
            self.distance * math.cos(self.direction),
            self.distance * math.sin(self.direction),
            self.height,
        ]

    def scenario(self, generator: str, **changes: object) -> Scenario:
        """The task as a validated scenario for ``generator``."""
        fields: dict[str, object] = {"duration": RANDOM_TASK_DURATION_S, **changes}
        sc = dataclasses.replace(Scenario(), generator=generator, q0=self.q0, target=self.target, **fields)  # type: ignore[arg-type]
        sc.validate()
        return sc


def draw_random_tasks(seed: int, n: int) -> list[RandomTask]:
    """The first ``n`` tasks of the suite for ``seed`` (a task's draw does not depend on ``n``)."""
    return [RandomTask(i, *draw) for i, draw in enumerate(draw_tasks(n, seed))]
